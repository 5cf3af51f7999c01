#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/source_loc.h"

namespace cl {

enum class Tok : uint8_t {
    End,        // end of input
    Ident,      // names and keywords (the parser tells keywords apart)
    IntLit,     // 42, 0x2a
    FloatLit,   // 1.5, 1e-3, .5, 2.f
    StringLit,  // text holds the unescaped contents; adjacent literals are not merged here
    Punct,      // operators and punctuation: text holds the spelling ("+=", "[[", "::" ...)
};

// A token after preprocessing. loc is where the user should look: for a token from a
// macro body it is the macro invocation; expanded_from (if valid) is the body token.
struct Token {
    Tok kind = Tok::End;
    std::string text;
    SourceLoc loc;
    SourceLoc expanded_from;
    bool at_line_start = false;  // first token on its line (the preprocessor needs it)
    bool space_before = false;   // whitespace precedes it (for stringizing and pasting)
};

using TokenList = std::vector<Token>;

}  // namespace cl
