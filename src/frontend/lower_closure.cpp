// Closure calls, checked against the catalog: positional parameters (optional ones take
// their defaults), trailing keyword arguments `"name", value`, variants that lower to
// the main form, `layer()`, closures declared in the shader with [[ int builtin = 1 ]]
// (the catalog entry when it knows the name, otherwise an opaque closure with the
// declared signature), and undeclared renderer closures (opaque, signature inferred).
#include <algorithm>

#include "frontend/lexer.h"
#include "frontend/lowerer.h"
#include "frontend/parser.h"

namespace cl::lower {

namespace {

// Renderer closure families that shaders call without declaring them (the renderer
// registers them): appleseed's as_*. Any other undeclared name is an error.
bool is_renderer_closure_name(std::string_view n) { return n.starts_with("as_"); }

bool is_const_string(const Material& m, const Value& v) {
    return v.type.is_term() && v.type.base == Type::String && m.is_const(v.term);
}

// Number of positional arguments when `decl` is called with `args`, or -1 if they
// cannot fit: positional ones first, then "keyword", value pairs.
int positional_count(const Material& m, const ClosureDecl& decl, const std::vector<Value>& args) {
    size_t required = 0;
    for (const ClosureParam& p : decl.params)
        if (!p.has_default) ++required;
    size_t i = 0;
    for (; i < args.size(); ++i) {
        if (i >= decl.params.size()) break;
        // An optional numeric parameter cannot take a string: keywords start here.
        if (i >= required && is_const_string(m, args[i]) && decl.params[i].type != Type::String) break;
    }
    if (i < required) return -1;
    if ((args.size() - i) % 2 != 0) return -1;
    for (size_t k = i; k < args.size(); k += 2)
        if (!is_const_string(m, args[k])) return -1;
    return static_cast<int>(i);
}

std::string signature(const ClosureDecl& d) {
    std::string s = d.name + "(";
    for (size_t i = 0; i < d.params.size(); ++i) {
        const ClosureParam& p = d.params[i];
        s += (i ? ", " : "") + std::string(type_name(p.type)) + " " + p.name + (p.has_default ? " = default" : "");
    }
    return s + ")";
}

}  // namespace

// An EDF whose parameters are all colours (its emittance), all constant zero: it is
// linear in them, so it is the null closure.
bool Lowerer::emits_nothing(const ClosureDecl& decl, const std::vector<TermId>& args) const {
    if (decl.kind != ClosureKind::Edf || decl.params.empty()) return false;
    for (size_t i = 0; i < decl.params.size(); ++i)
        if (decl.params[i].type != Type::Color || !m.is_const_zero(args[i])) return false;
    return true;
}

bool Lowerer::try_closure_call(const ast::Expr& e, std::vector<Value>& args, Value& out) {
    const std::string& name = e.text;
    SourceLoc loc = e.loc;
    const LType closure_t = scalar_type(Type::Closure);

    if (name == "layer" && m.catalog().find("layer")) {
        if (args.size() != 2) fail(loc, "'layer' takes 2 closures (top, base), got {} arguments", args.size());
        Value top = coerce(args[0], closure_t, e.kids[0]->loc, "argument 1 (top) of layer()");
        Value base = coerce(args[1], closure_t, e.kids[1]->loc, "argument 2 (base) of layer()");
        out = Value::of(closure_t, m.layer(top.term, base.term, loc));
        return true;
    }

    std::vector<const ClosureDecl*> cands;
    if (auto it = closure_ids_.find(name); it != closure_ids_.end()) {
        cands.push_back(&m.closure_decl(it->second));
    } else {
        // A [[ builtin ]] declaration in the source: catalog entry if known, else opaque.
        const ast::FunctionDecl* declared = nullptr;
        if (auto f = prog.functions.find(name); f != prog.functions.end())
            for (const ast::FunctionDecl* d : f->second)
                if (d->builtin && d->ret.closure) declared = d;
        cands = m.catalog().find_all(name);
        if (cands.empty() && declared) {
            ClosureDecl d;
            d.name = name;
            d.section = "shader";
            d.flags = kOpaque;
            d.doc = "declared in the shader with [[ int builtin = 1 ]]";
            for (const ast::Param& p : declared->params) {
                ClosureParam cp;
                cp.name = p.name;
                LType t = resolve_type(p.type);
                if (!t.is_term()) fail(p.loc, "closure parameter '{}' of '{}' has unsupported type {}", p.name, name, type_str(t));
                cp.type = t.base;
                d.params.push_back(cp);
            }
            uint32_t id = m.add_opaque_closure(std::move(d));
            closure_ids_[name] = id;
            note(fmt::format("closure '{}' is renderer-specific (declared in the shader): kept opaque", name));
            cands.push_back(&m.closure_decl(id));
        } else if (cands.empty() && is_renderer_closure_name(name) && !prog.functions.count(name)) {
            ClosureDecl d;
            d.name = name;
            d.section = "renderer";
            d.flags = kOpaque;
            d.doc = "undeclared renderer closure; signature inferred from its first call";
            std::string sig;
            for (size_t i = 0; i < args.size(); ++i) {
                if (!args[i].type.is_term() || args[i].type.is_closure())
                    fail(e.kids[i]->loc, "argument {} of renderer closure '{}' must be a number or a string", i + 1, name);
                ClosureParam cp;
                cp.name = fmt::format("arg{}", i);
                cp.type = args[i].type.base;
                sig += (i ? ", " : "") + std::string(type_name(cp.type));
                d.params.push_back(cp);
            }
            uint32_t id = m.add_opaque_closure(std::move(d));
            closure_ids_[name] = id;
            note(fmt::format("closure '{}' is not declared: opaque renderer closure, signature inferred as ({})", name, sig));
            cands.push_back(&m.closure_decl(id));
        }
    }
    if (cands.empty()) return false;

    // Pick the form whose positional arity fits.
    const ClosureDecl* decl = nullptr;
    int npos = -1;
    for (const ClosureDecl* c : cands) {
        int n = positional_count(m, *c, args);
        if (n >= 0) {
            decl = c;
            npos = n;
            break;
        }
    }
    if (!decl) {
        std::string forms;
        for (const ClosureDecl* c : cands) forms += (forms.empty() ? "" : " or ") + signature(*c);
        fail(loc, "wrong arguments for closure '{}': {} given, expected {} (then optional \"keyword\", value pairs)", name,
             args.size(), forms);
    }

    // Positional arguments, converted to the catalog types; defaults fill the rest.
    std::vector<TermId> kids;
    std::vector<Value> positional;
    for (size_t i = 0; i < decl->params.size(); ++i) {
        const ClosureParam& p = decl->params[i];
        std::string what = fmt::format("argument {} ('{}') of closure '{}'", i + 1, p.name, name);
        if (static_cast<int>(i) < npos) {
            const Value& a = args[i];
            SourceLoc al = e.kids[i]->loc;
            if (p.type == Type::Array) {
                if (!a.type.is_array() || static_cast<int>(a.elems.size()) != p.array_len)
                    fail(al, "{} must be an array of {} values, got {}", what, p.array_len, type_str(a.type));
                std::vector<TermId> el;
                for (const Value& x : a.elems) el.push_back(coerce(x, scalar_type(Type::Color), al, what).term);
                kids.push_back(m.call(Fn::MakeArray, Type::Array, el, al));
            } else if (p.type == Type::String) {
                if (!(a.type.is_term() && a.type.base == Type::String))
                    fail(al, "{} must be a string, got {}", what, type_str(a.type));
                kids.push_back(a.term);
            } else {
                kids.push_back(coerce(a, scalar_type(p.type), al, what).term);
            }
            positional.push_back(Value::of(scalar_type(p.type == Type::Array ? Type::Color : p.type), kids.back()));
        } else {
            TermId d = p.type == Type::String ? m.const_string(p.str_default, loc)
                       : p.type == Type::Int  ? m.const_int(static_cast<int>(p.num_default), loc)
                                              : m.convert(m.const_float(static_cast<float>(p.num_default), loc), p.type, loc);
            kids.push_back(d);
            positional.push_back(Value::of(scalar_type(p.type), d));
        }
    }
    // Keyword arguments: every keyword present, defaults unless given.
    std::vector<TermId> kw(decl->keywords.size(), kNoTerm);
    std::vector<std::pair<std::string, Value>> passed_keywords;
    for (size_t k = npos; k < args.size(); k += 2) {
        std::string key = m.const_str(args[k].term);
        int ki = decl->keyword_index(key);
        SourceLoc kl = e.kids[k]->loc;
        if (ki < 0) {
            std::string known;
            for (const ClosureParam& p : decl->keywords) known += (known.empty() ? "" : ", ") + ("\"" + p.name + "\"");
            diag.warning(kl, "closure '{}' has no keyword argument \"{}\" (known: {}); ignored", name, key,
                         known.empty() ? "none" : known);
            continue;
        }
        const ClosureParam& p = decl->keywords[ki];
        std::string what = fmt::format("keyword argument \"{}\" of closure '{}'", key, name);
        const Value& a = args[k + 1];
        if (p.type == Type::String) {
            if (!(a.type.is_term() && a.type.base == Type::String))
                fail(e.kids[k + 1]->loc, "{} must be a string, got {}", what, type_str(a.type));
            kw[ki] = a.term;
        } else {
            kw[ki] = coerce(a, scalar_type(p.type), e.kids[k + 1]->loc, what).term;
        }
        passed_keywords.emplace_back(key, Value::of(scalar_type(p.type), kw[ki]));
    }
    for (size_t i = 0; i < kw.size(); ++i) {
        if (kw[i] != kNoTerm) continue;
        const ClosureParam& p = decl->keywords[i];
        kw[i] = p.type == Type::String ? m.const_string(p.str_default, loc)
                : p.type == Type::Int  ? m.const_int(static_cast<int>(p.num_default), loc)
                                       : m.convert(m.const_float(static_cast<float>(p.num_default), loc), p.type, loc);
    }

    if (!decl->lower_to.empty()) {
        // A variant: evaluate its lower_to call with the variant's parameters bound.
        auto& toks = lower_to_tokens_[decl->id];
        if (toks.empty()) {
            uint32_t fid = sm.add(fmt::format("<catalog {}>", decl->name), decl->lower_to);
            toks = lex(fid, sm, diag);
        }
        ast::ExprPtr call_ast = parse_expression(toks, diag);
        if (!call_ast) fail(loc, "internal: the catalog's lower_to of '{}' does not parse", name);
        Frame f;
        f.scopes.emplace_back();
        for (size_t i = 0; i < decl->params.size(); ++i) f.scopes[0][decl->params[i].name] = positional[i];
        for (size_t i = 0; i < passed_keywords.size(); ++i) {
            // Keywords given to the variant pass through to the main form.
            std::string var = fmt::format("__kw{}", i);
            f.scopes[0][var] = passed_keywords[i].second;
            auto key = std::make_unique<ast::Expr>();
            key->kind = ast::ExprKind::StringLit;
            key->text = passed_keywords[i].first;
            key->loc = loc;
            auto val = std::make_unique<ast::Expr>();
            val->kind = ast::ExprKind::Ident;
            val->text = var;
            val->loc = loc;
            call_ast->kids.push_back(std::move(key));
            call_ast->kids.push_back(std::move(val));
        }
        frames_.push_back(std::move(f));
        try {
            out = expr(*call_ast);
        } catch (...) {
            frames_.pop_back();
            throw;
        }
        frames_.pop_back();
        return true;
    }
    kids.insert(kids.end(), kw.begin(), kw.end());
    ++closure_calls_;
    if (emits_nothing(*decl, kids)) {
        // MaterialX writes uniform_edf(emission * emission_color) with emission 0.
        out = Value::of(closure_t, m.null_closure());
        return true;
    }
    out = Value::of(closure_t, m.closure(decl->id, kids, loc));
    return true;
}

}  // namespace cl::lower
