#include "rewrite/rule_parser.h"

#include <cctype>
#include <charconv>
#include <cstdlib>

namespace cl::rw {

namespace {

enum class Tok : uint8_t { End, Ident, Number, String, Punct, RuleName };

struct Token {
    Tok kind = Tok::End;
    std::string text;
    double num = 0;
    SourceLoc loc;
};

// The lexer of the rule language: identifiers, numbers, strings, punctuation;
// comments run from '#' or '//' to the end of the line. A rule name (after the
// keyword `rule`) may contain '-' so that names read like `mix-diffuse-n`.
class Lexer {
public:
    Lexer(std::string_view text, uint32_t file, Diagnostics& diag) : s_(text), file_(file), diag_(diag) {}

    std::vector<Token> run() {
        std::vector<Token> out;
        bool want_rule_name = false;
        for (;;) {
            skip_space();
            Token t;
            t.loc = {file_, line_, col()};
            if (i_ >= s_.size()) {
                out.push_back(t);
                return out;
            }
            char c = s_[i_];
            if (want_rule_name && (std::isalnum(uc(c)) || c == '_')) {
                t.kind = Tok::RuleName;
                while (i_ < s_.size() && (std::isalnum(uc(s_[i_])) || s_[i_] == '_' || s_[i_] == '-')) t.text += s_[i_++];
            } else if (std::isalpha(uc(c)) || c == '_') {
                t.kind = Tok::Ident;
                while (i_ < s_.size() && (std::isalnum(uc(s_[i_])) || s_[i_] == '_')) t.text += s_[i_++];
            } else if (std::isdigit(uc(c)) || (c == '.' && i_ + 1 < s_.size() && std::isdigit(uc(s_[i_ + 1])))) {
                t.kind = Tok::Number;
                size_t b = i_;
                while (i_ < s_.size() && (std::isdigit(uc(s_[i_])) || s_[i_] == '.')) ++i_;
                if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
                    ++i_;
                    if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
                    while (i_ < s_.size() && std::isdigit(uc(s_[i_]))) ++i_;
                }
                t.text = std::string(s_.substr(b, i_ - b));
                char* end = nullptr;
                t.num = std::strtod(t.text.c_str(), &end);
                if (end != t.text.c_str() + t.text.size()) diag_.error(t.loc, "malformed number '{}'", t.text);
            } else if (c == '"') {
                t.kind = Tok::String;
                ++i_;
                bool closed = false;
                while (i_ < s_.size() && s_[i_] != '\n') {
                    if (s_[i_] == '"') {
                        closed = true;
                        ++i_;
                        break;
                    }
                    if (s_[i_] == '\\' && i_ + 1 < s_.size()) ++i_;
                    t.text += s_[i_++];
                }
                if (!closed) diag_.error(t.loc, "unterminated string");
            } else {
                t.kind = Tok::Punct;
                static const char* two[] = {"->", ":=", "==", "!=", "<=", ">=", "&&", "||"};
                for (const char* p : two)
                    if (s_.substr(i_, 2) == p) t.text = p;
                if (t.text.empty()) {
                    if (std::string_view("()+-*/%<>!?:;,=").find(c) == std::string_view::npos) {
                        diag_.error(t.loc, "unexpected character '{}'", std::isprint(uc(c)) ? std::string(1, c) : "\\x" + hex(c));
                        ++i_;
                        continue;
                    }
                    t.text = std::string(1, c);
                }
                i_ += t.text.size();
            }
            want_rule_name = t.kind == Tok::Ident && t.text == "rule" && (out.empty() || is_stmt_end(out.back()));
            out.push_back(std::move(t));
        }
    }

private:
    static unsigned char uc(char c) { return static_cast<unsigned char>(c); }
    static std::string hex(char c) {
        const char* d = "0123456789abcdef";
        return {d[uc(c) >> 4], d[uc(c) & 15]};
    }
    static bool is_stmt_end(const Token& t) { return t.kind == Tok::Punct && t.text == ";"; }
    uint32_t col() const { return static_cast<uint32_t>(i_ - line_start_ + 1); }
    void skip_space() {
        while (i_ < s_.size()) {
            char c = s_[i_];
            if (c == '\n') {
                ++line_;
                line_start_ = ++i_;
            } else if (std::isspace(uc(c))) {
                ++i_;
            } else if (c == '#' || (c == '/' && i_ + 1 < s_.size() && s_[i_ + 1] == '/')) {
                while (i_ < s_.size() && s_[i_] != '\n') ++i_;
            } else {
                break;
            }
        }
    }

    std::string_view s_;
    uint32_t file_;
    Diagnostics& diag_;
    size_t i_ = 0, line_start_ = 0;
    uint32_t line_ = 1;
};

// Recursive-descent parser. Expression precedence, lowest first:
//   ?:  ||  &&  == !=  < <= > >=  + -  * / %  unary - !  call/primary
class Parser {
public:
    Parser(std::vector<Token> toks, Diagnostics& diag) : t_(std::move(toks)), diag_(diag) {}

