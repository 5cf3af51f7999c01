// Calls in rule expressions: user functions (inlined), the rule language's own
// functions (same, array_mean, layer), type constructors, catalog closures and built-ins.
#include <fmt/format.h>

#include "algebra/builtins.h"
#include "rewrite/compiler.h"

namespace cl::rw::detail {

TVal Compiler::call(const ast::Expr& e, Env& env) {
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

TVal Compiler::closure_call(const ast::Expr& e, const ClosureDecl& d, Env& env) {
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

}  // namespace cl::rw::detail
