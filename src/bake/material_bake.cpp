#include "bake/material_bake.h"

#include <fmt/format.h>

#include <algorithm>

#include "bake/targets.h"

namespace cl::bake {

BakeResult bake_material(Material& m, const BakeOptions& opt, const std::vector<std::string>& only) {
    if (m.root == kNoTerm) throw BakeError(fmt::format("{}: error: the shader produces no closure to bake", m.source_path));
    std::vector<BakeTarget> targets = closure_argument_targets(m, m.root);
    if (!only.empty()) {
        for (const std::string& n : only)
            if (std::none_of(targets.begin(), targets.end(), [&](const BakeTarget& t) { return t.name == n; }))
                throw BakeError(fmt::format("error: no closure argument named '{}' (see --list)", n));
        std::erase_if(targets, [&](const BakeTarget& t) { return std::find(only.begin(), only.end(), t.name) == only.end(); });
    }
    // Arguments the builder or the rewriter already folded are reported with the
    // ones the bake folds (the summary lists every argument that is a constant).
    std::vector<FoldedConstant> already = constant_arguments(m, m.root);
    BakeResult r = bake(m, targets, opt);
    apply_substitutions(m, r);
    r.summary.constants.insert(r.summary.constants.end(), already.begin(), already.end());
    return r;
}

std::vector<std::string> bakeable_arguments(const Material& m) {
    std::vector<std::string> names;
    for (const BakeTarget& t : closure_argument_targets(m, m.root)) names.push_back(t.name);
    return names;
}

}  // namespace cl::bake