    ast::File file() {
        ast::File f;
        while (!at_end()) {
            size_t errors = diag_.error_count();
            statement(f);
            if (diag_.error_count() != errors) sync();
            if (diag_.saturated()) break;
        }
        return f;
    }

    ast::ExprPtr lone_expression() {
        ast::ExprPtr e = expr();
        if (e && !at_end()) error_expected("end of expression");
        return diag_.has_errors() ? nullptr : std::move(e);
    }

private:
    static constexpr int kMaxDepth = 200;  // nesting limit: no stack overflow on hostile input

    const Token& peek(size_t k = 0) const { return t_[std::min(p_ + k, t_.size() - 1)]; }
    bool at_end() const { return peek().kind == Tok::End; }
    bool is_punct(std::string_view s, size_t k = 0) const { return peek(k).kind == Tok::Punct && peek(k).text == s; }
    bool is_word(std::string_view s) const { return peek().kind == Tok::Ident && peek().text == s; }
    Token take() { return t_[p_ < t_.size() - 1 ? p_++ : p_]; }
    bool accept(std::string_view s) {
        if (!is_punct(s)) return false;
        ++p_;
        return true;
    }
    void error_expected(std::string_view what) {
        const Token& t = peek();
        std::string got = t.kind == Tok::End ? "end of file" : "'" + t.text + "'";
        diag_.error(t.loc, "expected {}, got {}", what, got);
    }
    bool expect(std::string_view s) {
        if (accept(s)) return true;
        error_expected("'" + std::string(s) + "'");
        return false;
    }
    bool ident(std::string& out, SourceLoc& loc, std::string_view what) {
        if (peek().kind != Tok::Ident) {
            error_expected(what);
            return false;
        }
        loc = peek().loc;
        out = take().text;
        return true;
    }
    // Skip to just after the next ';' (or to the end).
    void sync() {
        while (!at_end() && !is_punct(";")) ++p_;
        accept(";");
    }

    void statement(ast::File& f) {
        if (is_word("target")) {
            SourceLoc kw = take().loc;
            std::string name;
            SourceLoc loc;
            if (!ident(name, loc, "a target name")) return;
            if (!f.target.empty()) diag_.error(kw, "a rule file declares one target; '{}' was declared before", f.target);
            f.target = name;
            f.target_loc = kw;
            expect(";");
        } else if (is_word("option")) {
            take();
            ast::OptionDecl o;
            if (!ident(o.name, o.loc, "an option name") || !expect("=")) return;
            bool neg = accept("-");
            if (peek().kind != Tok::Number) return error_expected("a number");
            o.value = neg ? -take().num : take().num;
            if (expect(";")) f.options.push_back(std::move(o));
        } else if (is_word("func")) {
            take();
            ast::FuncDecl fn;
            if (!ident(fn.name, fn.loc, "a function name") || !expect("(")) return;
            if (!is_punct(")")) {
                do {
                    std::string p;
                    SourceLoc pl;
                    if (!ident(p, pl, "a parameter name")) return;
                    fn.params.push_back(p);
                    fn.param_locs.push_back(pl);
                } while (accept(","));
            }
            if (!expect(")") || !expect("=")) return;
            fn.body = expr();
            if (fn.body && expect(";")) f.funcs.push_back(std::move(fn));
        } else if (is_word("normal")) {
            take();
            ast::NormalDecl n;
            if (!ident(n.name, n.loc, "a normal form name")) return;
            if (accept("(")) {
                if (!is_punct(")")) {
                    do {
                        ast::FieldDecl fd;
                        if (!ident(fd.name, fd.loc, "a field name") || !expect(":")) return;
                        if (!ident(fd.type, fd.type_loc, "a field type")) return;
                        if (accept("=")) {
                            fd.default_value = expr();
                            if (!fd.default_value) return;
                        }
                        n.fields.push_back(std::move(fd));
                    } while (accept(","));
                }
                if (!expect(")")) return;
            }
            if (!expect(":=")) return;
            n.realisation = expr();
            if (n.realisation && expect(";")) f.normals.push_back(std::move(n));
        } else if (is_word("rule")) {
            take();
            ast::RuleDecl r;
            if (peek().kind != Tok::RuleName) return error_expected("a rule name");
            r.loc = peek().loc;
            r.name = take().text;
            if (!expect(":")) return;
            r.pattern = expr();
            if (!r.pattern || !expect("->")) return;
            r.replacement = expr();
            if (!r.replacement) return;
            while (is_word("if") || is_word("maybe") || is_word("where")) {
                std::string kw = peek().text;
                SourceLoc kl = take().loc;
                if (kw == "where") {
                    do {
                        ast::Clause c;
                        c.kind = ast::Clause::Where;
                        c.loc = kl;
                        if (!ident(c.name, c.name_loc, "a name to bind") || !expect("=")) return;
                        c.expr = expr();
                        if (!c.expr) return;
                        r.clauses.push_back(std::move(c));
                    } while (accept(","));
                } else {
                    ast::Clause c;
                    c.kind = kw == "if" ? ast::Clause::If : ast::Clause::Maybe;
                    c.loc = kl;
                    c.expr = expr();
                    if (!c.expr) return;
                    r.clauses.push_back(std::move(c));
                }
            }
            if (expect(";")) f.rules.push_back(std::move(r));
        } else {
            error_expected("'target', 'option', 'func', 'normal' or 'rule'");
        }
    }

