#include "bake/targets.h"

#include <fmt/format.h>

#include <map>
#include <set>

#include "eval/partial_eval.h"

namespace cl::bake {

namespace {

// Calls f(term, name) for every numeric closure argument and closure weight below
// root, in a deterministic (depth-first, id) order, once per distinct term, named
// "<closure>_<param>" / "<closure>_weight", then "_2", "_3" ... for repeats. Every
// argument is numbered, computed or not, so a name stays with its place in the
// closure tree whether the argument is baked or is a constant.
template <class F>
void for_each_argument(const Material& m, TermId root, F&& f) {
    if (root == kNoTerm) return;
    std::set<TermId> seen, taken;
    std::map<std::string, int> uses;
    auto add = [&](TermId t, std::string name) {
        if (!is_numeric(m.term(t).type) || !taken.insert(t).second) return;
        const int n = ++uses[name];
        f(t, n > 1 ? fmt::format("{}_{}", name, n) : std::move(name));
    };
    std::vector<TermId> stack{root};
    std::vector<TermId> order;
    while (!stack.empty()) {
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
}

}  // namespace

std::vector<BakeTarget> closure_argument_targets(const Material& m, TermId root) {
    std::vector<BakeTarget> out;
    for_each_argument(m, root, [&](TermId t, std::string name) {
        if (m.term(t).op == Op::Call) out.emplace_back(t, std::move(name));
    });
    return out;
}

std::vector<FoldedConstant> constant_arguments(const Material& m, TermId root) {
    std::vector<FoldedConstant> out;
    for_each_argument(m, root, [&](TermId t, std::string name) {
        FoldedConstant c;
        if (!m.const_value(t, c.value)) return;
        c.name = std::move(name), c.source = t, c.constant = t;
        out.push_back(std::move(c));
    });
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
