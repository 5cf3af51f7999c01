#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/diagnostics.h"
#include "core/source_manager.h"
#include "frontend/token.h"

namespace cl {

// The OSL lexer: one pass over the bytes of a registered file (a shader, a header, or a
// command-line expression registered as "<expr>"), no recursion, no allocation per byte.
//
// Token conventions (see token.h):
//  - IntLit text is the spelling ("42", "0x2a"); FloatLit text is the spelling without
//    an `f`/`F` suffix ("2.", "1.0", "1e-3"), so it can go straight to strtod.
//  - StringLit text is the unescaped contents.
//  - Punct text is the spelling. `]]` is one token only when it closes an open `[[`
//    (metadata); `a[b[i]]` lexes as two `]`, so the parser never has to split it.
//  - A backslash-newline between tokens is a line splice: the next token is not
//    at_line_start (this is how a #define continues over several lines).
//  - The list always ends with one Tok::End token (its loc is the end of the file).
//
// Errors (each with file:line:col): unterminated string or comment, invalid UTF-8 (also
// inside comments and strings), invalid escape, stray characters, malformed numbers.
// The lexer keeps going after an error and stops once Diagnostics::saturated().
TokenList lex(uint32_t file_id, const SourceManager& sm, Diagnostics& diag);

// A lexing error not reported yet. The preprocessor uses these to drop errors that lie in
// a skipped `#if 0` region (C does the same): `skippable` is false for errors that hold
// anywhere (invalid UTF-8, unterminated comment).
struct LexError {
    SourceLoc loc;
    std::string message;
    size_t token_index = 0;  // index of the first token after the error
    bool skippable = true;
};

struct LexResult {
    TokenList tokens;
    std::vector<LexError> errors;
};

// As lex(), but returns the errors instead of reporting them. Stops after max_errors.
LexResult lex_deferred(uint32_t file_id, const SourceManager& sm, size_t max_errors);
// Lexes text that is not (or not exactly) a registered file, e.g. the result of `##`
// pasting; locations name file_id with lines and columns counted in `text`.
LexResult lex_text(uint32_t file_id, std::string_view text, size_t max_errors);

}  // namespace cl
