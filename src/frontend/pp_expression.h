#pragma once
#include <cstdint>
#include <optional>

#include "core/diagnostics.h"
#include "frontend/token.h"

namespace cl {

// Evaluates the controlling expression of #if / #elif, after `defined` has been replaced
// and macros expanded. The C rules apply: integer arithmetic in int64, identifiers left
// over are 0, && || ?: short-circuit (a division by zero in a branch not taken is fine).
// Operators: unary + - ! ~, * / % + - << >> < > <= >= == != & ^ | && || ?: and ( ).
// `directive` locates errors on an empty expression. Returns nullopt after reporting an
// error (the caller then treats the condition as false).
std::optional<int64_t> eval_pp_expression(const TokenList& tokens, SourceLoc directive,
                                          Diagnostics& diag);

}  // namespace cl
