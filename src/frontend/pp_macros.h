#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/diagnostics.h"
#include "frontend/token.h"

namespace cl {

// Macro table and expansion for the preprocessor (internal to the front-end).
//
// Expansion follows the C rules with "hide sets" (Prosser's algorithm, simplified):
// every token produced from a macro body carries the set of macros it came out of, and a
// macro name is not expanded again inside its own expansion. Arguments are substituted
// unexpanded and expanded on rescanning (they keep their own hide sets), which gives the
// same results as C's argument pre-expansion for every case that does not depend on
// unbalanced parentheses. Nothing here recurses: expansion runs on an explicit stack.
struct Macro {
    std::string name;
    bool function_like = false;
    std::vector<std::string> params;
    TokenList body;
    SourceLoc loc;  // of the name in its #define
};

// Where the expander reads tokens that are not the result of an expansion (the current
// file between directives, or the tokens of an #if line).
class TokenSource {
public:
    virtual ~TokenSource() = default;
    virtual const Token* peek() = 0;  // nullptr when dry (End, or a directive line)
    // The token peek() showed, consumed (moved out where the source owns its tokens).
    virtual Token take() = 0;
};

class MacroExpander {
public:
    MacroExpander(Diagnostics& diag, size_t max_tokens) : diag_(diag), max_tokens_(max_tokens) {}

    // Adds or replaces a definition; warns when a different definition is replaced.
    void define(Macro m);
    void undef(const std::string& name) { macros_.erase(name); }
    bool defined(const std::string& name) const { return macros_.count(name) != 0; }

    // Reads tokens from src until it is dry, expanding macros, appending to out.
    void expand(TokenSource& src, TokenList& out);

    // The spelling of a token as it would appear in source (strings quoted and escaped).
    static std::string spelling(const Token& t);

private:
    struct PTok {
        Token tok;
        uint32_t hide = 0;  // hide-set id
    };
    using Args = std::vector<std::vector<PTok>>;

    uint32_t name_id(const std::string& name);
    bool hidden(uint32_t set, uint32_t name) const;
    uint32_t hide_with(uint32_t set, uint32_t name);

    bool next(TokenSource& src, PTok& t);
    bool next_is_lparen(TokenSource& src);
    bool collect_args(TokenSource& src, const Macro& m, const PTok& inv, Args& args);
    void substitute(const Macro& m, const PTok& inv, const Args& args);
    PTok stringize(const std::vector<PTok>& arg, const PTok& inv) const;
    void append_or_paste(std::vector<PTok>& out, PTok t, bool paste, const PTok& inv);

    Diagnostics& diag_;
    std::unordered_map<std::string, Macro> macros_;
    std::unordered_map<std::string, uint32_t> name_ids_;
    std::vector<std::vector<uint32_t>> hide_sets_{{}};  // sorted name ids; set 0 is empty
    std::map<std::vector<uint32_t>, uint32_t> hide_index_{{{}, 0}};
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> hide_with_cache_;
    std::vector<PTok> pending_;  // expansion results still to rescan, top = back
    size_t max_tokens_;          // see PreprocessOptions::max_expansion_tokens
    size_t produced_ = 0;        // tokens produced by expansion in this run
    bool budget_reported_ = false;
};

}  // namespace cl