    ast::ExprPtr node(ast::ExprKind k, SourceLoc loc, std::string text = {}) {
        auto e = std::make_unique<ast::Expr>();
        e->kind = k;
        e->loc = loc;
        e->text = std::move(text);
        return e;
    }

    ast::ExprPtr expr() {
        if (++depth_ > kMaxDepth) {
            diag_.error(peek().loc, "expression nested deeper than {} levels", kMaxDepth);
            --depth_;
            return nullptr;
        }
        ast::ExprPtr e = ternary();
        --depth_;
        return e;
    }

    ast::ExprPtr ternary() {
        ast::ExprPtr c = binary(0);
        if (!c || !is_punct("?")) return c;
        SourceLoc loc = take().loc;
        ast::ExprPtr a = expr();
        if (!a || !expect(":")) return nullptr;
        ast::ExprPtr b = expr();
        if (!b) return nullptr;
        auto e = node(ast::ExprKind::Ternary, loc, "?");
        e->a = std::move(c);
        e->b = std::move(a);
        e->c = std::move(b);
        return e;
    }

    static int precedence(const Token& t) {
        if (t.kind != Tok::Punct) return -1;
        static const std::pair<const char*, int> ops[] = {{"||", 0}, {"&&", 1}, {"==", 2}, {"!=", 2}, {"<", 3},
                                                          {"<=", 3}, {">", 3},  {">=", 3}, {"+", 4},  {"-", 4},
                                                          {"*", 5},  {"/", 5},  {"%", 5}};
        for (auto& [s, p] : ops)
            if (t.text == s) return p;
        return -1;
    }

    ast::ExprPtr binary(int min_prec) {
        ast::ExprPtr lhs = unary();
        while (lhs) {
            int p = precedence(peek());
            if (p < min_prec) break;
            Token op = take();
            ast::ExprPtr rhs = binary(p + 1);
            if (!rhs) return nullptr;
            auto e = node(ast::ExprKind::Binary, op.loc, op.text);
            e->a = std::move(lhs);
            e->b = std::move(rhs);
            lhs = std::move(e);
        }
        return lhs;
    }

    ast::ExprPtr unary() {
        if (is_punct("-") || is_punct("!")) {
            Token op = take();
            if (++depth_ > kMaxDepth) {
                diag_.error(op.loc, "expression nested deeper than {} levels", kMaxDepth);
                return nullptr;
            }
            ast::ExprPtr a = unary();
            --depth_;
            if (!a) return nullptr;
            // Fold a negative literal right here so `-1` is a number.
            if (op.text == "-" && a->kind == ast::ExprKind::Number) {
                a->num = -a->num;
                a->loc = op.loc;
                return a;
            }
            auto e = node(ast::ExprKind::Unary, op.loc, op.text);
            e->a = std::move(a);
            return e;
        }
        return primary();
    }

    ast::ExprPtr primary() {
        const Token& t = peek();
        if (t.kind == Tok::Number) {
            auto e = node(ast::ExprKind::Number, t.loc, t.text);
            e->num = take().num;
            return e;
        }
        if (t.kind == Tok::String) {
            SourceLoc loc = t.loc;
            return node(ast::ExprKind::String, loc, take().text);
        }
        if (t.kind == Tok::Ident) {
            SourceLoc loc = t.loc;
            std::string name = take().text;
            if (!accept("(")) return node(ast::ExprKind::Name, loc, std::move(name));
            auto e = node(ast::ExprKind::Call, loc, std::move(name));
            if (!is_punct(")")) {
                do {
                    ast::Arg a;
                    if (peek().kind == Tok::Ident && is_punct("=", 1)) {
                        a.name_loc = peek().loc;
                        a.name = take().text;
                        take();
                    }
                    a.value = expr();
                    if (!a.value) return nullptr;
                    e->args.push_back(std::move(a));
                } while (accept(","));
            }
            if (!expect(")")) return nullptr;
            return e;
        }
        if (accept("(")) {
            ast::ExprPtr e = expr();
            if (!e || !expect(")")) return nullptr;
            return e;
        }
        error_expected("an expression");
        return nullptr;
    }

    std::vector<Token> t_;
    Diagnostics& diag_;
    size_t p_ = 0;
    int depth_ = 0;
};

}  // namespace

ast::File parse_rule_file(const SourceManager& sm, uint32_t file, Diagnostics& diag) {
    Lexer lex(sm.text(file), file, diag);
    Parser p(lex.run(), diag);
    return p.file();
}

ast::ExprPtr parse_rule_expression(const SourceManager& sm, uint32_t file, Diagnostics& diag) {
    Lexer lex(sm.text(file), file, diag);
    std::vector<Token> toks = lex.run();
    if (diag.has_errors()) return nullptr;
    Parser p(std::move(toks), diag);
    return p.lone_expression();
}

}  // namespace cl::rw
