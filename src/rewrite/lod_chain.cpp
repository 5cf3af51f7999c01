#include "rewrite/lod_chain.h"

#include <filesystem>

namespace cl::rw {

bool load_lod_rule_sets(const std::vector<std::string>& targets, SourceManager& sm, Diagnostics& diag,
                        LodRuleSets& out) {
    for (const std::string& t : targets) {
        std::string path = rules_path_for_target(t);
        // Checked here so a typo in a target name says so, not "cannot open file".
        if (!std::filesystem::is_regular_file(path)) {
            // A location naming the path (line 0: no source line to show).
            diag.error(sm.file_location(path), "no rule file for target '{}'", t);
            return false;
        }
        out.owned.push_back(load_rule_set(path, sm, diag));
        if (!out.owned.back()) return false;
        out.sets.push_back(out.owned.back().get());
    }
    return true;
}

std::vector<LodLevel> build_lod_chain(const Material& original, const std::vector<const RuleSet*>& sets,
                                      const RewriteOptions& opt) {
    std::vector<LodLevel> chain;
    chain.reserve(sets.size() + 1);
    chain.push_back({"", RewriteResult{original, {}, {}, 0}});
    for (const RuleSet* rs : sets) {
        // Options are per target: pass on only the overrides this target declares.
        RewriteOptions o;
        o.trace = opt.trace;
        for (auto& kv : opt.overrides)
            if (rs->option_index(kv.first) >= 0) o.overrides.push_back(kv);
        RewriteResult r = rewrite(chain.back().result.material, *rs, o);
        chain.push_back({rs->target, std::move(r)});
    }
    return chain;
}

}  // namespace cl::rw
