#include <fmt/format.h>

#include <cstring>
#include <set>
#include <tuple>
#include <vector>

#include "algebra/material.h"

namespace cl {

namespace {

bool is_base(const Material& m, TermId id) {
    Op op = m.term(id).op;
    return op == Op::Closure || op == Op::Layer;
}

// (group, closure id, term id): the order Material::sum sorts summands by.
std::tuple<int, int, TermId> sum_key(const Material& m, TermId k) {
    TermId b = m.split_scale(k).second;
    const Term& t = m.term(b);
    return t.op == Op::Closure ? std::tuple<int, int, TermId>{0, t.ival, b} : std::tuple<int, int, TermId>{1, 0, b};
}

}  // namespace

std::vector<std::string> check_invariants(const Material& m) {
    std::vector<std::string> errs;
    auto err = [&](TermId id, const std::string& what) { errs.push_back(fmt::format("term {}: {}", id, what)); };
    std::set<std::tuple<int, int, int32_t, uint32_t, uint32_t, uint32_t, std::vector<TermId>>> seen;
    for (TermId id = 0; id < m.size(); ++id) {
        const Term& t = m.term(id);
        auto kids = m.kids(id);
        for (TermId k : kids)
            if (k >= id) err(id, fmt::format("child {} is not below its parent", k));
        std::vector<TermId> kv(kids.begin(), kids.end());
        uint32_t fb[3];
        for (int i = 0; i < 3; ++i) std::memcpy(&fb[i], &t.f[i], 4);
        if (!seen.insert({int(t.op), int(t.type), t.ival, fb[0], fb[1], fb[2], kv}).second)
            err(id, "duplicate of an earlier term (hash-consing broken)");
        bool closure_op = t.op == Op::Closure || t.op == Op::Scale || t.op == Op::Sum || t.op == Op::Layer;
        if (closure_op != (t.type == Type::Closure)) err(id, fmt::format("{} term has type {}", op_name(t.op), type_name(t.type)));
        switch (t.op) {
            case Op::Const:
                if (!kids.empty()) err(id, "constant with children");
                break;
            case Op::Call:
                if (t.ival < 0 || t.ival >= int(Fn::Count)) { err(id, "unknown built-in"); break; }
                for (TermId k : kids)
                    if (m.term(k).type == Type::Closure) err(id, "closure argument to a function");
                break;
            case Op::Closure: {
                const ClosureDecl& d = m.closure_decl(static_cast<uint32_t>(t.ival));
                if (!d.has(kOpaque) && kids.size() != d.arity())
                    err(id, fmt::format("{} has {} arguments, catalog arity {}", d.name, kids.size(), d.arity()));
                break;
            }
            case Op::Scale:
                if (kids.size() != 2) { err(id, "scale without 2 children"); break; }
                if (m.term(kids[0]).type != Type::Color) err(id, "scale weight is not a color");
                if (!is_base(m, kids[1])) err(id, "scale of something other than a closure or layer");
                if (m.is_const_one(kids[0]) || m.is_const_zero(kids[0])) err(id, "scale by constant 0 or 1");
                break;
            case Op::Sum:
                if (kids.size() == 1) err(id, "sum of one term");
                for (size_t i = 0; i < kids.size(); ++i) {
                    const Term& k = m.term(kids[i]);
                    if (k.op == Op::Sum) err(id, "nested sum");
                    if (i > 0) {
                        auto a = sum_key(m, kids[i - 1]), b = sum_key(m, kids[i]);
                        if (!(a < b)) err(id, "summands not sorted or not merged");
                    }
                }
                break;
            case Op::Layer:
                if (kids.size() != 2) { err(id, "layer without 2 children"); break; }
                for (TermId k : kids)
                    if (m.is_null_closure(k)) err(id, "layer with a null side");
                break;
            default: break;
        }
    }
    if (m.root != kNoTerm && m.root >= m.size()) errs.push_back("root id out of range");
    return errs;
}

}  // namespace cl
