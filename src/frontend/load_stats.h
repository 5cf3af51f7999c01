#pragma once
#include <cstddef>
#include <memory>
#include <string>

#include "frontend/frontend.h"

// Counters of one shader load, for figures (issue 7: lobes before canonicalisation).
namespace cl {

struct LoadStats {
    // Closure constructor calls the lowering evaluated, after inlining and unrolling,
    // zero weights included: the lobes of the shader's closure tree as written, before
    // the builder merged and dropped any.
    size_t closure_calls = 0;
};

// load_shader_file (frontend.h) that also fills stats.
std::unique_ptr<Material> load_shader_file(const std::string& path, SourceManager& sm, Diagnostics& diag,
                                           const FrontendOptions& opt, LoadStats& stats);

}  // namespace cl
