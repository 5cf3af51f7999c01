// Rule expressions to typed templates: template nodes, conversions, names and
// operators. Calls are in compile_call.cpp.
#include <fmt/format.h>

#include <cmath>

#include "algebra/builtins.h"
#include "rewrite/compiler.h"

namespace cl::rw::detail {

TVal Compiler::closed(const ast::Expr& e) {
    Env env;
    return expr(e, env);
}

uint32_t Compiler::node(TOp op, Type t, int32_t a, std::initializer_list<uint32_t> kids) {
    return node_span(op, t, a, std::vector<uint32_t>(kids));
}

uint32_t Compiler::node_span(TOp op, Type t, int32_t a, const std::vector<uint32_t>& kids) {
    TNode n;
    n.op = op;
    n.type = t;
    n.a = a;
    n.nkids = uint16_t(kids.size());
    n.kids = uint32_t(rs_.tkids.size());
    rs_.tkids.insert(rs_.tkids.end(), kids.begin(), kids.end());
    rs_.tnodes.push_back(n);
    return uint32_t(rs_.tnodes.size() - 1);
}

uint32_t Compiler::constant(ConstValue c) {
    rs_.consts.push_back(std::move(c));
    return node(TOp::Const, rs_.consts.back().type, int32_t(rs_.consts.size() - 1), {});
}

uint32_t Compiler::const_float(float v) {
    ConstValue c;
    c.type = Type::Float;
    c.f[0] = c.f[1] = c.f[2] = v;
    return constant(c);
}

uint32_t Compiler::zero_of(Type t) {
    ConstValue c;
    c.type = t;
    if (t == Type::Normal) return node(TOp::Global, Type::Normal, int32_t(GlobalId::N), {});
    return constant(c);
}

TVal Compiler::coerce(TVal v, Type to, SourceLoc loc, const std::string& what) {
    if (!v.ok() || v.type == to) return v;
    bool okconv = (is_triple(to) && (is_scalar(v.type) || is_triple(v.type))) ||
                  (to == Type::Float && v.type == Type::Int);
    if (okconv) return {node(TOp::Convert, to, 0, {v.node}), to};
    if (to == Type::Int && v.type == Type::Float) {
        const TNode& n = rs_.tnodes[v.node];
        if (n.op == TOp::Const && std::floor(rs_.consts[n.a].f[0]) == rs_.consts[n.a].f[0]) {
            ConstValue c;
            c.type = Type::Int;
            c.i = int(rs_.consts[n.a].f[0]);
            return {constant(c), Type::Int};
        }
        return {node(TOp::Convert, Type::Int, 0, {v.node}), Type::Int};
    }
    diag_.error(loc, "{} expects {}, got {}", what, tname(to), tname(v.type));
    return {};
}

Type Compiler::widen_operands(TVal& a, TVal& b) {
    Type ts[2] = {a.type, b.type};
    Type r = widest_type(ts);
    // Left operand first: the template nodes are numbered in evaluation order.
    for (TVal* v : {&a, &b})
        if (v->type != r && !(is_triple(v->type) && is_triple(r))) *v = {node(TOp::Convert, r, 0, {v->node}), r};
    return r;
}

TVal Compiler::name(const ast::Expr& e, Env& env) {
    if (e.text == "_") {
        diag_.error(e.loc, "the wildcard '_' may only appear in a pattern");
        return {};
    }
    if (env.params) {
        for (auto& [n, v] : *env.params)
            if (n == e.text) return v;
    } else if (env.vars) {
        for (Var& v : *env.vars) {
            if (v.name != e.text) continue;
            ++v.uses;
            if (v.whole_child >= 0) {
                diag_.error(e.loc, "'{}' stands for a whole normal form; it can only be the replacement itself", e.text);
                return {};
            }
            return {node(TOp::Slot, v.type, v.slot, {}), v.type};
        }
    }
    if (int o = rs_.option_index(e.text); o >= 0) return {node(TOp::Option, Type::Float, o, {}), Type::Float};
    if (auto g = global_from_name(e.text)) {
        Type t = global_type(*g);
        return {node(TOp::Global, t, int32_t(*g), {}), t};
    }
    diag_.error(e.loc, "unbound name '{}'", e.text);
    return {};
}

TVal Compiler::binary(const ast::Expr& e, Env& env) {
    TVal a = expr(*e.a, env), b = expr(*e.b, env);
    if (!a.ok() || !b.ok()) return {};
    const std::string& op = e.text;
    bool ca = a.type == Type::Closure, cb = b.type == Type::Closure;
    if (ca || cb) {
        if (op == "+" && ca && cb) return {node(TOp::Add, Type::Closure, 0, {a.node, b.node}), Type::Closure};
        if (op == "*" && ca != cb) {
            TVal w = coerce(ca ? b : a, Type::Color, e.loc, "a closure weight");
            if (!w.ok()) return {};
            return {node(TOp::Scale, Type::Closure, 0, {w.node, (ca ? a : b).node}), Type::Closure};
        }
        diag_.error(e.loc, "operator '{}' is not defined for {} and {} (closures only add, and scale by a value)", op,
                    tname(a.type), tname(b.type));
        return {};
    }
    if (a.type == Type::String || b.type == Type::String) {
        if ((op == "==" || op == "!=") && a.type == b.type)
            return {node(TOp::Call, Type::Int, int32_t(op == "==" ? Fn::Eq : Fn::Ne), {a.node, b.node}), Type::Int};
        diag_.error(e.loc, "operator '{}' is not defined for {} and {}", op, tname(a.type), tname(b.type));
        return {};
    }
    static const std::pair<const char*, Fn> arith_ops[] = {
        {"+", Fn::Add}, {"-", Fn::Sub}, {"*", Fn::Mul}, {"/", Fn::Div}, {"%", Fn::Mod}};
    for (auto& [s, fn] : arith_ops) {
        if (op != s) continue;
        Type r = widen_operands(a, b);
        return {node(TOp::Call, r, int32_t(fn), {a.node, b.node}), r};
    }
    static const std::pair<const char*, Fn> cmp_ops[] = {{"==", Fn::Eq}, {"!=", Fn::Ne}, {"<", Fn::Lt},
                                                         {"<=", Fn::Le}, {">", Fn::Gt},  {">=", Fn::Ge},
                                                         {"&&", Fn::And}, {"||", Fn::Or}};
    for (auto& [s, fn] : cmp_ops) {
        if (op != s) continue;
        widen_operands(a, b);
        return {node(TOp::Call, Type::Int, int32_t(fn), {a.node, b.node}), Type::Int};
    }
    diag_.error(e.loc, "unknown operator '{}'", op);
    return {};
}

TVal Compiler::expr(const ast::Expr& e, Env& env) {
    switch (e.kind) {
        case ast::ExprKind::Number: return {const_float(float(e.num)), Type::Float};
        case ast::ExprKind::String: {
            ConstValue c;
            c.type = Type::String;
            c.s = e.text;
            return {constant(c), Type::String};
        }
        case ast::ExprKind::Name: return name(e, env);
        case ast::ExprKind::Unary: {
            TVal a = expr(*e.a, env);
            if (!a.ok()) return {};
            if (!is_numeric(a.type)) {
                diag_.error(e.loc, "operator '{}' is not defined for {}", e.text, tname(a.type));
                return {};
            }
            if (e.text == "!") return {node(TOp::Call, Type::Int, int32_t(Fn::Not), {a.node}), Type::Int};
            return {node(TOp::Call, a.type, int32_t(Fn::Neg), {a.node}), a.type};
        }
        case ast::ExprKind::Binary: return binary(e, env);
        case ast::ExprKind::Ternary: {
            TVal c = expr(*e.a, env), x = expr(*e.b, env), y = expr(*e.c, env);
            if (!c.ok() || !x.ok() || !y.ok()) return {};
            if (!is_scalar(c.type) || !is_numeric(x.type) || !is_numeric(y.type)) {
                diag_.error(e.loc, "'?:' needs a scalar condition and two values");
                return {};
            }
            Type ts[2] = {x.type, y.type};
            Type r = widest_type(ts);
            x = coerce(x, r, e.b->loc, "'?:' branch");
            y = coerce(y, r, e.c->loc, "'?:' branch");
            if (!x.ok() || !y.ok()) return {};
            return {node(TOp::Select, r, 0, {c.node, x.node, y.node}), r};
        }
        case ast::ExprKind::Call: return call(e, env);
    }
    return {};
}

}  // namespace cl::rw::detail
