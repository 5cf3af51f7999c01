#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "frontend/ast.h"
#include "frontend/token.h"

namespace cl {

// Nesting limit of the recursive-descent parser: parentheses, blocks, calls, unary
// operators, ?: and right operands (see ast::Expr::depth). A flat chain of binary
// operators `a+b+...+z` is not nesting, whatever its length. Beyond the limit the
// parser stops with one clear error instead of overflowing the stack; the lowering
// relies on the limit as well, because it recurses on everything but binary chains.
constexpr size_t kMaxNesting = 1000;

// Parses preprocessed tokens into a translation unit. Syntax errors are reported to
// diag (file:line:col, what was expected, what was found); the parser resynchronises at
// the next statement or declaration and keeps going until the error cap. The returned
// unit holds every declaration that parsed.
ast::Unit parse_unit(const TokenList& tokens, Diagnostics& diag);

// The same for tokens[begin, end), parsed as if the list ended at `end`, with the
// struct names `known_structs` already declared (by a unit parsed before it).
ast::Unit parse_unit_range(const TokenList& tokens, size_t begin, size_t end, Diagnostics& diag,
                           const std::vector<std::string>& known_structs);

// Parses one expression that must span all the tokens. Null on error.
ast::ExprPtr parse_expression(const TokenList& tokens, Diagnostics& diag);

// True for the names of OSL's built-in types ("float", "color", "matrix", ...).
bool is_builtin_type_name(std::string_view name);

}  // namespace cl
