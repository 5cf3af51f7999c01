#pragma once
// Builds a closure (or value) expression written in the rule language's expression
// syntax, e.g. "0.5*diffuse(N) + 0.5*microfacet(\"ggx\", N, vector(0), 0.2, 0.2, 1.5, 0)",
// directly in a material's arena. Tests and tools use it to make inputs without the
// OSL front-end; trailing closure parameters with defaults may be omitted.
#include <string_view>

#include "algebra/material.h"
#include "core/diagnostics.h"

namespace cl::rw {

// Returns the term, or kNoTerm after reporting errors to `diag` (the text is
// registered in `sm` under `name`).
TermId build_expression(Material& m, std::string_view text, SourceManager& sm, Diagnostics& diag,
                        std::string name = "<expr>");

}  // namespace cl::rw
