#pragma once
// Level-of-detail sequences (Kettner 2017, section 2): M1 => M2 => ... => Mn in one
// process, each level the rewrite of the previous one to the next, simpler target.
#include <string>
#include <vector>

#include "rewrite/rewriter.h"

namespace cl::rw {

// The default chain, richest first.
inline const std::vector<std::string>& default_lod_targets() {
    static const std::vector<std::string> t = {"metallic_roughness", "glossy_diffuse", "diffuse"};
    return t;
}

struct LodLevel {
    std::string target;  // empty for level 0, the original
    RewriteResult result;
};

// Level 0 is a copy of `original`; level i rewrites level i-1 with sets[i-1].
std::vector<LodLevel> build_lod_chain(const Material& original, const std::vector<const RuleSet*>& sets,
                                      const RewriteOptions& opt = {});

}  // namespace cl::rw
