#pragma once
// The description of a rewrite for --json and for the baker: the target, the normal
// form reached with each field as an OSL expression (and its value when constant),
// the opaque closures that were approximated, and the rules applied.
#include <nlohmann/json.hpp>

#include "rewrite/rewriter.h"

namespace cl::rw {

nlohmann::ordered_json normal_form_json(const RewriteResult& r, const RuleSet& rs);

}  // namespace cl::rw
