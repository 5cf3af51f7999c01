// Load-time plan of a rule's bindings (Rule::field_copies). A Sum or Layer rule binds
// every field of both children, one slot per field in field order, so binding them
// one by one (a switch, a child lookup and a value copy per field) is most of what
// trying such a rule costs before its program runs. The plan copies each run of
// consecutive fields to consecutive slots as one block.
//
// The copies run before the other bindings. That keeps the results: a copied binding
// is not a repeated variable (it has no test) and sets a slot no other binding sets,
// and a repeated variable's test reads a slot that an earlier binding set, either a
// copy (now set even earlier) or one of the other bindings (still in its order).
#include "rewrite/compiler.h"

namespace cl::rw::detail {

namespace {

// Whether binding b continues run c: the next field of the same child to the next slot.
bool extends(const FieldCopy& c, const Binding& b) {
    return b.child == c.child && b.index == c.index + c.count && b.slot == c.slot + c.count;
}

void plan_rule(Rule& r) {
    r.field_copies.clear();
    r.other_binds.clear();
    for (const Binding& b : r.binds) {
        if (b.kind != Binding::Field || b.equality) {
            r.other_binds.push_back(b);
            continue;
        }
        if (!r.field_copies.empty() && extends(r.field_copies.back(), b)) {
            ++r.field_copies.back().count;
            continue;
        }
        r.field_copies.push_back({b.slot, b.index, 1, b.child});
    }
    // Without a Field binding there is nothing to copy: the rewriter runs `binds`.
    if (r.field_copies.empty()) r.other_binds.clear();
}

}  // namespace

void plan_bindings(RuleSet& rs) {
    for (Rule& r : rs.rules) plan_rule(r);
}

}  // namespace cl::rw::detail
