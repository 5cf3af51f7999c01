#pragma once
#include <string>
#include <string_view>

namespace cl {

// `s` as an OSL (and C) string literal: quoted, with \" \\ \n \t \r escaped and other
// control bytes as 3-digit octal escapes (so a following digit cannot join them).
// The lexer's unescaping reads it back to `s`.
std::string quote_string_literal(std::string_view s);

}  // namespace cl
