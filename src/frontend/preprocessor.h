#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/diagnostics.h"
#include "core/source_manager.h"
#include "frontend/token.h"

namespace cl {

struct PreprocessOptions {
    std::vector<std::string> include_dirs;  // -I, searched in order
    int osl_version_major = 1;
    int osl_version_minor = 14;
    // -D NAME=VALUE; an empty value defines NAME as 1 (as `cc -DNAME` does).
    std::vector<std::pair<std::string, std::string>> defines;
    // A bound on the tokens macro expansion may produce in one run, so that a runaway
    // (exponential) macro is an error instead of exhausting memory.
    size_t max_expansion_tokens = 20'000'000;
};

// The OSL preprocessor, working on the lexer's tokens. Returns the token list the parser
// reads (always ending with one Tok::End).
//
//  - `#include "x"` and `#include <x>`: the including file's folder first, then the
//    include_dirs in order. `stdosl.h` is known to the front-end (its built-ins come from
//    the closure catalog): including it yields no tokens and never touches the disk.
//    Files with an include guard or `#pragma once` are not read a second time. Nesting
//    deeper than 200 files is an error (it catches include cycles).
//  - `#define` object-like and function-like macros (`#`, `##`, the C rules for
//    rescanning and against recursion), `#undef`.
//  - `#if/#elif/#else/#endif` with full integer constant expressions and `defined`,
//    `#ifdef/#ifndef`; `#error` (an error), `#warning`, `#pragma` (ignored), `#line`
//    (ignored).
//  - Predefined: OSL_VERSION_MAJOR, OSL_VERSION_MINOR, OSL_VERSION (major*10000+minor*100).
//
// Locations: every token keeps the file/line/col it was written at, through includes;
// a token produced by a macro has the invocation's loc and expanded_from = the loc of the
// token in the macro body. Lexing errors in skipped `#if` regions are not reported
// (invalid UTF-8 and unterminated comments are, anywhere).
TokenList preprocess(uint32_t file_id, SourceManager& sm, Diagnostics& diag,
                     const PreprocessOptions& opt);

}  // namespace cl
