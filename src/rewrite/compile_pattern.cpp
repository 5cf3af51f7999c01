// Rules: patterns (a closure leaf, any(KIND), A + B, w * A, layer(A, B)) bind
// variables to closure arguments, child fields and weights; where-bindings, guards and
// the replacement (a normal-form constructor or a whole child) are compiled after.
#include <fmt/format.h>

#include <algorithm>

#include "rewrite/compiler.h"

namespace cl::rw::detail {

namespace {

std::optional<ClosureKind> kind_from_name(std::string_view s) {
    if (s == "bsdf") return ClosureKind::Bsdf;
    if (s == "bssrdf") return ClosureKind::Bssrdf;
    if (s == "edf") return ClosureKind::Edf;
    if (s == "vdf") return ClosureKind::Vdf;
    if (s == "special") return ClosureKind::Special;
    return std::nullopt;
}

}  // namespace

void Compiler::rule(const ast::RuleDecl& rd) {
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

bool Compiler::bind(const ast::Expr& n, Binding b, Type t, Rule& r, std::vector<Var>& vars) {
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

bool Compiler::child_pattern(const ast::Expr& e, int child, Rule& r, std::vector<Var>& vars) {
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
        FieldArg fa = field_arg(nf, a, pos);
        if (fa.status != FieldArg::Ok) return false;
        size_t idx = fa.index;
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

Compiler::FieldArg Compiler::field_arg(const NormalForm& nf, const ast::Arg& a, size_t& pos) {
    FieldArg r;
    if (a.name.empty()) {
        r.index = pos++;
    } else {
        r.index = nf.fields.size();
        for (size_t i = 0; i < nf.fields.size(); ++i)
            if (nf.fields[i].name == a.name) r.index = i;
        if (r.index == nf.fields.size()) {
            diag_.error(a.name_loc, "'{}' has no field '{}'", nf.name, a.name);
            r.status = FieldArg::UnknownName;
            return r;
        }
    }
    if (r.index >= nf.fields.size()) {
        diag_.error(a.value->loc, "'{}' has {} fields, got more", nf.name, nf.fields.size());
        r.status = FieldArg::TooMany;
    }
    return r;
}

bool Compiler::pattern(const ast::Expr& e, Rule& r, std::vector<Var>& vars) {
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

void Compiler::replacement(const ast::Expr& e, Rule& r, Env& env) {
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
        FieldArg fa = field_arg(nf, a, pos);
        if (fa.status == FieldArg::UnknownName) continue;  // report the other fields too
        if (fa.status == FieldArg::TooMany) return;
        size_t idx = fa.index;
        if (r.field_tmpls[idx] != kBad) diag_.error(a.value->loc, "field '{}' is given twice", nf.fields[idx].name);
        TVal v = coerce(expr(*a.value, env), nf.fields[idx].type, a.value->loc, "field '" + nf.fields[idx].name + "'");
        r.field_tmpls[idx] = v.ok() ? v.node : nf.fields[idx].default_tmpl;
    }
    for (size_t i = 0; i < nf.fields.size(); ++i)
        if (r.field_tmpls[i] == kBad) r.field_tmpls[i] = nf.fields[i].default_tmpl;
}

}  // namespace cl::rw::detail
