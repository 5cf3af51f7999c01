#pragma once
// Internal interface between the rule compiler, the checker and the expression
// builder. Users call load_rule_set (rule_set.h).
#include "rewrite/rule_ast.h"
#include "rewrite/rule_set.h"

namespace cl::rw {

// Compiles the declarations of `f` into `rs` (states, options, rules, templates,
// tables). Reports every error; returns false if there were any. `optimise` false
// keeps the templates as written (no folding, sharing or memo): the reference that
// tests compare the optimised rewrite with.
bool compile_rules(const ast::File& f, RuleSet& rs, Diagnostics& diag, bool optimise = true);

// Runs the load-time proofs over a compiled set: totality of every reachable table
// cell, no shadowed rules, reachable states. Returns false on any error.
bool check_rules(const RuleSet& rs, Diagnostics& diag);

// Compiles a closed expression (no variables; globals, options of `rs`, catalog
// closures, built-ins) into a template of `rs`. Returns the template or -1.
int compile_closed_expression(const ast::Expr& e, RuleSet& rs, Diagnostics& diag);

}  // namespace cl::rw
