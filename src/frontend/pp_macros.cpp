#include "frontend/pp_macros.h"

#include <algorithm>

#include "core/string_literal.h"
#include "frontend/lexer.h"

namespace cl {
namespace {

bool is_punct(const Token& t, const char* p) { return t.kind == Tok::Punct && t.text == p; }

bool same_definition(const Macro& a, const Macro& b) {
    if (a.function_like != b.function_like || a.params != b.params ||
        a.body.size() != b.body.size())
        return false;
    for (size_t i = 0; i < a.body.size(); ++i) {
        const Token &x = a.body[i], &y = b.body[i];
        if (x.kind != y.kind || x.text != y.text || (i > 0 && x.space_before != y.space_before))
            return false;
    }
    return true;
}

int param_index(const Macro& m, const Token& t) {
    if (!m.function_like || t.kind != Tok::Ident) return -1;
    auto it = std::find(m.params.begin(), m.params.end(), t.text);
    return it == m.params.end() ? -1 : static_cast<int>(it - m.params.begin());
}

}  // namespace

void MacroExpander::define(Macro m) {
    auto it = macros_.find(m.name);
    if (it != macros_.end()) {
        if (same_definition(it->second, m)) return;  // keeps the first location
        diag_.warning(m.loc, "macro '{}' redefined", m.name);
        diag_.note(it->second.loc, "the previous definition of '{}' is here", m.name);
        it->second = std::move(m);
        return;
    }
    std::string name = m.name;
    macros_.emplace(std::move(name), std::move(m));
}

std::string MacroExpander::spelling(const Token& t) {
    return t.kind == Tok::StringLit ? quote_string_literal(t.text) : t.text;
}

uint32_t MacroExpander::name_id(const std::string& name) {
    auto [it, fresh] = name_ids_.emplace(name, static_cast<uint32_t>(name_ids_.size()));
    (void)fresh;
    return it->second;
}

bool MacroExpander::hidden(uint32_t set, uint32_t name) const {
    const std::vector<uint32_t>& s = hide_sets_[set];
    return std::binary_search(s.begin(), s.end(), name);
}

uint32_t MacroExpander::hide_with(uint32_t set, uint32_t name) {
    auto key = std::make_pair(set, name);
    auto cached = hide_with_cache_.find(key);
    if (cached != hide_with_cache_.end()) return cached->second;
    std::vector<uint32_t> s = hide_sets_[set];
    s.insert(std::lower_bound(s.begin(), s.end(), name), name);
    auto [it, fresh] = hide_index_.emplace(s, static_cast<uint32_t>(hide_sets_.size()));
    if (fresh) hide_sets_.push_back(std::move(s));
    hide_with_cache_.emplace(key, it->second);
    return it->second;
}

bool MacroExpander::next(TokenSource& src, PTok& t) {
    if (!pending_.empty()) {
        t = std::move(pending_.back());
        pending_.pop_back();
        return true;
    }
    if (!src.peek()) return false;
    t.tok = src.take();
    t.hide = 0;
    return true;
}

bool MacroExpander::next_is_lparen(TokenSource& src) {
    if (!pending_.empty()) return is_punct(pending_.back().tok, "(");
    const Token* b = src.peek();
    return b && is_punct(*b, "(");
}

void MacroExpander::expand(TokenSource& src, TokenList& out) {
    PTok t;
    while (true) {
        // Fast path: a source token that is no macro name goes straight to the output.
        if (pending_.empty()) {
            const Token* b = src.peek();
            if (!b) return;
            if (b->kind != Tok::Ident || !macros_.count(b->text)) {
                out.push_back(src.take());
                continue;
            }
        }
        if (!next(src, t)) return;
        if (t.tok.kind == Tok::Ident) {
            auto it = macros_.find(t.tok.text);
            if (it != macros_.end() && !hidden(t.hide, name_id(it->first))) {
                const Macro& m = it->second;
                if (!m.function_like) {
                    substitute(m, t, {});
                    continue;
                }
                if (next_is_lparen(src)) {
                    Args args;
                    if (collect_args(src, m, t, args)) substitute(m, t, args);
                    continue;
                }
            }
        }
        out.push_back(std::move(t.tok));
    }
}

bool MacroExpander::collect_args(TokenSource& src, const Macro& m, const PTok& inv, Args& args) {
    PTok t;
    next(src, t);  // the '(' that next_is_lparen saw
    args.assign(1, {});
    int depth = 1;
    while (true) {
        if (!next(src, t)) {
            diag_.error(inv.tok.loc, "unterminated argument list invoking macro '{}'", m.name);
            return false;
        }
        if (t.tok.kind == Tok::Punct) {
            if (t.tok.text == "(") {
                ++depth;
            } else if (t.tok.text == ")") {
                if (--depth == 0) break;
            } else if (t.tok.text == "," && depth == 1) {
                args.emplace_back();
                continue;
            }
        }
        args.back().push_back(std::move(t));
    }
    if (m.params.empty() && args.size() == 1 && args[0].empty()) {
        args.clear();
        return true;
    }
    if (args.size() != m.params.size()) {
        diag_.error(inv.tok.loc, "macro '{}' takes {} argument{}, but {} {} given", m.name,
                    m.params.size(), m.params.size() == 1 ? "" : "s", args.size(),
                    args.size() == 1 ? "was" : "were");
        return false;
    }
    return true;
}

MacroExpander::PTok MacroExpander::stringize(const std::vector<PTok>& arg,
                                             const PTok& inv) const {
    PTok s;
    s.tok.kind = Tok::StringLit;
    for (size_t i = 0; i < arg.size(); ++i) {
        if (i > 0 && arg[i].tok.space_before) s.tok.text += ' ';
        s.tok.text += spelling(arg[i].tok);
    }
    s.tok.loc = inv.tok.loc;
    return s;
}

void MacroExpander::append_or_paste(std::vector<PTok>& out, PTok t, bool paste, const PTok& inv) {
    if (!paste || out.empty()) {
        out.push_back(std::move(t));
        return;
    }
    PTok& left = out.back();
    std::string text = spelling(left.tok) + spelling(t.tok);
    LexResult r = lex_text(left.tok.loc.file, text, 4);
    if (r.errors.empty() && r.tokens.size() == 2) {
        left.tok.kind = r.tokens[0].kind;
        left.tok.text = std::move(r.tokens[0].text);
        return;
    }
    diag_.error(inv.tok.loc, "pasting '{}' and '{}' does not give a valid token",
                spelling(left.tok), spelling(t.tok));
    out.push_back(std::move(t));
}

void MacroExpander::substitute(const Macro& m, const PTok& inv, const Args& args) {
    uint32_t hide = hide_with(inv.hide, name_id(m.name));
    std::vector<PTok> result;
    bool paste = false;        // the previous body token was '##'
    bool placemarker = false;  // the last thing substituted was an empty argument
    const TokenList& body = m.body;
    for (size_t i = 0; i < body.size(); ++i) {
        const Token& b = body[i];
        if (is_punct(b, "##")) {
            paste = !placemarker;  // `empty ## x` is just x
            placemarker = false;
            continue;
        }
        if (m.function_like && is_punct(b, "#") && i + 1 < body.size()) {
            int p = param_index(m, body[i + 1]);
            if (p >= 0) {
                PTok s = stringize(args[p], inv);
                s.tok.expanded_from = b.loc;
                append_or_paste(result, std::move(s), paste, inv);
                paste = placemarker = false;
                ++i;
                continue;
            }
        }
        int p = param_index(m, b);
        if (p >= 0) {
            const std::vector<PTok>& a = args[p];
            if (a.empty()) {
                placemarker = !paste;  // `x ## empty` is just x
                paste = false;
                continue;
            }
            for (size_t k = 0; k < a.size(); ++k) {
                PTok t = a[k];
                if (k == 0) {
                    // The argument's first token takes the spacing of the parameter name.
                    t.tok.space_before = b.space_before;
                    append_or_paste(result, std::move(t), paste, inv);
                } else {
                    result.push_back(std::move(t));
                }
            }
            paste = placemarker = false;
            continue;
        }
        PTok t;
        t.tok = b;
        t.tok.loc = inv.tok.loc;
        t.tok.expanded_from = b.loc;
        t.tok.at_line_start = false;
        t.hide = hide;
        append_or_paste(result, std::move(t), paste, inv);
        paste = placemarker = false;
    }
    if (!result.empty()) {
        result.front().tok.at_line_start = inv.tok.at_line_start;
        result.front().tok.space_before = inv.tok.space_before;
    }
    produced_ += result.size();
    if (produced_ > max_tokens_) {
        if (!budget_reported_)
            diag_.error(inv.tok.loc,
                        "macro expansion produced more than {} tokens (a runaway macro?)",
                        max_tokens_);
        budget_reported_ = true;
        pending_.clear();
        return;
    }
    for (size_t i = result.size(); i-- > 0;) pending_.push_back(std::move(result[i]));
}

}  // namespace cl
