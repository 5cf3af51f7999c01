#include "frontend/preprocessor.h"

#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "frontend/lex_cache.h"
#include "frontend/lexer.h"
#include "frontend/pp_expression.h"
#include "frontend/pp_macros.h"

namespace cl {
namespace {

namespace fs = std::filesystem;

constexpr size_t kMaxIncludeDepth = 200;
constexpr size_t kMaxLexErrorsPerFile = 1000;
constexpr size_t kNone = static_cast<size_t>(-1);

bool is_punct(const Token& t, const char* p) { return t.kind == Tok::Punct && t.text == p; }
bool is_ident(const Token& t, const char* s) { return t.kind == Tok::Ident && t.text == s; }
bool is_directive_start(const Token& t) { return t.at_line_start && is_punct(t, "#"); }

// One open #if/#ifdef/#ifndef.
struct Cond {
    bool parent_active;  // the region around it is being processed
    bool taking;         // the current branch is being processed
    bool done;           // some branch has been taken (later #elif/#else are skipped)
    bool seen_else;
    SourceLoc loc;
    std::string kind;  // "if", "ifdef", "ifndef", for messages
};

// A file being read: its tokens, the read position and its include-guard bookkeeping.
struct Frame {
    uint32_t file = 0;
    std::string dir;        // folder searched first for its #include; empty if none
    std::string canonical;  // for #pragma once and guards; empty for non-disk text
    std::shared_ptr<const LexResult> lexed;
    // Set when no other frame can read these tokens (the root file): they are moved to
    // the output instead of copied. Tokens before pos are then moved-from.
    std::shared_ptr<LexResult> owned;
    size_t pos = 0;
    size_t next_error = 0;
    size_t cond_base = 0;  // the conditional stack depth when the file was entered
    // Include guard: the file starts with `#ifndef G` and its `#endif` is the last line.
    std::string guard;
    size_t guard_cond = kNone;
    size_t guard_end = kNone;
    bool guard_broken = false;

    const TokenList& tokens() const { return lexed->tokens; }
    const Token& tok() const { return lexed->tokens[pos]; }
};

class Preprocessor;

// The current file between two directives, as seen by the macro expander.
class FileSource final : public TokenSource {
public:
    FileSource(Preprocessor& pp, Frame& f) : pp_(pp), f_(f) {}
    const Token* peek() override;
    Token take() override;

private:
    Preprocessor& pp_;
    Frame& f_;
};

// The tokens of an #if line.
class ListSource final : public TokenSource {
public:
    explicit ListSource(const TokenList& toks) : toks_(toks) {}
    const Token* peek() override { return pos_ < toks_.size() ? &toks_[pos_] : nullptr; }
    Token take() override { return toks_[pos_++]; }

private:
    const TokenList& toks_;
    size_t pos_ = 0;
};

class Preprocessor {
public:
    Preprocessor(SourceManager& sm, Diagnostics& diag, const PreprocessOptions& opt)
        : sm_(sm), diag_(diag), opt_(opt), macros_(diag, opt.max_expansion_tokens) {}

    TokenList run(uint32_t root);

    // Reports the lexing errors of f that lie before token index `upto`; those in a
    // skipped region only if they hold anywhere.
    void reach(Frame& f, size_t upto, bool active) {
        const std::vector<LexError>& errs = f.lexed->errors;
        while (f.next_error < errs.size() && errs[f.next_error].token_index < upto) {
            const LexError& e = errs[f.next_error++];
            if (active || !e.skippable) diag_.error(e.loc, "{}", e.message);
        }
    }

private:
    bool active() const { return cond_.empty() || cond_.back().taking; }
    void push_frame(uint32_t file, std::string dir, std::string canonical);
    void finish_frame();
    void skip_inactive(Frame& f);
    void directive(Frame& f);

    void do_include(Frame& f, const TokenList& line);
    std::optional<std::string> find_include(const Frame& f, const std::string& name,
                                            std::vector<std::string>& searched) const;
    void do_define(const TokenList& line);
    void do_undef(const TokenList& line);
    std::optional<std::string> macro_name(const TokenList& line, const char* directive);
    bool eval_condition(const TokenList& line);
    void do_if(Frame& f, const TokenList& line, size_t start);
    void do_else(Frame& f, const TokenList& line, bool is_elif);
    void do_endif(Frame& f, const TokenList& line);
    std::string rest_of_line(const Token& name) const;
    void extra_tokens(const TokenList& line, size_t used, const char* directive);

