// Rule-file declarations: functions (inlined at their calls), options, and the
// target's normal forms with their field defaults and realisations.
#include <fmt/format.h>

#include "algebra/builtins.h"
#include "rewrite/compiler.h"

namespace cl::rw::detail {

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

void Compiler::declare_funcs(const ast::File& f) {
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

void Compiler::options(const ast::File& f) {
    for (const ast::OptionDecl& o : f.options) {
        if (rs_.option_index(o.name) >= 0) {
            diag_.error(o.loc, "option '{}' is declared twice", o.name);
            continue;
        }
        rs_.options.push_back({o.name, o.value, o.loc});
        rs_.option_defaults.push_back(o.value);
    }
}

void Compiler::normals(const ast::File& f) {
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
            n.add_field(fl);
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

}  // namespace cl::rw::detail
