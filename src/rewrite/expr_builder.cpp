#include "rewrite/expr_builder.h"

#include "rewrite/rewriter.h"
#include "rewrite/rule_compiler.h"
#include "rewrite/rule_parser.h"

namespace cl::rw {

TermId build_expression(Material& m, std::string_view text, SourceManager& sm, Diagnostics& diag, std::string name) {
    uint32_t file = sm.add(std::move(name), std::string(text));
    ast::ExprPtr e = parse_rule_expression(sm, file, diag);
    if (!e) return kNoTerm;
    RuleSet rs;
    rs.catalog = &m.catalog();
    int t = compile_closed_expression(*e, rs, diag);
    if (t < 0) return kNoTerm;
    return build_template(m, rs, uint32_t(t));
}

}  // namespace cl::rw
