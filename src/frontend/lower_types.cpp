// Front-end types: resolution of spelled types, implicit conversions, zero values, and
// the merge of two values under a varying condition.
#include <fmt/format.h>

#include "frontend/lowerer.h"

namespace cl::lower {

Lowerer::Lowerer(Material& mat, SourceManager& smgr, Diagnostics& d, Program& p)
    : m(mat), sm(smgr), diag(d), prog(p) {
    // Frames never move: lookups hand out pointers into them (see kMaxInlineDepth).
    frames_.reserve(kMaxInlineDepth + 4);
}

LType Lowerer::resolve_type(const ast::TypeSpec& ts) {
    LType t;
    t.array_len = ts.array_len;
    if (ts.closure) {
        t.base = Type::Closure;
        return t;
    }
    if (auto it = prog.struct_ids.find(ts.name); it != prog.struct_ids.end()) {
        t.struct_id = it->second;
        return t;
    }
    if (ts.name == "void") return t;
    auto b = type_from_name(ts.name);
    if (!b) fail(ts.loc, "unknown type '{}'", ts.name);
    t.base = *b;
    return t;
}

std::string Lowerer::type_str(const LType& t) const {
    std::string s = t.struct_id >= 0 ? prog.structs[t.struct_id].name : std::string(type_name(t.base));
    if (t.is_array()) s += t.array_len ? fmt::format("[{}]", t.array_len) : "[]";
    return s;
}

Value Lowerer::zero_value(const LType& t, SourceLoc loc) {
    Value v;
    v.type = t;
    if (t.is_array()) {
        for (int i = 0; i < t.array_len; ++i) v.elems.push_back(zero_value(t.element(), loc));
        return v;
    }
    if (t.struct_id >= 0) {
        const StructInfo& s = prog.structs[t.struct_id];
        for (const LType& ft : s.field_types) v.elems.push_back(zero_value(ft, loc));
        return v;
    }
    switch (t.base) {
        case Type::Int: v.term = m.const_int(0, loc); break;
        case Type::Float: v.term = m.const_float(0, loc); break;
        case Type::Color:
        case Type::Point:
        case Type::Vector:
        case Type::Normal: v.term = m.const_triple(t.base, 0, 0, 0, loc); break;
        case Type::String: v.term = m.const_string("", loc); break;
        case Type::Closure: v.term = m.null_closure(); break;
        case Type::Matrix:
            for (int i = 0; i < 16; ++i) v.elems.push_back(Value::of(scalar_type(Type::Float), m.const_float(0, loc)));
            break;
        default: break;
    }
    return v;
}

bool Lowerer::can_coerce(const LType& from, const LType& to) const {
    if (from == to) return true;
    if (from.is_array() || to.is_array() || from.struct_id >= 0 || to.struct_id >= 0) return false;
    if (to.base == Type::Matrix) return is_scalar(from.base);
    if (is_numeric(to.base) && is_numeric(from.base)) return !(is_scalar(to.base) && is_triple(from.base));
    return false;
}

int Lowerer::conversion_cost(const Value& v, const LType& to) const {
    const LType& from = v.type;
    if (from == to) return 0;
    // Arrays of unknown length accept any length.
    if (from.is_array() && to.is_array() && to.array_len == 0 && from.element() == to.element()) return 0;
    if (!can_coerce(from, to)) {
        // A literal 0 where a closure goes is the null closure.
        if (to.is_closure() && v.term != kNoTerm && is_scalar(from.base) && m.is_const_zero(v.term)) return 3;
        return -1;
    }
    if (from.base == Type::Int && to.base == Type::Float) return 1;
    if (is_triple(from.base) && is_triple(to.base)) return 1;
    if (from.base == Type::Float && to.base == Type::Int) return 4;
    return 2;
}

Value Lowerer::coerce(const Value& v, const LType& to, SourceLoc loc, std::string_view what) {
    if (v.poison) return v;
    if (v.type == to) return v;
    if (v.type.is_array() && to.is_array() && to.array_len == 0 && v.type.element() == to.element()) return v;
    if (to.is_closure() && v.term != kNoTerm && is_scalar(v.type.base) && !v.type.is_array()) {
        if (m.is_const_zero(v.term)) return Value::of(to, m.null_closure());
        fail(loc, "cannot use a {} as a closure in {} (only the constant 0, the null closure, converts)",
             type_str(v.type), what);
    }
    if (v.type.is_closure())
        fail(loc, "closure used where a {} is expected in {}", type_str(to), what);
    if (!can_coerce(v.type, to))
        fail(loc, "cannot convert {} to {} in {}", type_str(v.type), type_str(to), what);
    if (to.base == Type::Matrix) {
        // matrix(f): f on the diagonal.
        Value r;
        r.type = to;
        TermId f = m.convert(v.term, Type::Float, loc);
        for (int i = 0; i < 16; ++i)
            r.elems.push_back(Value::of(scalar_type(Type::Float), i % 5 == 0 ? f : m.const_float(0, loc)));
        return r;
    }
    if (to.base == Type::Int && v.type.base == Type::Float)
        return Value::of(to, m.call(Fn::Cast, Type::Int, {v.term}, loc));
    return Value::of(to, m.convert(v.term, to.base, loc));
}

TermId Lowerer::numeric_term(const Value& v, SourceLoc loc, std::string_view what) {
    if (v.poison) throw LowerError{};
    if (!v.type.is_term() || !is_numeric(v.type.base)) {
        if (v.type.is_closure()) fail(loc, "closure used where a number is expected in {}", what);
        fail(loc, "expected a number in {}, got {}", what, type_str(v.type));
    }
    return v.term;
}

TermId Lowerer::matrix_term(const Value& v, SourceLoc loc) {
    std::vector<TermId> e;
    for (const Value& x : v.elems) e.push_back(x.term);
    return m.call(Fn::MakeMatrix, Type::Matrix, e, loc);
}

Value Lowerer::matrix_from_term_list(const std::vector<TermId>& entries) {
    Value r;
    r.type = scalar_type(Type::Matrix);
    for (TermId t : entries) r.elems.push_back(Value::of(scalar_type(Type::Float), t));
    return r;
}

bool Lowerer::const_int_of(TermId t, int& out) const {
    float v[3];
    if (t == kNoTerm || !m.const_value(t, v)) return false;
    out = static_cast<int>(v[0]);
    return true;
}

TermId Lowerer::truth(const Value& v, SourceLoc loc) {
    if (v.poison) throw LowerError{};
    if (v.type.is_term() && v.type.base == Type::Int) {
        // Comparisons and logic already give 0/1; other ints need the != 0 test.
        const Term& t = m.term(v.term);
        if (t.op == Op::Call && (t.fn() >= Fn::Eq && t.fn() <= Fn::Not)) return v.term;
        // So are the control-flow flags, select(c, 1, 0): without this, their printed
        // form `a || (c ? 1 : 0)` would lower to a different DAG than the flags did.
        if (t.op == Op::Call && t.fn() == Fn::Select) {
            const Term& a = m.term(m.kid(v.term, 1));
            const Term& b = m.term(m.kid(v.term, 2));
            auto is01 = [](const Term& k) { return k.op == Op::Const && k.type == Type::Int && (k.ival == 0 || k.ival == 1); };
            if (is01(a) && is01(b)) return v.term;
        }
    }
    if (v.type.is_term() && v.type.base == Type::String) {
        if (m.is_const(v.term)) return m.const_int(m.const_str(v.term).empty() ? 0 : 1, loc);
        return m.call(Fn::Ne, Type::Int, {v.term, m.const_string("", loc)}, loc);
    }
    TermId x = numeric_term(v, loc, "a condition");
    if (is_triple(v.type.base)) x = m.apply(Fn::Dot, {x, x}, loc);  // nonzero triple
    return m.apply(Fn::Ne, {x, m.const_int(0, loc)}, loc);
}

Value Lowerer::merge(TermId cond, const Value& a, const Value& b, SourceLoc loc) {
    if (a.poison || b.poison) return Value::poisoned();
    if (a.same_as(b)) return a;
    int c;
    if (const_int_of(cond, c)) return c ? a : b;
    if (!(a.type == b.type) && !a.type.is_array()) {
        // Rest-of-block merges may see a declaration on one side only; callers pass
        // matching types otherwise.
        fail(loc, "internal: cannot merge {} with {}", type_str(a.type), type_str(b.type));
    }
    if (!a.elems.empty() || !b.elems.empty()) {
        Value r;
        r.type = a.type;
        size_t n = std::min(a.elems.size(), b.elems.size());
        for (size_t i = 0; i < n; ++i) r.elems.push_back(merge(cond, a.elems[i], b.elems[i], loc));
        return r;
    }
    if (a.type.is_closure()) {
        // c*a + (1-c)*b: the weights of a varying branch.
        TermId w = m.convert(cond, Type::Float, loc);
        TermId nw = m.apply(Fn::Sub, {m.const_float(1, loc), w}, loc);
        return Value::of(a.type, m.add(m.scale(w, a.term, loc), m.scale(nw, b.term, loc), loc));
    }
    return Value::of(a.type, m.call(Fn::Select, a.type.base, {cond, a.term, b.term}, loc));
}

}  // namespace cl::lower
