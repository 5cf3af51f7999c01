// The rule compiler: declarations -> typed templates, rules and BURS tables.
#include "rewrite/rule_compiler.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "algebra/builtins.h"

namespace cl::rw {

namespace {

constexpr uint32_t kBad = 0xffffffffu;
constexpr int kMaxInline = 32;  // user-function inlining depth: catches recursion

struct TVal {
    uint32_t node = kBad;
    Type type = Type::Void;
    bool ok() const { return node != kBad; }
};

// A name bound in a rule or normal form: a pattern variable, a where-binding or a
// field. A whole-state variable stands for a child normal form as a whole.
struct Var {
    std::string name;
    SourceLoc loc;
    uint16_t slot = 0;
    Type type = Type::Void;
    int uses = 0;
    int whole_child = -1;
    bool is_field = false;
};

struct Env {
    std::vector<Var>* vars = nullptr;
    const std::vector<std::pair<std::string, TVal>>* params = nullptr;  // inside a func
    int depth = 0;
};

std::optional<Type> field_type(std::string_view s) {
    if (s == "color") return Type::Color;
    if (s == "float") return Type::Float;
    if (s == "int") return Type::Int;
    if (s == "normal") return Type::Normal;
    if (s == "vector") return Type::Vector;
    if (s == "point") return Type::Point;
    if (s == "string") return Type::String;
    return std::nullopt;
}

std::optional<ClosureKind> kind_from_name(std::string_view s) {
    if (s == "bsdf") return ClosureKind::Bsdf;
    if (s == "bssrdf") return ClosureKind::Bssrdf;
    if (s == "edf") return ClosureKind::Edf;
    if (s == "vdf") return ClosureKind::Vdf;
    if (s == "special") return ClosureKind::Special;
    return std::nullopt;
}

std::string tname(Type t) { return std::string(type_name(t)); }

class Compiler {
public:
    Compiler(RuleSet& rs, Diagnostics& diag) : rs_(rs), diag_(diag), cat_(*rs.catalog) {}

    void declare_funcs(const ast::File& f) {
        for (const ast::FuncDecl& fn : f.funcs) {
            if (funcs_.count(fn.name)) {
                diag_.error(fn.loc, "function '{}' is defined twice", fn.name);
                diag_.note(funcs_[fn.name]->loc, "first definition of '{}' is here", fn.name);
                continue;
            }
            if (builtin_from_name(fn.name) || cat_.find(fn.name))
                diag_.warning(fn.loc, "function '{}' hides the built-in or closure of that name", fn.name);
            funcs_[fn.name] = &fn;
        }
    }

    void options(const ast::File& f) {
        for (const ast::OptionDecl& o : f.options) {
            if (rs_.option_index(o.name) >= 0) {
                diag_.error(o.loc, "option '{}' is declared twice", o.name);
                continue;
            }
            rs_.options.push_back({o.name, o.value, o.loc});
        }
    }

