#include "bake/targets.h"

#include <fmt/format.h>

#include <map>
#include <set>

#include "eval/partial_eval.h"

namespace cl::bake {

std::vector<BakeTarget> closure_argument_targets(const Material& m, TermId root) {
    std::vector<BakeTarget> out;
    if (root == kNoTerm) return out;
    std::set<TermId> seen, taken;
    std::map<std::string, int> uses;
    auto add = [&](TermId t, std::string name) {
        const Term& tt = m.term(t);
        if (tt.op != Op::Call || !is_numeric(tt.type) || !taken.insert(t).second) return;
        int n = ++uses[name];
        if (n > 1) name += fmt::format("_{}", n);
        BakeTarget bt;
        bt.term = t, bt.name = std::move(name);
        out.push_back(std::move(bt));
    };
    std::vector<TermId> stack{root};
    std::vector<TermId> order;
    while (!stack.empty()) {  // closures in a deterministic (depth-first, id) order
        TermId id = stack.back();
        stack.pop_back();
        if (!seen.insert(id).second || !m.term(id).is_closure()) continue;
        order.push_back(id);
        auto k = m.kids(id);
        for (size_t i = k.size(); i-- > 0;) stack.push_back(k[i]);
    }
    for (TermId id : order) {
        const Term& t = m.term(id);
        auto k = m.kids(id);
        if (t.op == Op::Scale) {
            const Term& base = m.term(k[1]);
            std::string bname = base.op == Op::Closure ? m.closure_decl(uint32_t(base.ival)).name : "layer";
            add(k[0], bname + "_weight");
        } else if (t.op == Op::Closure) {
            const ClosureDecl& d = m.closure_decl(uint32_t(t.ival));
            for (size_t i = 0; i < k.size(); ++i) {
                std::string pname = i < d.params.size() ? d.params[i].name
                                    : i - d.params.size() < d.keywords.size() ? d.keywords[i - d.params.size()].name
                                                                               : fmt::format("arg{}", i);
                add(k[i], d.name + "_" + pname);
            }
        }
    }
    return out;
}

void apply_substitutions(Material& m, const BakeResult& r) {
    auto map = r.substitution_map();
    if (map.empty()) return;
    if (m.root != kNoTerm) m.root = eval::substitute(m, m.root, map);
    for (ShaderOutput& o : m.outputs)
        if (o.value != kNoTerm) o.value = eval::substitute(m, o.value, map);
}

}  // namespace cl::bake
