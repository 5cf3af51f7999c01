#pragma once
// Level-of-detail sequences (Kettner 2017, section 2): M1 => M2 => ... => Mn in one
// process, each level the rewrite of the previous one to the next, simpler target.
#include <memory>
#include <string>
#include <vector>

#include "rewrite/rewriter.h"

namespace cl::rw {

// The default chain, richest first.
inline const std::vector<std::string>& default_lod_targets() {
    static const std::vector<std::string> t = {"metallic_roughness", "glossy_diffuse", "diffuse"};
    return t;
}

// The rule sets of a chain of targets, each loaded and checked once.
struct LodRuleSets {
    std::vector<std::unique_ptr<RuleSet>> owned;
    std::vector<const RuleSet*> sets;  // owned, in chain order: what build_lod_chain takes
};

// Loads rules/<target>.rules for every target. A target without a rule file, or a
// file with errors, is reported to `diag`; returns false then (and `out` is partial).
bool load_lod_rule_sets(const std::vector<std::string>& targets, SourceManager& sm, Diagnostics& diag,
                        LodRuleSets& out);

struct LodLevel {
    std::string target;  // empty for level 0, the original
    RewriteResult result;
};

// Level 0 is a copy of `original`; level i rewrites level i-1 with sets[i-1].
std::vector<LodLevel> build_lod_chain(const Material& original, const std::vector<const RuleSet*>& sets,
                                      const RewriteOptions& opt = {});

}  // namespace cl::rw