    void normals(const ast::File& f) {
        // Declare every state first so that realisations and rules may name any.
        for (const ast::NormalDecl& nd : f.normals) {
            if (rs_.state_index(nd.name) >= 0) {
                diag_.error(nd.loc, "normal form '{}' is declared twice", nd.name);
                continue;
            }
            if (cat_.find(nd.name))
                diag_.error(nd.loc, "normal form '{}' has the name of a catalog closure", nd.name);
            NormalForm n;
            n.name = nd.name;
            n.loc = nd.loc;
            for (const ast::FieldDecl& fd : nd.fields) {
                auto t = field_type(fd.type);
                if (!t) {
                    diag_.error(fd.type_loc, "unknown field type '{}' (expected color, float, int, normal, vector, point or string)", fd.type);
                    t = Type::Float;
                }
                for (const Field& other : n.fields)
                    if (other.name == fd.name) diag_.error(fd.loc, "field '{}' is declared twice", fd.name);
                Field fl;
                fl.name = fd.name;
                fl.type = *t;
                fl.loc = fd.loc;
                n.fields.push_back(fl);
            }
            rs_.states.push_back(std::move(n));
            decls_.push_back(&nd);
        }
        for (size_t s = 0; s < rs_.states.size(); ++s) {
            NormalForm& n = rs_.states[s];
            const ast::NormalDecl& nd = *decls_[s];
            for (size_t i = 0; i < n.fields.size(); ++i) {
                Field& fl = n.fields[i];
                Env env;
                if (nd.fields[i].default_value) {
                    TVal v = coerce(expr(*nd.fields[i].default_value, env), fl.type, nd.fields[i].default_value->loc,
                                    "default of field '" + fl.name + "'");
                    fl.default_tmpl = v.ok() ? v.node : zero_of(fl.type);
                } else {
                    fl.default_tmpl = zero_of(fl.type);
                }
            }
            std::vector<Var> vars;
            for (size_t i = 0; i < n.fields.size(); ++i)
                vars.push_back({n.fields[i].name, n.fields[i].loc, uint16_t(i), n.fields[i].type, 0, -1, true});
            Env env{&vars, nullptr, 0};
            const ast::Expr& re = *nd.realisation;
            if (re.kind == ast::ExprKind::Number && re.num == 0) {
                n.is_null = true;
                n.realise_tmpl = node(TOp::Null, Type::Closure, 0, {});
            } else {
                TVal v = expr(re, env);
                if (v.ok() && v.type != Type::Closure)
                    diag_.error(re.loc, "the realisation of '{}' must be a closure expression, got {}", n.name, tname(v.type));
                n.realise_tmpl = v.ok() ? v.node : node(TOp::Null, Type::Closure, 0, {});
            }
            for (const Var& v : vars)
                if (v.uses == 0)
                    diag_.error(v.loc, "field '{}' of '{}' is not used by its realisation, so the output would lose it",
                                v.name, n.name);
            if (n.is_null) {
                if (rs_.null_state >= 0) {
                    diag_.error(n.loc, "two normal forms realise as the null closure ('{}' and '{}')",
                                rs_.states[rs_.null_state].name, n.name);
                } else if (!n.fields.empty()) {
                    diag_.error(n.loc, "the null normal form '{}' cannot have fields", n.name);
                } else {
                    rs_.null_state = int(s);
                }
            }
        }
    }

    void rule(const ast::RuleDecl& rd) {
        size_t errors_before = diag_.error_count();
        Rule r;
        r.name = rd.name;
        r.loc = rd.loc;
        std::vector<Var> vars;
        if (!pattern(*rd.pattern, r, vars)) return;
        Env env{&vars, nullptr, 0};
        // where-bindings first (each may use the earlier ones), then guards, then the
        // replacement; the rewriter evaluates them in the same order.
        for (const ast::Clause& c : rd.clauses) {
            if (c.kind != ast::Clause::Where) continue;
            TVal v = expr(*c.expr, env);
            if (!v.ok()) continue;
            if (v.type == Type::Closure) {
                diag_.error(c.expr->loc, "a where-binding must be a value, not a closure");
                continue;
            }
            for (const Var& o : vars)
                if (o.name == c.name) diag_.error(c.name_loc, "'{}' is already bound in rule '{}'", c.name, rd.name);
            uint16_t slot = uint16_t(vars.size());
            vars.push_back({c.name, c.name_loc, slot, v.type, 0, -1, false});
            r.wheres.emplace_back(slot, v.node);
        }
        for (const ast::Clause& c : rd.clauses) {
            if (c.kind == ast::Clause::Where) continue;
            TVal v = expr(*c.expr, env);
            if (!v.ok()) continue;
            if (!is_scalar(v.type)) {
                diag_.error(c.expr->loc, "a guard must be an int or float condition, got {}", tname(v.type));
                continue;
            }
            r.guards.push_back({c.kind == ast::Clause::Maybe, v.node, c.loc});
        }
        replacement(*rd.replacement, r, env);
        // After another error of this rule a variable may look unused only because the
        // expression using it did not compile: do not pile on.
        for (const Var& v : vars)
            if (v.uses == 0 && v.name != "_" && diag_.error_count() == errors_before)
                diag_.error(v.loc, "variable '{}' is bound but never used (write '_' to ignore a value)", v.name);
        r.nslots = uint16_t(vars.size());
        if (vars.size() > 64) diag_.error(rd.loc, "rule '{}' binds more than 64 names", rd.name);
        rs_.rules.push_back(std::move(r));
    }

