#pragma once
#include <cstdint>

#include "core/diagnostics.h"
#include "rewrite/rule_ast.h"

namespace cl::rw {

// Parses the rule file registered as `file` in the SourceManager. Every syntax error
// is reported (the parser resynchronises at the next ';'); the result holds every
// declaration that parsed.
ast::File parse_rule_file(const SourceManager& sm, uint32_t file, Diagnostics& diag);

// Parses one expression (used by tests and tools to build closures from text with
// the rule language's expression syntax). Returns null after reporting an error.
ast::ExprPtr parse_rule_expression(const SourceManager& sm, uint32_t file, Diagnostics& diag);

}  // namespace cl::rw
