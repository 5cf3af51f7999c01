// Load-time optimisation of a compiled rule set's templates, so that a rewrite does
// less work per rule application (issue 3's speed goal):
//  - constant sub-expressions are folded (a call, conversion, select or same() whose
//    operands are numeric constants), with the evaluator's own folds, so that the
//    values are bit for bit those a rewrite would compute;
//  - equal nodes are merged (hash-consing), which turns the inlined helper functions
//    (spec_energy, dielectric_favg, ...) and repeated operands (sqr(x) = x * x) into
//    shared nodes;
//  - every live node gets its memo class (TMemo): slot-free nodes are evaluated once
//    per material, shared ones once per rule application.
// Options stay symbolic: a rewrite may override them.
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

#include "rewrite/compiler.h"
#include "rewrite/template_eval.h"

namespace cl::rw::detail {

namespace {

template <class T>
void put(std::string& key, const T& v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    key.append(b, sizeof(T));
}

// Identity of a constant: its type and exact bits (so -0 and +0 stay apart).
std::string const_key(const ConstValue& c) {
    std::string key;
    put(key, c.type);
    for (float f : c.f) put(key, f);
    put(key, c.i);
    key += c.s;
    return key;
}

// Nodes not worth a memo entry. Constants are memoised: the entry keeps the term once
// one is interned (an argument of a varying call, a closure argument).
bool cheap(const TNode& t) { return t.op == TOp::Slot || t.op == TOp::Option; }

class Optimiser {
public:
    explicit Optimiser(RuleSet& rs) : rs_(rs), canon_(rs.tnodes.size()), value_(rs.tnodes.size()) {}

    void run() {
        for (uint32_t n = 0; n < rs_.tnodes.size(); ++n) canon_[n] = simplify(n);
        for (Rule& r : rs_.rules) {
            for (auto& w : r.wheres) w.second = canon_[w.second];
            for (Guard& g : r.guards) g.tmpl = canon_[g.tmpl];
            for (uint32_t& f : r.field_tmpls) f = canon_[f];
        }
        for (NormalForm& nf : rs_.states) {
            nf.realise_tmpl = canon_[nf.realise_tmpl];
            for (Field& f : nf.fields) f.default_tmpl = canon_[f.default_tmpl];
        }
        assign_memo();
        compile_template_programs(rs_);
    }

private:
    // The canonical node for node n, whose children are already canonical.
    uint32_t simplify(uint32_t n) {
        TNode t = rs_.tnodes[n];
        uint32_t* k = rs_.tkids.data() + t.kids;
        for (uint16_t i = 0; i < t.nkids; ++i)
            if (k[i] < n) k[i] = canon_[k[i]];
        auto known = [&](uint16_t i) { return k[i] < n && value_[k[i]].known; };
        FoldValue out;
        bool folds = false;
        switch (t.op) {
            case TOp::Const: {
                const ConstValue c = rs_.consts[size_t(t.a)];  // a copy: const_index() may grow rs_.consts
                t.a = int32_t(const_index(c));
                if (c.type == Type::Int || c.type == Type::Float || is_triple(c.type)) {
                    out = const_fold_value(c);
                    folds = true;
                }
                break;
            }
            case TOp::Call: {
                bool all = t.nkids > 0;
                FoldValue in[8];
                for (uint16_t i = 0; all && i < t.nkids; ++i) {
                    all = i < 8 && known(i);
                    if (all) in[i] = value_[k[i]].v;
                }
                folds = all && fold_call(Fn(t.a), t.type, std::span<const FoldValue>(in, t.nkids), out);
                break;
            }
            case TOp::Convert:
                if (!known(0)) break;
                if (value_[k[0]].v.type == t.type) return k[0];  // the evaluator returns it as it is
                folds = fold_convert(value_[k[0]].v, t.type, out);
                break;
            case TOp::Select:
                // A constant condition: the evaluator takes the branch's value as it is.
                if (known(0)) return value_[k[0]].v.v[0] != 0 ? k[1] : k[2];
                break;
            case TOp::Same:
                if (known(0) && known(1)) {
                    Val a, b;
                    a.is_const = b.is_const = true;
                    a.c = value_[k[0]].v;
                    b.c = value_[k[1]].v;
                    out.type = Type::Int;
                    out.v[0] = out.v[1] = out.v[2] = same_value(a, b) ? 1.0f : 0.0f;
                    folds = true;
                }
                break;
            default: break;
        }
        if (folds && t.op != TOp::Const) {
            ConstValue c;
            c.type = out.type;
            std::copy(out.v, out.v + 3, c.f);
            c.i = int(out.v[0]);
            t = TNode{TOp::Const, out.type, 0, 0, int32_t(const_index(c)), TMemo::None};
        }
        std::string key;
        put(key, t.op);
        put(key, t.type);
        put(key, t.a);
        for (uint16_t i = 0; i < t.nkids; ++i) put(key, k[i]);
        auto [it, fresh] = nodes_.emplace(std::move(key), n);
        rs_.tnodes[n] = t;
        if (folds) value_[n] = {true, out};
        return fresh ? n : it->second;
    }

