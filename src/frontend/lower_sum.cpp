// Closure sums built in one step. The canonical closure form is an n-ary sorted sum,
// so adding closures one at a time rebuilds (and stores) a sum of 1, 2, ... n terms:
// quadratic in time and arena size for the 10^4-term sums that TDs write, as one long
// expression or as `Ci += ...` statements. Both are collected and summed once.
#include <algorithm>

#include "frontend/lowerer.h"

namespace cl::lower {

namespace {
// Term::nkids is 16 bits wide.
constexpr size_t kMaxSummands = 65535;
}  // namespace

TermId Lowerer::sum_closures(std::vector<TermId>& closures, SourceLoc loc) {
    size_t n = 0;
    for (TermId c : closures) n += m.term(c).op == Op::Sum ? m.term(c).nkids : 1;
    if (n > kMaxSummands) {
        // Equal lobes merge, so only distinct bases count against the limit.
        std::vector<TermId> bases;
        bases.reserve(n);
        for (TermId c : closures)
            for (TermId k : m.summands(c)) bases.push_back(m.split_scale(k).second);
        std::sort(bases.begin(), bases.end());
        n = static_cast<size_t>(std::unique(bases.begin(), bases.end()) - bases.begin());
        if (n > kMaxSummands)
            fail(loc, "closure sum of {} distinct terms: at most {} are supported", n, kMaxSummands);
    }
    return m.sum(closures, loc);
}

Value Lowerer::binary_chain(const ast::Expr& e) {
    // The left spine of a chain `a + b * c - d ...`, outermost operator first. Walking
    // it with a loop keeps the stack flat however long the chain is.
    std::vector<const ast::Expr*> spine;
    const ast::Expr* leftmost = &e;
    while (leftmost->kind == ast::ExprKind::Binary) {
        spine.push_back(leftmost);
        leftmost = leftmost->kids[0].get();
    }
    Value acc = expr(*leftmost);
    std::vector<TermId> addends;  // closures added to acc in a row, not yet summed
    SourceLoc sum_loc;
    auto flush = [&] {
        if (addends.empty()) return;
        addends.insert(addends.begin(), acc.term);
        acc.term = sum_closures(addends, sum_loc);
        addends.clear();
    };
    for (auto it = spine.rbegin(); it != spine.rend(); ++it) {
        const ast::Expr& node = **it;
        Value rhs = expr(*node.kids[1]);
        if (node.text == "+" && acc.type.is_closure() && rhs.type.is_closure() && !acc.poison && !rhs.poison) {
            addends.push_back(rhs.term);
            sum_loc = node.loc;
            continue;
        }
        flush();
        acc = binary_op(node.text, acc, rhs, node.loc);
    }
    flush();
    return acc;
}

void Lowerer::settle(Value& v) {
    if (!v.addends.empty()) {
        std::vector<TermId> all;
        all.reserve(v.addends.size() + 1);
        all.push_back(v.term);
        all.insert(all.end(), v.addends.begin(), v.addends.end());
        v.addends.clear();
        v.term = sum_closures(all, v.addends_loc);
    }
    for (Value& e : v.elems) settle(e);
}

void Lowerer::settle_frame(Frame& f) {
    for (Scope& s : f.scopes)
        for (auto& [name, v] : s) settle(v);
    settle(f.ret);
}

void Lowerer::settle_all() {
    if (!frames_.empty()) settle_frame(frames_.back());
    for (auto& [name, v] : globals_) settle(v);
}

Value* Lowerer::stored_value(const ast::Expr& e) {
    Value* v = nullptr;
    if (e.kind == ast::ExprKind::Ident) {
        v = lookup(e.text);
    } else if (e.kind == ast::ExprKind::Field) {
        Value* base = stored_value(*e.kids[0]);
        if (base && base->type.is_struct()) {
            int i = prog.structs[base->type.struct_id].field_index(e.text);
            if (i >= 0) v = &base->elems[i];
        }
    }
    return v && !v->poison ? v : nullptr;
}

bool Lowerer::add_closure_statement(const ast::Expr& e) {
    auto closure_slot = [&]() -> Value* {
        Value* v = stored_value(*e.kids[0]);
        return v && v->type.is_closure() ? v : nullptr;
    };
    if (e.kind != ast::ExprKind::Assign || e.text != "+=" || !closure_slot()) return false;
    // As in oslc, the right side is evaluated before the variable is read.
    LType closure_t = scalar_type(Type::Closure);
    Value rhs = expr(*e.kids[1], &closure_t);
    if (rhs.poison) throw LowerError{};
    Value* slot = closure_slot();  // again: the right side may have inlined calls
    if (slot && rhs.type.is_closure()) {
        slot->addends.push_back(rhs.term);
        slot->addends_loc = e.loc;
        return true;
    }
    Value cur = expr(*e.kids[0]);
    assign(*e.kids[0], coerce(binary_op("+", cur, rhs, e.loc), cur.type, e.loc, "'+='"), e.loc);
    return true;
}

}  // namespace cl::lower
