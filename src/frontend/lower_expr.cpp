// Expressions: literals, variables, operators (with the closure algebra's rules),
// assignment through fields, components and array elements, and initialisers.
#include <algorithm>
#include <functional>

#include "frontend/lowerer.h"

namespace cl::lower {

namespace {

struct OpFn {
    std::string_view op;
    Fn fn;
    const char* overload;  // __operator__X__ for struct operands
};
constexpr OpFn kOps[] = {
    {"+", Fn::Add, "add"},   {"-", Fn::Sub, "sub"},     {"*", Fn::Mul, "mul"},    {"/", Fn::Div, "div"},
    {"%", Fn::Mod, "mod"},   {"==", Fn::Eq, "eq"},      {"!=", Fn::Ne, "ne"},     {"<", Fn::Lt, "lt"},
    {"<=", Fn::Le, "le"},    {">", Fn::Gt, "gt"},       {">=", Fn::Ge, "ge"},     {"&&", Fn::And, "and"},
    {"||", Fn::Or, "or"},    {"&", Fn::BitAnd, "bitand"}, {"|", Fn::BitOr, "bitor"}, {"^", Fn::BitXor, "xor"},
    {"<<", Fn::Shl, "shl"},  {">>", Fn::Shr, "shr"},
};

const OpFn* find_op(std::string_view op) {
    for (const OpFn& o : kOps)
        if (o.op == op) return &o;
    return nullptr;
}

int component_of(std::string_view f) {
    if (f == "x" || f == "r") return 0;
    if (f == "y" || f == "g") return 1;
    if (f == "z" || f == "b") return 2;
    return -1;
}

}  // namespace

Value* Lowerer::lookup(const std::string& name) {
    if (!frames_.empty()) {
        auto& scopes = frames_.back().scopes;
        for (auto it = scopes.rbegin(); it != scopes.rend(); ++it)
            if (auto v = it->find(name); v != it->end()) return &v->second;
    }
    if (auto g = globals_.find(name); g != globals_.end()) return &g->second;
    return nullptr;
}

Value Lowerer::unary_op(std::string_view op, const Value& a, SourceLoc loc) {
    if (a.poison) throw LowerError{};
    if (a.type.is_struct()) {
        std::vector<Value> args{a};
        if (op == "-") return operator_overload("__operator__neg__", args, loc, op);
        if (op == "+") return a;
        fail(loc, "operator '{}' is not defined on {}", op, type_str(a.type));
    }
    if (a.type.is_closure()) {
        if (op == "+") return a;  // the corpus writes `a + + b`
        if (op == "-") fail(loc, "cannot negate a closure: closures can only be added and scaled");
        fail(loc, "operator '{}' is not defined on closures", op);
    }
    if (a.type.is_matrix() && op == "-") {
        Value r = a;
        for (Value& e : r.elems) e.term = m.apply(Fn::Neg, {e.term}, loc);
        return r;
    }
    TermId x = numeric_term(a, loc, fmt::format("operand of unary '{}'", op));
    if (op == "-") return Value::of(a.type, m.apply(Fn::Neg, {x}, loc));
    if (op == "+") return a;
    if (op == "!") return Value::of(scalar_type(Type::Int), m.apply(Fn::Not, {truth(a, loc)}, loc));
    if (a.type.base != Type::Int) fail(loc, "operator '~' needs an int, got {}", type_str(a.type));
    return Value::of(a.type, m.call(Fn::BitNot, Type::Int, {x}, loc));
}

Value Lowerer::binary_op(std::string_view op, const Value& a, const Value& b, SourceLoc loc) {
    if (a.poison || b.poison) throw LowerError{};
    const OpFn* o = find_op(op);
    if (!o) fail(loc, "unknown operator '{}'", op);
    if (a.type.is_struct() || b.type.is_struct()) {
        std::vector<Value> args{a, b};
        std::string name = fmt::format("__operator__{}__", o->overload);
        if (op == "!=" && !prog.functions.count(name)) name = "__operator__neq__";
        return operator_overload(name, args, loc, op);
    }
    if (a.type.is_array() || b.type.is_array()) fail(loc, "operator '{}' is not defined on arrays", op);

    // ---- the closure algebra: closures add, and scale by a float or colour ----
    if (a.type.is_closure() || b.type.is_closure()) {
        bool both = a.type.is_closure() && b.type.is_closure();
        const Value& c = a.type.is_closure() ? a : b;
        const Value& w = a.type.is_closure() ? b : a;
        auto weight = [&]() {
            if (!w.type.is_term() || !is_numeric(w.type.base))
                fail(loc, "a closure can only be scaled by a float or a color, not by a {}", type_str(w.type));
            return is_triple(w.type.base) ? m.convert(w.term, Type::Color, loc) : m.convert(w.term, Type::Float, loc);
        };
        if (op == "+") {
            if (both) return Value::of(c.type, m.add(a.term, b.term, loc));
            if (w.type.is_term() && is_numeric(w.type.base) && m.is_const_zero(w.term)) return c;
            fail(loc, "cannot add a closure and a {}: both operands of '+' must be closures", type_str(w.type));
        }
        if (op == "*") {
            if (both) fail(loc, "cannot multiply two closures (closure * closure); scale a closure by a float or a color");
            return Value::of(c.type, m.scale(weight(), c.term, loc));
        }
        if (op == "-") {
            if (both) fail(loc, "cannot subtract closures (closure - closure); closures can only be added and scaled");
            fail(loc, "cannot subtract a {} and a closure; closures can only be added and scaled", type_str(w.type));
        }
        if (op == "/") {
            if (!a.type.is_closure() || both) fail(loc, "cannot divide by a closure");
            TermId inv = m.apply(Fn::Div, {m.const_float(1, loc), weight()}, loc);
            return Value::of(c.type, m.scale(inv, c.term, loc));
        }
        fail(loc, "operator '{}' is not defined on closures", op);
    }

    // ---- strings: only compared ----
    if (a.type.base == Type::String || b.type.base == Type::String) {
        if (!(a.type.base == Type::String && b.type.base == Type::String) || (op != "==" && op != "!="))
            fail(loc, "operator '{}' is not defined on {} and {}", op, type_str(a.type), type_str(b.type));
        if (m.is_const(a.term) && m.is_const(b.term)) {
            bool eq = m.const_str(a.term) == m.const_str(b.term);
            return Value::of(scalar_type(Type::Int), m.const_int((op == "==") == eq ? 1 : 0, loc));
        }
        return Value::of(scalar_type(Type::Int), m.call(o->fn, Type::Int, {a.term, b.term}, loc));
    }

    // ---- matrices ----
    if (a.type.is_matrix() || b.type.is_matrix()) {
        if (a.type.is_matrix() && b.type.is_matrix() && op == "*") {
            std::vector<TermId> r(16);
            for (int i = 0; i < 4; ++i)
                for (int j = 0; j < 4; ++j) {
                    TermId s = m.const_float(0, loc);
                    for (int k = 0; k < 4; ++k)
                        s = m.apply(Fn::Add, {s, m.apply(Fn::Mul, {a.elems[i * 4 + k].term, b.elems[k * 4 + j].term}, loc)}, loc);
                    r[i * 4 + j] = s;
                }
            return matrix_from_term_list(r);
        }
        bool elementwise = op == "+" || op == "-" || op == "*" || op == "/";
        if (!elementwise) fail(loc, "operator '{}' is not supported on matrices", op);
        auto entry = [&](const Value& v, int i) -> TermId {
            if (v.type.is_matrix()) return v.elems[i].term;
            return numeric_term(v, loc, "a matrix operation");
        };
        if ((op == "+" || op == "-") && !(a.type.is_matrix() && b.type.is_matrix()))
            fail(loc, "operator '{}' needs two matrices", op);
        std::vector<TermId> r(16);
        for (int i = 0; i < 16; ++i) r[i] = m.apply(o->fn, {entry(a, i), entry(b, i)}, loc);
        return matrix_from_term_list(r);
    }

    TermId x = numeric_term(a, loc, fmt::format("left operand of '{}'", op));
    TermId y = numeric_term(b, loc, fmt::format("right operand of '{}'", op));
    switch (o->fn) {
        case Fn::And:
        case Fn::Or:
            return Value::of(scalar_type(Type::Int), m.apply(o->fn, {truth(a, loc), truth(b, loc)}, loc));
        case Fn::BitAnd:
        case Fn::BitOr:
        case Fn::BitXor:
        case Fn::Shl:
        case Fn::Shr:
            if (a.type.base != Type::Int || b.type.base != Type::Int)
                fail(loc, "operator '{}' needs int operands, got {} and {}", op, type_str(a.type), type_str(b.type));
            return Value::of(scalar_type(Type::Int), m.call(o->fn, Type::Int, {x, y}, loc));
        default: break;
    }
    TermId r = m.apply(o->fn, {x, y}, loc);
    return Value::of(scalar_type(m.term(r).type), r);
}

Value Lowerer::init_value(const ast::Expr& init, const LType& t, SourceLoc loc) {
    if (init.kind != ast::ExprKind::BraceList) return coerce(expr(init, &t), t, init.loc, "an initialiser");
    Value v;
    v.type = t;
    if (t.is_array()) {
        if (t.array_len > 0 && static_cast<int>(init.kids.size()) > t.array_len)
            fail(init.loc, "too many initialisers for {} ({} given)", type_str(t), init.kids.size());
        for (const auto& k : init.kids) v.elems.push_back(init_value(*k, t.element(), k->loc));
        if (t.array_len == 0) v.type.array_len = static_cast<int>(init.kids.size());
        while (static_cast<int>(v.elems.size()) < v.type.array_len) v.elems.push_back(zero_value(t.element(), loc));
        return v;
    }
    if (t.struct_id >= 0) {
        const StructInfo& s = prog.structs[t.struct_id];
        if (init.kids.size() != s.field_types.size())
            fail(init.loc, "struct '{}' has {} fields, the initialiser gives {}", s.name, s.field_types.size(),
                 init.kids.size());
        for (size_t i = 0; i < init.kids.size(); ++i)
            v.elems.push_back(init_value(*init.kids[i], s.field_types[i], init.kids[i]->loc));
        return v;
    }
    fail(init.loc, "an initialiser list {{...}} needs a struct or array type, not {}", type_str(t));
}

namespace {
// Where an assignment writes: a stored value, and a component when it is a triple's.
struct LRef {
    Value* v = nullptr;
    int comp = -1;
};
}  // namespace

void Lowerer::assign(const ast::Expr& lhs, const Value& rhs, SourceLoc loc) {
    if (rhs.poison) throw LowerError{};
    // Resolves lhs to a stored value (recursively through fields and indices).
    std::function<LRef(const ast::Expr&)> ref = [&](const ast::Expr& e) -> LRef {
        using K = ast::ExprKind;
        switch (e.kind) {
            case K::Ident: {
                Value* v = lookup(e.text);
                if (!v) fail(e.loc, "unknown variable '{}'", e.text);
                if (v->poison) throw LowerError{};
                return {v, -1};
            }
            case K::Field: {
                LRef base = ref(*e.kids[0]);
                if (base.comp >= 0) fail(e.loc, "cannot take field '{}' of a float", e.text);
                if (base.v->type.is_struct()) {
                    int i = prog.structs[base.v->type.struct_id].field_index(e.text);
                    if (i < 0)
                        fail(e.loc, "struct '{}' has no field '{}'", prog.structs[base.v->type.struct_id].name, e.text);
                    return {&base.v->elems[i], -1};
                }
                if (base.v->type.is_term() && is_triple(base.v->type.base) && component_of(e.text) >= 0)
                    return {base.v, component_of(e.text)};
                fail(e.loc, "{} has no field '{}'", type_str(base.v->type), e.text);
            }
            case K::Index: {
                // m[i][j] of a matrix addresses one entry.
                const ast::Expr& inner = *e.kids[0];
                int j = 0;
                auto const_index = [&](const ast::Expr& ie) {
                    Value iv = expr(ie);
                    int k;
                    if (!iv.type.is_term() || iv.type.base != Type::Int || !const_int_of(iv.term, k))
                        fail(ie.loc, "array index must be a constant int here");
                    return k;
                };
                if (inner.kind == K::Index) {
                    LRef mb = ref(*inner.kids[0]);
                    if (mb.comp < 0 && mb.v->type.is_matrix()) {
                        int i = const_index(*inner.kids[1]);
                        j = const_index(*e.kids[1]);
                        if (i < 0 || i > 3 || j < 0 || j > 3) fail(e.loc, "matrix index [{}][{}] out of range", i, j);
                        return {&mb.v->elems[i * 4 + j], -1};
                    }
                }
                LRef base = ref(inner);
                if (base.comp >= 0) fail(e.loc, "cannot index a float");
                j = const_index(*e.kids[1]);
                if (base.v->type.is_array()) {
                    if (j < 0 || j >= static_cast<int>(base.v->elems.size()))
                        fail(e.loc, "index {} out of range for {}", j, type_str(base.v->type));
                    return {&base.v->elems[j], -1};
                }
                if (base.v->type.is_term() && is_triple(base.v->type.base)) {
                    if (j < 0 || j > 2) fail(e.loc, "component index {} out of range (0..2)", j);
                    return {base.v, j};
                }
                fail(e.loc, "cannot index a {}", type_str(base.v->type));
            }
            default: fail(e.loc, "cannot assign to this expression (not a variable, field or element)");
        }
    };
    LRef r = ref(lhs);
    if (r.comp >= 0) {
        TermId f = m.convert(numeric_term(coerce(rhs, scalar_type(Type::Float), loc, "a component assignment"), loc,
                                          "a component assignment"),
                             Type::Float, loc);
        TermId c[3];
        for (int i = 0; i < 3; ++i) c[i] = i == r.comp ? f : m.component(r.v->term, i, loc);
        r.v->term = m.call(Fn::MakeTriple, r.v->type.base, {c[0], c[1], c[2]}, loc);
        return;
    }
    *r.v = coerce(rhs, r.v->type, loc, "an assignment");
}

// a[i] with an index known only per point: select(i <= k, a[k], ...) from the top
// element down, so an index below 0 reads a[0] and one past the end the last element
// (OSL clamps an out-of-range index the same way, after reporting it).
Value Lowerer::varying_element(const Value& array, TermId index, const ast::Expr& e) {
    const Value& last = array.elems.back();
    for (const Value& el : array.elems)
        if (!el.type.is_term() || !is_numeric(el.type.base) || !(el.type == last.type))
            fail(e.kids[1]->loc, "a varying index needs an array of numbers, not {}", type_str(array.type));
    const Type t = last.type.base;
    TermId r = last.term;
    for (int k = static_cast<int>(array.elems.size()) - 2; k >= 0; --k)
        r = m.call(Fn::Select, t,
                   {m.apply(Fn::Le, {index, m.const_int(k, e.loc)}, e.loc), array.elems[size_t(k)].term, r}, e.loc);
    return Value::of(last.type, r);
}

Value Lowerer::expr(const ast::Expr& e, const LType* hint) {
    using K = ast::ExprKind;
    switch (e.kind) {
        case K::IntLit:
            if (e.ival > INT32_MAX || e.ival < INT32_MIN) fail(e.loc, "integer literal {} out of range", e.text);
            return Value::of(scalar_type(Type::Int), m.const_int(static_cast<int>(e.ival), e.loc));
        case K::FloatLit:
            return Value::of(scalar_type(Type::Float), m.const_float(static_cast<float>(e.fval), e.loc));
        case K::StringLit: return Value::of(scalar_type(Type::String), m.const_string(e.text, e.loc));
        case K::Ident: {
            Value* v = lookup(e.text);
            if (!v) fail(e.loc, "unknown variable '{}'", e.text);
            if (v->poison) throw LowerError{};
            settle(*v);
            return *v;
        }
        case K::Unary: return unary_op(e.text, expr(*e.kids[0]), e.loc);
        case K::PreIncr:
        case K::PostIncr: {
            Value old = expr(*e.kids[0]);
            TermId x = numeric_term(old, e.loc, "'" + e.text + "'");
            TermId one = m.const_int(1, e.loc);
            Value nv = Value::of(old.type, m.apply(e.text == "++" ? Fn::Add : Fn::Sub, {x, one}, e.loc));
            nv = coerce(nv, old.type, e.loc, "'" + e.text + "'");
            assign(*e.kids[0], nv, e.loc);
            return e.kind == K::PreIncr ? nv : old;
        }
        case K::Binary: return binary_chain(e);
        case K::Assign: {
            Value cur = expr(*e.kids[0]);
            Value v;
            if (e.text == "=") {
                v = init_value(*e.kids[1], cur.type, e.loc);
            } else {
                std::string op = e.text.substr(0, e.text.size() - 1);
                v = coerce(binary_op(op, cur, expr(*e.kids[1], &cur.type), e.loc), cur.type, e.loc,
                           "'" + e.text + "'");
            }
            assign(*e.kids[0], v, e.loc);
            return v;
        }
        case K::Ternary: {
            TermId c = truth(expr(*e.kids[0]), e.kids[0]->loc);
            int k;
            if (const_int_of(c, k)) return expr(*e.kids[k ? 1 : 2], hint);
            Value a = expr(*e.kids[1], hint), b = expr(*e.kids[2], hint);
            if (!(a.type == b.type)) {
                // Unify: the null closure 0, or numeric widening.
                auto rank = [](const LType& t) {
                    if (t.is_closure()) return 3;
                    return t.base == Type::Int ? 0 : t.base == Type::Float ? 1 : 2;
                };
                if (rank(a.type) >= rank(b.type))
                    b = coerce(b, a.type, e.kids[2]->loc, "a conditional expression");
                else
                    a = coerce(a, b.type, e.kids[1]->loc, "a conditional expression");
            }
            return merge(c, a, b, e.loc);
        }
        case K::Call: return call(e, hint);
        case K::TypeCtor: {
            std::vector<Value> args;
            for (const auto& k : e.kids) args.push_back(expr(*k));
            return construct(resolve_type(e.type), args, e.loc, &e);
        }
        case K::Cast: {
            LType t = resolve_type(e.type);
            Value v = expr(*e.kids[0], &t);
            return coerce(v, t, e.loc, "a cast");
        }
        case K::Index: {
            const ast::Expr& inner = *e.kids[0];
            Value base = expr(inner);
            if (base.poison) throw LowerError{};
            Value iv = expr(*e.kids[1]);
            if (!iv.type.is_term() || (iv.type.base != Type::Int && iv.type.base != Type::Float))
                fail(e.kids[1]->loc, "array index must be an int, got {}", type_str(iv.type));
            int j;
            if (!const_int_of(iv.term, j)) {
                if (base.type.is_term() && is_triple(base.type.base)) {
                    // A varying component index: select among the three components.
                    TermId r = m.component(base.term, 2, e.loc);
                    for (int c = 1; c >= 0; --c)
                        r = m.call(Fn::Select, Type::Float,
                                   {m.apply(Fn::Eq, {iv.term, m.const_int(c, e.loc)}, e.loc),
                                    m.component(base.term, c, e.loc), r},
                                   e.loc);
                    return Value::of(scalar_type(Type::Float), r);
                }
                if (base.type.is_array() && !base.elems.empty()) return varying_element(base, iv.term, e);
                fail(e.kids[1]->loc, "array index must be a constant (arrays are unrolled; varying indices are not supported)");
            }
            if (base.type.is_array()) {
                if (j < 0 || j >= static_cast<int>(base.elems.size()))
                    fail(e.loc, "index {} out of range for {}", j, type_str(base.type));
                return base.elems[j];
            }
            if (base.type.is_term() && is_triple(base.type.base)) {
                if (j < 0 || j > 2) fail(e.loc, "component index {} out of range (0..2)", j);
                return Value::of(scalar_type(Type::Float), m.component(base.term, j, e.loc));
            }
            if (base.type.is_matrix()) {
                if (j < 0 || j > 3) fail(e.loc, "matrix row {} out of range (0..3)", j);
                Value row;
                row.type = LType{Type::Float, -1, 4};
                for (int c = 0; c < 4; ++c) row.elems.push_back(base.elems[j * 4 + c]);
                return row;
            }
            fail(e.loc, "cannot index a {}", type_str(base.type));
        }
        case K::Field: {
            Value base = expr(*e.kids[0]);
            if (base.poison) throw LowerError{};
            if (base.type.is_struct()) {
                const StructInfo& s = prog.structs[base.type.struct_id];
                int i = s.field_index(e.text);
                if (i < 0) fail(e.loc, "struct '{}' has no field '{}'", s.name, e.text);
                return base.elems[i];
            }
            if (base.type.is_term() && is_triple(base.type.base) && component_of(e.text) >= 0)
                return Value::of(scalar_type(Type::Float), m.component(base.term, component_of(e.text), e.loc));
            fail(e.loc, "{} has no field '{}'", type_str(base.type), e.text);
        }
        case K::BraceList:
            if (hint) return init_value(e, *hint, e.loc);
            fail(e.loc, "an initialiser list {{...}} is only allowed where its type is known");
    }
    fail(e.loc, "unsupported expression");
}

}  // namespace cl::lower