    uint32_t const_index(const ConstValue& c) {
        auto [it, fresh] = consts_.emplace(const_key(c), uint32_t(rs_.consts.size()));
        if (fresh) rs_.consts.push_back(c);
        return it->second;
    }

    // Counts the uses of every live node, then sets each one's memo class.
    void assign_memo() {
        size_t n = rs_.tnodes.size();
        std::vector<uint32_t> uses(n, 0);
        std::vector<uint8_t> seen(n, 0), closed(n, 1);
        std::vector<uint32_t> live;
        auto use = [&](uint32_t root) {
            ++uses[root];
            mark(root, seen, live);
        };
        for (const Rule& r : rs_.rules) {
            for (auto& w : r.wheres) use(w.second);
            for (const Guard& g : r.guards) use(g.tmpl);
            for (uint32_t f : r.field_tmpls) use(f);
        }
        for (const NormalForm& nf : rs_.states) {
            use(nf.realise_tmpl);
            for (const Field& f : nf.fields) use(f.default_tmpl);
        }
        // live is in post-order (children first), so closedness propagates upwards.
        for (uint32_t x : live) {
            const TNode& t = rs_.tnodes[x];
            const uint32_t* k = rs_.tkids.data() + t.kids;
            closed[x] = t.op != TOp::Slot;
            for (uint16_t i = 0; i < t.nkids; ++i) {
                ++uses[k[i]];
                closed[x] = closed[x] && closed[k[i]];
            }
        }
        for (uint32_t x : live) {
            TNode& t = rs_.tnodes[x];
            if (cheap(t)) t.memo = TMemo::None;
            else if (closed[x]) t.memo = TMemo::Pass;
            else t.memo = uses[x] > 1 ? TMemo::Application : TMemo::None;
        }
    }

    void mark(uint32_t root, std::vector<uint8_t>& seen, std::vector<uint32_t>& live) {
        if (seen[root]) return;
        // Iterative post-order: templates can be deep (long sums of lobes).
        std::vector<std::pair<uint32_t, uint16_t>> stack{{root, 0}};
        seen[root] = 1;
        while (!stack.empty()) {
            auto& [x, i] = stack.back();
            const TNode& t = rs_.tnodes[x];
            if (i < t.nkids) {
                uint32_t kid = rs_.tkids[t.kids + i++];
                if (!seen[kid]) {
                    seen[kid] = 1;
                    stack.push_back({kid, 0});
                }
                continue;
            }
            live.push_back(x);
            stack.pop_back();
        }
    }

    struct Known {
        bool known = false;
        FoldValue v;
    };

    RuleSet& rs_;
    std::vector<uint32_t> canon_;
    std::vector<Known> value_;
    std::unordered_map<std::string, uint32_t> consts_, nodes_;
};

}  // namespace

void optimise_templates(RuleSet& rs) { Optimiser(rs).run(); }

}  // namespace cl::rw::detail
