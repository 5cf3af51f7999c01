#include "emit/term_uses.h"

namespace cl::emit {

TermUses::TermUses(const Material& m, std::span<const TermId> roots) : m_(m), uses_(m.size(), 0) {
    for (TermId r : roots)
        if (r < m.size()) ++uses_[r];
    for (TermId id = static_cast<TermId>(m.size()); id-- > 0;)
        if (uses_[id] > 0)
            for (TermId k : m.kids(id)) ++uses_[k];
}

bool TermUses::trivial(TermId id) const {
    Op op = m_.term(id).op;
    return op == Op::Const || op == Op::Global || op == Op::Param || m_.is_null_closure(id);
}

bool TermUses::wants_local(TermId id) const {
    if (trivial(id)) return false;
    const Term& t = m_.term(id);
    if (t.op == Op::Call) {
        Fn fn = t.fn();
        if (fn == Fn::MakeArray || fn == Fn::GetAttribute) return true;
        bool has_syntax = fn == Fn::Select || fn == Fn::MakeTriple || fn == Fn::Cast ||
                          fn == Fn::Comp || fn == Fn::MakeMatrix;
        if (builtin_info(fn).result == ResultRule::Context && !has_syntax) return true;
    }
    return uses_[id] > 1;
}

}  // namespace cl::emit
