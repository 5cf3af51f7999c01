#include "rewrite/lod_chain.h"

namespace cl::rw {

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