    SourceManager& sm_;
    Diagnostics& diag_;
    const PreprocessOptions& opt_;
    MacroExpander macros_;
    std::vector<std::unique_ptr<Frame>> frames_;
    std::vector<Cond> cond_;
    std::unordered_set<std::string> once_;                      // #pragma once files
    std::unordered_map<std::string, std::string> guards_;       // file -> guard macro
    std::unordered_map<std::string, uint32_t> loaded_;          // file -> source id
    std::unordered_map<uint32_t, std::shared_ptr<const LexResult>> lexed_;
    TokenList out_;
    Token root_end_;
    uint32_t root_ = 0;
};

const Token* FileSource::peek() {
    const Token& t = f_.tok();
    if (t.kind == Tok::End || is_directive_start(t)) return nullptr;
    return &t;
}

Token FileSource::take() {
    pp_.reach(f_, f_.pos + 1, true);
    if (f_.owned) return std::move(f_.owned->tokens[f_.pos++]);
    return f_.lexed->tokens[f_.pos++];
}

void Preprocessor::push_frame(uint32_t file, std::string dir, std::string canonical) {
    auto f = std::make_unique<Frame>();
    f->file = file;
    f->dir = std::move(dir);
    f->canonical = std::move(canonical);
    if (file == root_ && frames_.empty()) {
        f->owned = std::make_shared<LexResult>(lex_deferred(file, sm_, kMaxLexErrorsPerFile));
        f->lexed = f->owned;
        out_.reserve(f->owned->tokens.size());
    } else {
        auto& lexed = lexed_[file];
        if (!lexed)
            lexed = f->canonical.empty()
                        ? std::make_shared<const LexResult>(lex_deferred(file, sm_, kMaxLexErrorsPerFile))
                        : lex_cached(f->canonical, file, sm_, kMaxLexErrorsPerFile);
        f->lexed = lexed;
        // Included tokens are appended to the output: grow it once per file, not by
        // repeated doubling moves.
        size_t need = out_.size() + lexed->tokens.size();
        if (need > out_.capacity()) out_.reserve(std::max(need, 2 * out_.capacity()));
    }
    f->cond_base = cond_.size();
    frames_.push_back(std::move(f));
}

void Preprocessor::finish_frame() {
    Frame& f = *frames_.back();
    reach(f, f.tokens().size(), active());
    while (cond_.size() > f.cond_base) {
        const Cond& c = cond_.back();
        diag_.error(c.loc, "unterminated '#{}': no matching '#endif' before the end of '{}'",
                    c.kind, sm_.name(f.file));
        cond_.pop_back();
    }
    if (!f.guard.empty() && !f.guard_broken && f.guard_end == f.tokens().size() - 1 &&
        !f.canonical.empty())
        guards_[f.canonical] = f.guard;
    if (f.file == root_) root_end_ = f.tokens().back();
    frames_.pop_back();
}

void Preprocessor::skip_inactive(Frame& f) {
    const TokenList& toks = f.tokens();
    size_t p = f.pos;
    while (toks[p].kind != Tok::End && !is_directive_start(toks[p])) ++p;
    f.pos = p;
    reach(f, p, false);
}

TokenList Preprocessor::run(uint32_t root) {
    root_ = root;
    root_end_.loc = {root, 1, 1};
    // Predefined and command-line macros go through the #define path like any source.
    std::string predefined = fmt::format(
        "#define OSL_VERSION_MAJOR {}\n#define OSL_VERSION_MINOR {}\n#define OSL_VERSION {}\n",
        opt_.osl_version_major, opt_.osl_version_minor,
        opt_.osl_version_major * 10000 + opt_.osl_version_minor * 100);
    for (const auto& [name, value] : opt_.defines) {
        std::string v = value.empty() ? "1" : value;
        for (char& c : v)
            if (c == '\n' || c == '\r') c = ' ';
        predefined += fmt::format("#define {} {}\n", name, v);
    }
    uint32_t builtin = sm_.add("<built-in>", std::move(predefined));

    const std::string& root_name = sm_.name(root);
    std::string dir, canonical;
    if (!root_name.empty() && root_name[0] != '<') {
        fs::path parent = fs::path(root_name).parent_path();
        dir = parent.empty() ? std::string(".") : parent.string();
        std::error_code ec;
        canonical = fs::weakly_canonical(root_name, ec).string();
    }
    push_frame(root, dir, canonical);
    push_frame(builtin, "", "");

    while (!frames_.empty() && !diag_.saturated()) {
        Frame& f = *frames_.back();
        const Token& t = f.tok();
        if (t.kind == Tok::End) {
            finish_frame();
        } else if (is_directive_start(t)) {
            directive(f);
        } else if (!active()) {
            skip_inactive(f);
        } else {
            FileSource src(*this, f);
            macros_.expand(src, out_);
        }
    }
    Token end;
    end.kind = Tok::End;
    end.loc = root_end_.loc;
    end.at_line_start = true;
    out_.push_back(std::move(end));
    return std::move(out_);
}

void Preprocessor::directive(Frame& f) {
    const TokenList& toks = f.tokens();
    size_t start = f.pos;
    size_t e = start + 1;
    while (toks[e].kind != Tok::End && !toks[e].at_line_start) ++e;
    bool was_active = active();
    reach(f, e, was_active);
    TokenList line(toks.begin() + static_cast<long>(start) + 1, toks.begin() + static_cast<long>(e));
    f.pos = e;  // before anything can push a new frame
    if (line.empty()) return;  // the null directive
    const Token& name = line[0];
    if (name.kind != Tok::Ident) {
        // `# 12 "file"` line markers are ignored; anything else is an error.
        if (was_active && name.kind != Tok::IntLit)
            diag_.error(name.loc, "expected a preprocessor directive name after '#', found '{}'",
                        MacroExpander::spelling(name));
        return;
    }
    const std::string& d = name.text;
    if (d == "if" || d == "ifdef" || d == "ifndef") return do_if(f, line, start);
    if (d == "elif") return do_else(f, line, true);
    if (d == "else") return do_else(f, line, false);
    if (d == "endif") return do_endif(f, line);
    if (!was_active) return;  // other directives in skipped regions are not looked at
    if (d == "include") return do_include(f, line);
    if (d == "define") return do_define(line);
    if (d == "undef") return do_undef(line);
    if (d == "error") {
        diag_.error(name.loc, "#error {}", rest_of_line(name));
        return;
    }
    if (d == "warning") {
        diag_.warning(name.loc, "#warning {}", rest_of_line(name));
        return;
    }
    if (d == "pragma") {
        if (line.size() > 1 && is_ident(line[1], "once") && !f.canonical.empty())
            once_.insert(f.canonical);
        return;  // other pragmas mean nothing to closure-lod
    }
    if (d == "line") return;
    diag_.error(name.loc, "unknown preprocessor directive '#{}'", d);
}

std::string Preprocessor::rest_of_line(const Token& name) const {
    std::string_view line = sm_.line(name.loc.file, name.loc.line);
    size_t from = name.loc.col - 1 + name.text.size();
    if (from >= line.size()) return {};
    std::string_view rest = line.substr(from);
    while (!rest.empty() && (rest.front() == ' ' || rest.front() == '\t')) rest.remove_prefix(1);
    while (!rest.empty() && (rest.back() == ' ' || rest.back() == '\t' || rest.back() == '\\'))
        rest.remove_suffix(1);
    return std::string(rest);
}

void Preprocessor::extra_tokens(const TokenList& line, size_t used, const char* directive) {
    if (line.size() > used)
        diag_.warning(line[used].loc, "extra tokens at the end of #{} are ignored", directive);
}

std::optional<std::string> Preprocessor::macro_name(const TokenList& line, const char* directive) {
    if (line.size() < 2) {
        diag_.error(line[0].loc, "macro name missing after #{}", directive);
        return std::nullopt;
    }
    if (line[1].kind != Tok::Ident) {
        diag_.error(line[1].loc, "macro name must be an identifier, found '{}'",
                    MacroExpander::spelling(line[1]));
        return std::nullopt;
    }
    return line[1].text;
}

// ---- conditionals ----

bool Preprocessor::eval_condition(const TokenList& line) {
    // `defined X` and `defined(X)` are replaced before macro expansion.
    TokenList expr;
    for (size_t j = 1; j < line.size(); ++j) {
        const Token& t = line[j];
        if (!is_ident(t, "defined")) {
            expr.push_back(t);
            continue;
        }
        const Token* name = nullptr;
        if (j + 1 < line.size() && line[j + 1].kind == Tok::Ident) {
            name = &line[j + 1];
            j += 1;
        } else if (j + 3 < line.size() && is_punct(line[j + 1], "(") &&
                   line[j + 2].kind == Tok::Ident && is_punct(line[j + 3], ")")) {
            name = &line[j + 2];
            j += 3;
        } else {
            diag_.error(t.loc, "expected a macro name after 'defined', as 'defined(NAME)'");
            return false;
        }
        Token v = t;
        v.kind = Tok::IntLit;
        v.text.assign(1, macros_.defined(name->text) ? '1' : '0');
        expr.push_back(std::move(v));
    }
    TokenList expanded;
    ListSource src(expr);
    macros_.expand(src, expanded);
    std::optional<int64_t> v = eval_pp_expression(expanded, line[0].loc, diag_);
    return v && *v != 0;
}

void Preprocessor::do_if(Frame& f, const TokenList& line, size_t start) {
    const std::string& kind = line[0].text;
    Cond c{active(), false, false, false, line[0].loc, kind};
    if (c.parent_active) {
        if (kind == "if") {
            c.taking = eval_condition(line);
        } else if (std::optional<std::string> name = macro_name(line, kind.c_str())) {
            c.taking = macros_.defined(*name) == (kind == "ifdef");
            extra_tokens(line, 2, kind.c_str());
            if (kind == "ifndef" && start == 0 && cond_.size() == f.cond_base) {
                f.guard = *name;
                f.guard_cond = cond_.size();
            }
        }
    }
    c.done = c.taking || !c.parent_active;
    cond_.push_back(std::move(c));
}

void Preprocessor::do_else(Frame& f, const TokenList& line, bool is_elif) {
    const char* what = is_elif ? "elif" : "else";
    if (cond_.size() <= f.cond_base) {
        diag_.error(line[0].loc, "'#{}' without a matching '#if'", what);
        return;
    }
    Cond& c = cond_.back();
    if (c.seen_else) {
        diag_.error(line[0].loc, "'#{}' after '#else'", what);
        diag_.note(c.loc, "the '#{}' it belongs to is here", c.kind);
        return;
    }
    if (cond_.size() - 1 == f.guard_cond) f.guard_broken = true;
    if (!is_elif) {
        extra_tokens(line, 1, "else");
        c.seen_else = true;
        c.taking = c.parent_active && !c.done;
        c.done = true;
        return;
    }
    if (c.done) {
        c.taking = false;
        return;
    }
    c.taking = eval_condition(line);
    c.done = c.taking;
}

void Preprocessor::do_endif(Frame& f, const TokenList& line) {
    if (cond_.size() <= f.cond_base) {
        diag_.error(line[0].loc, "'#endif' without a matching '#if'");
        return;
    }
    extra_tokens(line, 1, "endif");
    if (cond_.size() - 1 == f.guard_cond) f.guard_end = f.pos;
    cond_.pop_back();
}

// ---- macros ----

void Preprocessor::do_define(const TokenList& line) {
    std::optional<std::string> name = macro_name(line, "define");
    if (!name) return;
    if (*name == "defined") {
        diag_.error(line[1].loc, "'defined' cannot be used as a macro name");
        return;
    }
    Macro m;
    m.name = *name;
    m.loc = line[1].loc;
    size_t i = 2;
    if (i < line.size() && is_punct(line[i], "(") && !line[i].space_before) {
        m.function_like = true;
        ++i;
        bool closed = false;
        while (i < line.size()) {
            const Token& t = line[i];
            if (is_punct(t, ")") && m.params.empty()) {
                closed = true, ++i;
                break;
            }
            if (is_punct(t, ".")) {
                diag_.error(t.loc, "variadic macros are not supported ('{}')", m.name);
                return;
            }
            if (t.kind != Tok::Ident) {
                diag_.error(t.loc, "expected a parameter name in the definition of macro '{}'",
                            m.name);
                return;
            }
            for (const std::string& p : m.params)
                if (p == t.text) {
                    diag_.error(t.loc, "duplicate parameter '{}' in macro '{}'", t.text, m.name);
                    return;
                }
            m.params.push_back(t.text);
            ++i;
            if (i < line.size() && is_punct(line[i], ",")) {
                ++i;
            } else if (i < line.size() && is_punct(line[i], ")")) {
                closed = true, ++i;
                break;
            } else {
                break;
            }
        }
        if (!closed) {
            diag_.error(i < line.size() ? line[i].loc : line.back().loc,
                        "expected ',' or ')' in the parameter list of macro '{}'", m.name);
            return;
        }
    }
    m.body.assign(line.begin() + static_cast<long>(i), line.end());
    if (!m.body.empty() && (is_punct(m.body.front(), "##") || is_punct(m.body.back(), "##"))) {
        const Token& bad = is_punct(m.body.front(), "##") ? m.body.front() : m.body.back();
        diag_.error(bad.loc, "'##' cannot be at either end of a macro body");
        return;
    }
    if (m.function_like)
        for (size_t j = 0; j < m.body.size(); ++j) {
            if (!is_punct(m.body[j], "#")) continue;
            const Token* next = j + 1 < m.body.size() ? &m.body[j + 1] : nullptr;
            bool param = next && next->kind == Tok::Ident &&
                         std::find(m.params.begin(), m.params.end(), next->text) != m.params.end();
            if (!param) {
                diag_.error(m.body[j].loc, "'#' is not followed by a parameter of macro '{}'",
                            m.name);
                return;
            }
        }
    macros_.define(std::move(m));
}

void Preprocessor::do_undef(const TokenList& line) {
    if (std::optional<std::string> name = macro_name(line, "undef")) {
        macros_.undef(*name);
        extra_tokens(line, 2, "undef");
    }
}

// ---- includes ----

std::optional<std::string> Preprocessor::find_include(const Frame& f, const std::string& name,
                                                      std::vector<std::string>& searched) const {
    std::error_code ec;
    fs::path p(name);
    if (p.is_absolute()) {
        searched.push_back(name);
        return fs::is_regular_file(p, ec) ? std::optional<std::string>(name) : std::nullopt;
    }
    std::vector<std::string> dirs;
    if (!f.dir.empty()) dirs.push_back(f.dir);
    dirs.insert(dirs.end(), opt_.include_dirs.begin(), opt_.include_dirs.end());
    for (const std::string& d : dirs) {
        searched.push_back(d);
        fs::path candidate = fs::path(d) / p;
        if (fs::is_regular_file(candidate, ec)) return candidate.lexically_normal().string();
    }
    return std::nullopt;
}

void Preprocessor::do_include(Frame& f, const TokenList& line) {
    if (line.size() < 2) {
        diag_.error(line[0].loc, "expected \"FILE\" or <FILE> after #include");
        return;
    }
    const Token& a = line[1];
    std::string name;
    if (a.kind == Tok::StringLit) {
        name = a.text;
        extra_tokens(line, 2, "include");
    } else if (is_punct(a, "<") && !a.expanded_from.valid()) {
        // The header name is taken from the source text: `<a/b.h>` is not OSL tokens.
        std::string_view src = sm_.line(a.loc.file, a.loc.line).substr(a.loc.col);
        size_t close = src.find('>');
        if (close == std::string_view::npos || close == 0) {
            diag_.error(a.loc, "expected '>' to close the #include file name");
            return;
        }
        name = std::string(src.substr(0, close));
    } else {
        diag_.error(a.loc, "expected \"FILE\" or <FILE> after #include, found '{}'",
                    MacroExpander::spelling(a));
        return;
    }
    if (name == "stdosl.h") return;  // known to the front-end, see the header comment
    if (frames_.size() > kMaxIncludeDepth) {
        diag_.error(a.loc,
                    "#include nested more than {} levels deep, including '{}' (an include cycle?)",
                    kMaxIncludeDepth, name);
        return;
    }
    std::vector<std::string> searched;
    std::optional<std::string> path = find_include(f, name, searched);
    if (!path) {
        std::string list;
        for (const std::string& s : searched) list += (list.empty() ? "" : ", ") + s;
        diag_.error(a.loc, "cannot find include file '{}' (searched: {})", name,
                    list.empty() ? "no include directories" : list);
        return;
    }
    std::error_code ec;
    std::string canonical = fs::weakly_canonical(*path, ec).string();
    if (ec) canonical = *path;
    if (once_.count(canonical)) return;
    auto guard = guards_.find(canonical);
    if (guard != guards_.end() && macros_.defined(guard->second)) return;
    uint32_t id;
    auto known = loaded_.find(canonical);
    if (known != loaded_.end()) {
        id = known->second;
    } else {
        std::optional<uint32_t> loaded = sm_.load(*path);
        if (!loaded) {
            diag_.error(a.loc, "cannot read include file '{}'", *path);
            return;
        }
        id = *loaded;
        loaded_.emplace(canonical, id);
    }
    std::string dir = fs::path(*path).parent_path().string();
    push_frame(id, dir.empty() ? std::string(".") : dir, canonical);
}

}  // namespace

TokenList preprocess(uint32_t file_id, SourceManager& sm, Diagnostics& diag,
                     const PreprocessOptions& opt) {
    return Preprocessor(sm, diag, opt).run(file_id);
}

}  // namespace cl
