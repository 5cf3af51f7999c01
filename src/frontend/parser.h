#pragma once
#include <cstddef>

#include "core/diagnostics.h"
#include "frontend/ast.h"
#include "frontend/token.h"

namespace cl {

// Nesting limit of the recursive-descent parser: parentheses, blocks and the depth of
// the expression tree (a chain `a+a+...+a` is a deep left-leaning tree too). Beyond it
// the parser stops with one clear error instead of overflowing the stack; the lowering
// relies on the limit as well, because it walks the tree recursively.
constexpr size_t kMaxNesting = 1000;

// Parses preprocessed tokens into a translation unit. Syntax errors are reported to
// diag (file:line:col, what was expected, what was found); the parser resynchronises at
// the next statement or declaration and keeps going until the error cap. The returned
// unit holds every declaration that parsed.
ast::Unit parse_unit(const TokenList& tokens, Diagnostics& diag);

// Parses one expression that must span all the tokens. Null on error.
ast::ExprPtr parse_expression(const TokenList& tokens, Diagnostics& diag);

// True for the names of OSL's built-in types ("float", "color", "matrix", ...).
bool is_builtin_type_name(std::string_view name);

}  // namespace cl
