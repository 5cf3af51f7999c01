// The rule compiler's entry points: declarations -> typed templates, rules and BURS
// tables (the parts are in compile_*.cpp and rule_tables.cpp).
#include "rewrite/rule_compiler.h"

#include <algorithm>
#include <unordered_map>

#include "algebra/material.h"
#include "rewrite/compiler.h"

namespace cl::rw {

using detail::Compiler;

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

bool compile_rules(const ast::File& f, RuleSet& rs, Diagnostics& diag, bool optimise) {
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
        if (!c.function_used(fn.name)) diag.warning(fn.loc, "function '{}' is never used", fn.name);
    if (rs.rules.size() > 65535) diag.error(f.target_loc, "more than 65535 rules");
    if (diag.error_count() != errors) return false;
    // The slots a rewrite needs: each rule's bindings and where-bindings, and each
    // realisation's fields.
    for (const Rule& r : rs.rules) {
        rs.pslots = std::max<uint32_t>(rs.pslots, r.nslots);
        for (const Binding& b : r.binds) rs.pslots = std::max<uint32_t>(rs.pslots, b.slot + 1u);
        for (auto& w : r.wheres) rs.pslots = std::max<uint32_t>(rs.pslots, w.first + 1u);
    }
    for (const NormalForm& nf : rs.states) rs.pslots = std::max<uint32_t>(rs.pslots, uint32_t(nf.fields.size()));
    for (ConstValue& c : rs.consts)
        if (c.type == Type::String) {
            c.s_hash = Material::string_hash(c.s);
            c.s_hashed = true;
        }
    if (optimise) {
        detail::optimise_templates(rs);
        detail::plan_bindings(rs);
    }
    detail::build_tables(rs);
    return true;
}

int compile_closed_expression(const ast::Expr& e, RuleSet& rs, Diagnostics& diag) {
    Compiler c(rs, diag);
    detail::TVal v = c.closed(e);
    return v.ok() ? int(v.node) : -1;
}

}  // namespace cl::rw