    TVal closed(const ast::Expr& e) {
        Env env;
        return expr(e, env);
    }

private:
    // ---- template construction ------------------------------------------------
    uint32_t node(TOp op, Type t, int32_t a, std::initializer_list<uint32_t> kids) {
        return node_span(op, t, a, std::vector<uint32_t>(kids));
    }
    uint32_t node_span(TOp op, Type t, int32_t a, const std::vector<uint32_t>& kids) {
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
    uint32_t constant(ConstValue c) {
        rs_.consts.push_back(std::move(c));
        return node(TOp::Const, rs_.consts.back().type, int32_t(rs_.consts.size() - 1), {});
    }
    uint32_t const_float(float v) {
        ConstValue c;
        c.type = Type::Float;
        c.f[0] = c.f[1] = c.f[2] = v;
        return constant(c);
    }
    uint32_t zero_of(Type t) {
        ConstValue c;
        c.type = t;
        if (t == Type::Normal) return node(TOp::Global, Type::Normal, int32_t(GlobalId::N), {});
        return constant(c);
    }

    // Converts a value to type `to`, as OSL would for an argument: scalars widen to
    // triples, ints to floats, triple kinds convert, integral constants become ints.
    TVal coerce(TVal v, Type to, SourceLoc loc, const std::string& what) {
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

    // ---- expressions ----------------------------------------------------------------
    TVal name(const ast::Expr& e, Env& env) {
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

    TVal arith(Fn fn, TVal a, TVal b, SourceLoc loc) {
        Type ts[2] = {a.type, b.type};
        Type r = widest_type(ts);
        auto widen = [&](TVal v) {
            if (v.type == r || (is_triple(v.type) && is_triple(r))) return v;
            return TVal{node(TOp::Convert, r, 0, {v.node}), r};
        };
        a = widen(a);
        b = widen(b);
        (void)loc;
        return {node(TOp::Call, r, int32_t(fn), {a.node, b.node}), r};
    }

    TVal binary(const ast::Expr& e, Env& env) {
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
        for (auto& [s, fn] : arith_ops)
            if (op == s) return arith(fn, a, b, e.loc);
        static const std::pair<const char*, Fn> cmp_ops[] = {{"==", Fn::Eq}, {"!=", Fn::Ne}, {"<", Fn::Lt},
                                                             {"<=", Fn::Le}, {">", Fn::Gt},  {">=", Fn::Ge},
                                                             {"&&", Fn::And}, {"||", Fn::Or}};
        for (auto& [s, fn] : cmp_ops) {
            if (op != s) continue;
            Type ts[2] = {a.type, b.type};
            Type r = widest_type(ts);
            auto widen = [&](TVal v) {
                if (v.type == r || (is_triple(v.type) && is_triple(r))) return v;
                return TVal{node(TOp::Convert, r, 0, {v.node}), r};
            };
            return {node(TOp::Call, Type::Int, int32_t(fn), {widen(a).node, widen(b).node}), Type::Int};
        }
        diag_.error(e.loc, "unknown operator '{}'", op);
        return {};
    }

    TVal call(const ast::Expr& e, Env& env) {
        const std::string& fname = e.text;
        auto positional = [&](size_t lo, size_t hi) {
            for (const ast::Arg& a : e.args)
                if (!a.name.empty()) {
                    diag_.error(a.name_loc, "'{}' takes no named arguments", fname);
                    return false;
                }
            if (e.args.size() < lo || e.args.size() > hi) {
                if (lo == hi)
                    diag_.error(e.loc, "'{}' takes {} argument{}, got {}", fname, lo, lo == 1 ? "" : "s", e.args.size());
                else
                    diag_.error(e.loc, "'{}' takes {} to {} arguments, got {}", fname, lo, hi, e.args.size());
                return false;
            }
            return true;
        };
        auto args = [&]() {
            std::vector<TVal> v;
            for (const ast::Arg& a : e.args) v.push_back(expr(*a.value, env));
            return v;
        };
        auto all_ok = [](const std::vector<TVal>& v) {
            for (const TVal& x : v)
                if (!x.ok()) return false;
            return true;
        };
        // User functions are inlined: the body is compiled with its parameters bound
        // to the caller's argument templates.
        if (auto it = funcs_.find(fname); it != funcs_.end()) {
            const ast::FuncDecl& fn = *it->second;
            if (!positional(fn.params.size(), fn.params.size())) return {};
            if (env.depth >= kMaxInline) {
                diag_.error(e.loc, "function '{}' calls itself (inlining deeper than {})", fname, kMaxInline);
                return {};
            }
            std::vector<TVal> vs = args();
            if (!all_ok(vs)) return {};
            std::vector<std::pair<std::string, TVal>> params;
            for (size_t i = 0; i < vs.size(); ++i) params.emplace_back(fn.params[i], vs[i]);
            Env inner{nullptr, &params, env.depth + 1};
            used_funcs_.insert({fname, true});
            return expr(*fn.body, inner);
        }
        if (fname == "same") {
            if (!positional(2, 2)) return {};
            std::vector<TVal> vs = args();
            if (!all_ok(vs)) return {};
            return {node(TOp::Same, Type::Int, 0, {vs[0].node, vs[1].node}), Type::Int};
        }
        if (fname == "array_mean") {
            if (!positional(1, 1)) return {};
            std::vector<TVal> vs = args();
            if (!all_ok(vs)) return {};
            if (vs[0].type != Type::Array) {
                diag_.error(e.loc, "array_mean expects a colour array, got {}", tname(vs[0].type));
                return {};
            }
            return {node(TOp::ArrayMean, Type::Color, 0, {vs[0].node}), Type::Color};
        }
        if (fname == "layer") {
            if (!positional(2, 2)) return {};
            std::vector<TVal> vs = args();
            if (!all_ok(vs)) return {};
            for (size_t i = 0; i < 2; ++i)
                if (vs[i].type != Type::Closure) {
                    diag_.error(e.args[i].value->loc, "layer() expects closures, got {}", tname(vs[i].type));
                    return {};
                }
            return {node(TOp::Layer, Type::Closure, 0, {vs[0].node, vs[1].node}), Type::Closure};
        }
        if (auto t = field_type(fname); t && fname != "string") {
            // Type constructors: color(x), color(r, g, b), float(x), int(x).
            if (!positional(1, is_triple(*t) ? 3 : 1)) return {};
            std::vector<TVal> vs = args();
            if (!all_ok(vs)) return {};
            if (vs.size() == 1) {
                TVal v = vs[0];
                const TNode& n = rs_.tnodes[v.node];
                if (n.op == TOp::Call && builtin_info(Fn(n.a)).result == ResultRule::Context) {
                    // A context-typed built-in (texture, noise) takes the constructor's type.
                    rs_.tnodes[v.node].type = *t;
                    return {v.node, *t};
                }
                if (!is_triple(*t) && is_triple(v.type)) {
                    diag_.error(e.loc, "cannot convert {} to {}", tname(v.type), fname);
                    return {};
                }
                return coerce(v, *t, e.loc, fname + "()");
            }
            if (vs.size() != 3) {
                diag_.error(e.loc, "'{}' takes 1 or 3 arguments, got {}", fname, vs.size());
                return {};
            }
            std::vector<uint32_t> k;
            for (size_t i = 0; i < 3; ++i) {
                TVal c = coerce(vs[i], Type::Float, e.args[i].value->loc, fname + "() component");
                if (!c.ok()) return {};
                k.push_back(c.node);
            }
            return {node_span(TOp::Call, *t, int32_t(Fn::MakeTriple), k), *t};
        }
        if (const ClosureDecl* d = cat_.find(fname)) return closure_call(e, *d, env);
        if (auto fn = builtin_from_name(fname)) {
            const BuiltinInfo& info = builtin_info(*fn);
            if (!positional(info.min_args, info.max_args)) return {};
            std::vector<TVal> vs = args();
            if (!all_ok(vs)) return {};
            std::vector<Type> ts;
            for (const TVal& v : vs) {
                if (v.type == Type::Closure) {
                    diag_.error(e.loc, "'{}' takes values, not closures", fname);
                    return {};
                }
                ts.push_back(v.type);
            }
            Type r = info.result == ResultRule::Context ? Type::Color : builtin_result_type(*fn, ts);
            if (*fn == Fn::Luminance && is_scalar(ts[0])) vs[0] = coerce(vs[0], Type::Color, e.loc, "luminance()");
            std::vector<uint32_t> k;
            for (TVal v : vs) {
                if (info.result == ResultRule::Widest && is_numeric(v.type) && v.type != r &&
                    !(is_triple(v.type) && is_triple(r)))
                    v = coerce(v, r, e.loc, fname + "()");
                k.push_back(v.node);
            }
            return {node_span(TOp::Call, r, int32_t(*fn), k), r};
        }
        if (rs_.state_index(fname) >= 0) {
            diag_.error(e.loc, "normal form '{}' can only be a pattern or a replacement, not part of an expression", fname);
            return {};
        }
        diag_.error(e.loc, "unknown function '{}'", fname);
        return {};
    }

    // A catalog closure call: positional params (trailing defaults may be omitted),
    // keywords by name; every argument is filled in, as closure terms require.
    TVal closure_call(const ast::Expr& e, const ClosureDecl& d, Env& env) {
        std::vector<uint32_t> k(d.arity(), kBad);
        size_t pos = 0;
        bool ok = true;
        for (const ast::Arg& a : e.args) {
            size_t idx;
            if (a.name.empty()) {
                if (pos >= d.params.size()) {
                    diag_.error(a.value->loc, "too many arguments for '{}' ({} expected)", d.name, d.params.size());
                    return {};
                }
                idx = pos++;
            } else {
                int ki = d.keyword_index(a.name);
                if (ki < 0) {
                    diag_.error(a.name_loc, "'{}' has no keyword argument '{}'", d.name, a.name);
                    ok = false;
                    continue;
                }
                idx = d.params.size() + size_t(ki);
            }
            const ClosureParam& p = idx < d.params.size() ? d.params[idx] : d.keywords[idx - d.params.size()];
            Type want = p.array_len > 0 ? Type::Array : p.type;
            TVal v = coerce(expr(*a.value, env), want, a.value->loc, "argument '" + p.name + "' of " + d.name);
            if (!v.ok()) {
                ok = false;
                continue;
            }
            k[idx] = v.node;
        }
        for (size_t i = 0; i < k.size(); ++i) {
            if (k[i] != kBad) continue;
            const ClosureParam& p = i < d.params.size() ? d.params[i] : d.keywords[i - d.params.size()];
            if (!p.has_default && i < d.params.size()) {
                diag_.error(e.loc, "'{}' needs argument '{}' ({})", d.name, p.name, tname(p.type));
                ok = false;
                continue;
            }
            ConstValue c;
            c.type = p.type;
            c.f[0] = c.f[1] = c.f[2] = float(p.num_default);
            c.i = int(p.num_default);
            c.s = p.str_default;
            k[i] = constant(c);
        }
        if (!ok) return {};
        return {node_span(TOp::Closure, Type::Closure, int32_t(d.id), k), Type::Closure};
    }

    TVal expr(const ast::Expr& e, Env& env) {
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

    // ---- patterns ---------------------------------------------------------------------
    // Binds variable `n` to a source; a repeated name becomes an equality test.
    bool bind(const ast::Expr& n, Binding b, Type t, Rule& r, std::vector<Var>& vars) {
        if (n.kind != ast::ExprKind::Name) {
            diag_.error(n.loc, "a pattern argument must be a variable name or '_' (use an 'if' guard to test values)");
            return false;
        }
        if (n.text == "_") return true;
        for (Var& v : vars) {
            if (v.name != n.text) continue;
            if (v.whole_child >= 0 || v.type != t) {
                diag_.error(n.loc, "'{}' is bound twice with different types ({} and {})", n.text, tname(v.type), tname(t));
                return false;
            }
            ++v.uses;  // a repeated variable is used by its equality test
            b.slot = v.slot;
            b.equality = true;
            r.binds.push_back(b);
            return true;
        }
        b.slot = uint16_t(vars.size());
        vars.push_back({n.text, n.loc, b.slot, t, 0, -1, false});
        r.binds.push_back(b);
        return true;
    }

    bool child_pattern(const ast::Expr& e, int child, Rule& r, std::vector<Var>& vars) {
        if (e.kind == ast::ExprKind::Name) {
            if (int s = rs_.state_index(e.text); s >= 0) {
                r.child[child].state = s;
                return true;
            }
            r.child[child].state = -1;
            if (e.text != "_") {
                for (const Var& v : vars)
                    if (v.name == e.text) {
                        diag_.error(e.loc, "'{}' is bound twice in the pattern", e.text);
                        return false;
                    }
                vars.push_back({e.text, e.loc, uint16_t(vars.size()), Type::Closure, 0, child, false});
            }
            return true;
        }
        if (e.kind != ast::ExprKind::Call || rs_.state_index(e.text) < 0) {
            diag_.error(e.loc, "expected a normal form of target '{}' or a variable here{}", rs_.target,
                        e.kind == ast::ExprKind::Call && cat_.find(e.text)
                            ? " (children are matched after rewriting, so they are normal forms, not closures)"
                            : "");
            return false;
        }
        int s = rs_.state_index(e.text);
        const NormalForm& nf = rs_.states[s];
        r.child[child].state = s;
        size_t pos = 0;
        for (const ast::Arg& a : e.args) {
            size_t idx;
            if (a.name.empty()) {
                idx = pos++;
            } else {
                idx = nf.fields.size();
                for (size_t i = 0; i < nf.fields.size(); ++i)
                    if (nf.fields[i].name == a.name) idx = i;
                if (idx == nf.fields.size()) {
                    diag_.error(a.name_loc, "'{}' has no field '{}'", nf.name, a.name);
                    return false;
                }
            }
            if (idx >= nf.fields.size()) {
                diag_.error(a.value->loc, "'{}' has {} fields, got more", nf.name, nf.fields.size());
                return false;
            }
            Binding b;
            b.kind = Binding::Field;
            b.child = uint8_t(child);
            b.index = uint16_t(idx);
            if (!bind(*a.value, b, nf.fields[idx].type, r, vars)) return false;
        }
        if (pos != 0 && pos != nf.fields.size()) {
            diag_.error(e.loc, "'{}' has {} fields, the pattern gives {} (name fields, e.g. N = n, to give fewer)", nf.name,
                        nf.fields.size(), pos);
            return false;
        }
        return true;
    }

    bool pattern(const ast::Expr& e, Rule& r, std::vector<Var>& vars) {
        if (e.kind == ast::ExprKind::Binary && e.text == "+") {
            r.shape = Shape::Add;
            return child_pattern(*e.a, 0, r, vars) && child_pattern(*e.b, 1, r, vars);
        }
        if (e.kind == ast::ExprKind::Binary && e.text == "*") {
            r.shape = Shape::Scale;
            Binding b;
            b.kind = Binding::Weight;
            if (e.a->kind != ast::ExprKind::Name || rs_.state_index(e.a->text) >= 0) {
                diag_.error(e.a->loc, "a scaled pattern is 'w * Form(...)' with w a variable for the colour weight");
                return false;
            }
            return bind(*e.a, b, Type::Color, r, vars) && child_pattern(*e.b, 1, r, vars);
        }
        if (e.kind == ast::ExprKind::Call && e.text == "layer") {
            r.shape = Shape::Layer;
            if (e.args.size() != 2) {
                diag_.error(e.loc, "layer(top, base) takes 2 arguments, got {}", e.args.size());
                return false;
            }
            return child_pattern(*e.args[0].value, 0, r, vars) && child_pattern(*e.args[1].value, 1, r, vars);
        }
        if (e.kind == ast::ExprKind::Call && e.text == "any") {
            r.shape = Shape::Leaf;
            if (e.args.size() != 1 || e.args[0].value->kind != ast::ExprKind::Name) {
                diag_.error(e.loc, "any(KIND) takes one of bsdf, bssrdf, edf, vdf, special, opaque");
                return false;
            }
            const ast::Expr& k = *e.args[0].value;
            if (k.text == "opaque") {
                r.leaf_opaque = true;
                return true;
            }
            auto kind = kind_from_name(k.text);
            if (!kind) {
                diag_.error(k.loc, "unknown closure kind '{}' (bsdf, bssrdf, edf, vdf, special, opaque)", k.text);
                return false;
            }
            for (const ClosureDecl& d : cat_.all())
                if (d.kind == *kind && d.variant.empty()) r.leaf_ids.push_back(d.id);
            return true;
        }
        if (e.kind == ast::ExprKind::Call) {
            const ClosureDecl* d = cat_.find(e.text);
            if (!d) {
                diag_.error(e.loc, "'{}' is not a catalog closure{}", e.text,
                            rs_.state_index(e.text) >= 0 ? " (a normal form alone is already terminal: no rule needed)" : "");
                return false;
            }
            if (d->kind == ClosureKind::Combinator) {
                diag_.error(e.loc, "write layer(top, base) for the layer combinator");
                return false;
            }
            r.shape = Shape::Leaf;
            r.leaf_ids.push_back(d->id);
            size_t pos = 0;
            for (const ast::Arg& a : e.args) {
                size_t idx;
                if (a.name.empty()) {
                    idx = pos++;
                    if (idx >= d->params.size()) {
                        diag_.error(a.value->loc, "'{}' has {} parameter{}, the pattern gives more", d->name, d->params.size(),
                                    d->params.size() == 1 ? "" : "s");
                        return false;
                    }
                } else {
                    int ki = d->keyword_index(a.name);
                    if (ki < 0) {
                        diag_.error(a.name_loc, "'{}' has no keyword argument '{}'", d->name, a.name);
                        return false;
                    }
                    idx = d->params.size() + size_t(ki);
                }
                const ClosureParam& p = idx < d->params.size() ? d->params[idx] : d->keywords[idx - d->params.size()];
                Binding b;
                b.kind = Binding::Arg;
                b.index = uint16_t(idx);
                if (!bind(*a.value, b, p.array_len > 0 ? Type::Array : p.type, r, vars)) return false;
            }
            if (pos != d->params.size()) {
                std::string sig;
                for (const ClosureParam& p : d->params) sig += (sig.empty() ? "" : ", ") + p.name;
                diag_.error(e.loc, "'{}' has {} parameters ({}), the pattern gives {}", d->name, d->params.size(), sig, pos);
                return false;
            }
            return true;
        }
        diag_.error(e.loc, "a pattern is a closure call, any(KIND), A + B, w * A or layer(A, B)");
        return false;
    }

    void replacement(const ast::Expr& e, Rule& r, Env& env) {
        std::string forms;
        for (const NormalForm& n : rs_.states) forms += (forms.empty() ? "" : ", ") + n.name;
        if (e.kind == ast::ExprKind::Name) {
            for (Var& v : *env.vars)
                if (v.name == e.text && v.whole_child >= 0) {
                    ++v.uses;
                    r.passthrough = v.whole_child;
                    return;
                }
        }
        if ((e.kind != ast::ExprKind::Name && e.kind != ast::ExprKind::Call) || rs_.state_index(e.text) < 0) {
            diag_.error(e.loc, "the replacement must be a normal form of target '{}' ({}) or a variable bound to a whole child",
                        rs_.target, forms);
            return;
        }
        int s = rs_.state_index(e.text);
        const NormalForm& nf = rs_.states[s];
        r.result_state = s;
        r.field_tmpls.assign(nf.fields.size(), kBad);
        size_t pos = 0;
        for (const ast::Arg& a : e.args) {
            size_t idx;
            if (a.name.empty()) {
                idx = pos++;
            } else {
                idx = nf.fields.size();
                for (size_t i = 0; i < nf.fields.size(); ++i)
                    if (nf.fields[i].name == a.name) idx = i;
                if (idx == nf.fields.size()) {
                    diag_.error(a.name_loc, "'{}' has no field '{}'", nf.name, a.name);
                    continue;
                }
            }
            if (idx >= nf.fields.size()) {
                diag_.error(a.value->loc, "'{}' has {} fields, got more", nf.name, nf.fields.size());
                return;
            }
            if (r.field_tmpls[idx] != kBad) diag_.error(a.value->loc, "field '{}' is given twice", nf.fields[idx].name);
            TVal v = coerce(expr(*a.value, env), nf.fields[idx].type, a.value->loc, "field '" + nf.fields[idx].name + "'");
            r.field_tmpls[idx] = v.ok() ? v.node : nf.fields[idx].default_tmpl;
        }
        for (size_t i = 0; i < nf.fields.size(); ++i)
            if (r.field_tmpls[i] == kBad) r.field_tmpls[i] = nf.fields[i].default_tmpl;
    }

public:
    std::unordered_map<std::string, bool> used_funcs_;
    std::unordered_map<std::string, const ast::FuncDecl*> funcs_;

private:
    RuleSet& rs_;
    Diagnostics& diag_;
    const Catalog& cat_;
    std::vector<const ast::NormalDecl*> decls_;
};

// Fills the tables: each cell lists, in file order, the rules whose pattern covers it.
void build_tables(RuleSet& rs) {
    size_t S = rs.nstates();
    auto fill = [&](std::vector<Cell>& cells, size_t n, auto&& candidates_for) {
        cells.assign(n, {});
        for (size_t c = 0; c < n; ++c) {
            cells[c].begin = uint32_t(rs.candidates.size());
            candidates_for(c);
            cells[c].count = uint32_t(rs.candidates.size()) - cells[c].begin;
        }
    };
    auto matches = [](const ChildPattern& p, size_t s) { return p.state < 0 || size_t(p.state) == s; };
    fill(rs.leaf, rs.catalog->size() + 1, [&](size_t c) {
        for (size_t i = 0; i < rs.rules.size(); ++i) {
            const Rule& r = rs.rules[i];
            if (r.shape != Shape::Leaf) continue;
            bool hit = c == rs.catalog->size() ? r.leaf_opaque
                                               : std::find(r.leaf_ids.begin(), r.leaf_ids.end(), c) != r.leaf_ids.end();
            if (hit) rs.candidates.push_back({uint16_t(i), 0});
        }
    });
    fill(rs.scale, S, [&](size_t s) {
        for (size_t i = 0; i < rs.rules.size(); ++i)
            if (rs.rules[i].shape == Shape::Scale && matches(rs.rules[i].child[1], s))
                rs.candidates.push_back({uint16_t(i), 0});
    });
    fill(rs.add, S * S, [&](size_t c) {
        size_t a = c / S, b = c % S;
        for (size_t i = 0; i < rs.rules.size(); ++i) {
            const Rule& r = rs.rules[i];
            if (r.shape != Shape::Add) continue;
            // A + B is commutative: a rule also covers the mirrored cell.
            if (matches(r.child[0], a) && matches(r.child[1], b))
                rs.candidates.push_back({uint16_t(i), 0});
            else if (a != b && matches(r.child[0], b) && matches(r.child[1], a))
                rs.candidates.push_back({uint16_t(i), 1});
        }
    });
    fill(rs.layer, S * S, [&](size_t c) {
        size_t a = c / S, b = c % S;
        for (size_t i = 0; i < rs.rules.size(); ++i) {
            const Rule& r = rs.rules[i];
            if (r.shape == Shape::Layer && matches(r.child[0], a) && matches(r.child[1], b))
                rs.candidates.push_back({uint16_t(i), 0});
        }
    });
}

}  // namespace

int RuleSet::state_index(std::string_view name) const {
    for (size_t i = 0; i < states.size(); ++i)
        if (states[i].name == name) return int(i);
    return -1;
}

int RuleSet::option_index(std::string_view name) const {
    for (size_t i = 0; i < options.size(); ++i)
        if (options[i].name == name) return int(i);
    return -1;
}

bool compile_rules(const ast::File& f, RuleSet& rs, Diagnostics& diag) {
    size_t errors = diag.error_count();
    if (f.target.empty()) diag.error({rs.target_loc.file, 1, 1}, "the rule file declares no target (add 'target NAME;')");
    rs.target = f.target;
    rs.target_loc = f.target_loc;
    Compiler c(rs, diag);
    c.declare_funcs(f);
    c.options(f);
    c.normals(f);
    if (rs.states.empty()) diag.error(f.target_loc, "target '{}' declares no normal forms", f.target);
    else if (rs.null_state < 0)
        diag.error(f.target_loc, "target '{}' has no normal form for the null closure (declare e.g. 'normal Black := 0;')",
                   f.target);
    std::unordered_map<std::string, const ast::RuleDecl*> names;
    for (const ast::RuleDecl& r : f.rules) {
        if (auto it = names.find(r.name); it != names.end()) {
            diag.error(r.loc, "rule '{}' is defined twice", r.name);
            diag.note(it->second->loc, "first definition of '{}' is here", r.name);
            continue;
        }
        names[r.name] = &r;
        c.rule(r);
    }
    for (const ast::FuncDecl& fn : f.funcs)
        if (!c.used_funcs_.count(fn.name)) diag.warning(fn.loc, "function '{}' is never used", fn.name);
    if (rs.rules.size() > 65535) diag.error(f.target_loc, "more than 65535 rules");
    if (diag.error_count() != errors) return false;
    build_tables(rs);
    return true;
}

int compile_closed_expression(const ast::Expr& e, RuleSet& rs, Diagnostics& diag) {
    Compiler c(rs, diag);
    TVal v = c.closed(e);
    return v.ok() ? int(v.node) : -1;
}

}  // namespace cl::rw
