#include "frontend/pp_expression.h"

#include <charconv>
#include <limits>
#include <string>

namespace cl {
namespace {

constexpr int kMaxDepth = 256;  // nested parentheses / unary operators / ternaries

struct ExprError {};  // unwinds the evaluator after an error has been reported

// Binary operator precedence, higher binds tighter; 0 for a non-operator.
int precedence(const Token& t) {
    if (t.kind != Tok::Punct) return 0;
    const std::string& s = t.text;
    if (s == "||") return 1;
    if (s == "&&") return 2;
    if (s == "|") return 3;
    if (s == "^") return 4;
    if (s == "&") return 5;
    if (s == "==" || s == "!=") return 6;
    if (s == "<" || s == ">" || s == "<=" || s == ">=") return 7;
    if (s == "<<" || s == ">>") return 8;
    if (s == "+" || s == "-") return 9;
    if (s == "*" || s == "/" || s == "%") return 10;
    return 0;
}

class Evaluator {
public:
    Evaluator(const TokenList& toks, SourceLoc directive, Diagnostics& diag)
        : toks_(toks), directive_(directive), diag_(diag) {}

    int64_t run() {
        if (at_end()) fail(directive_, "#if with no expression");
        int64_t v = ternary(true);
        if (!at_end()) fail(cur().loc, "unexpected '{}' in preprocessor expression", cur().text);
        return v;
    }

private:
    bool at_end() const { return pos_ >= toks_.size() || toks_[pos_].kind == Tok::End; }
    const Token& cur() const { return toks_[pos_]; }
    SourceLoc loc_here() const { return at_end() ? last_loc() : cur().loc; }
    SourceLoc last_loc() const { return pos_ > 0 ? toks_[pos_ - 1].loc : directive_; }
    bool is(const char* p) const { return !at_end() && cur().kind == Tok::Punct && cur().text == p; }

    template <class... A>
    [[noreturn]] void fail(SourceLoc loc, fmt::format_string<A...> f, A&&... a) {
        diag_.error(loc, f, std::forward<A>(a)...);
        throw ExprError{};
    }
    void expect(const char* p, const char* what) {
        if (!is(p)) fail(loc_here(), "expected '{}' {} in preprocessor expression", p, what);
        ++pos_;
    }
    void enter() {
        if (++depth_ > kMaxDepth)
            fail(loc_here(), "preprocessor expression nested too deeply (limit {})", kMaxDepth);
    }

    int64_t ternary(bool eval) {
        enter();
        int64_t c = binary(1, eval);
        if (is("?")) {
            ++pos_;
            int64_t a = ternary(eval && c != 0);
            expect(":", "after the '?' branch");
            int64_t b = ternary(eval && c == 0);
            c = c != 0 ? a : b;
        }
        --depth_;
        return c;
    }

    int64_t binary(int min_prec, bool eval) {
        int64_t lhs = unary(eval);
        while (!at_end()) {
            int prec = precedence(cur());
            if (prec == 0 || prec < min_prec) break;
            const Token& op = cur();
            ++pos_;
            bool rhs_eval = eval;
            if (op.text == "&&") rhs_eval = eval && lhs != 0;
            if (op.text == "||") rhs_eval = eval && lhs == 0;
            int64_t rhs = binary(prec + 1, rhs_eval);
            lhs = apply(op, lhs, rhs, rhs_eval);
        }
        return lhs;
    }

    int64_t apply(const Token& op, int64_t a, int64_t b, bool eval) {
        const std::string& s = op.text;
        auto ua = static_cast<uint64_t>(a), ub = static_cast<uint64_t>(b);
        // + - * wrap like the unsigned arithmetic they are done in (no UB on overflow).
        if (s == "+") return static_cast<int64_t>(ua + ub);
        if (s == "-") return static_cast<int64_t>(ua - ub);
        if (s == "*") return static_cast<int64_t>(ua * ub);
        if (s == "/" || s == "%") {
            if (!eval) return 0;
            if (b == 0) fail(op.loc, "division by zero in preprocessor expression");
            if (a == std::numeric_limits<int64_t>::min() && b == -1) return s == "/" ? a : 0;
            return s == "/" ? a / b : a % b;
        }
        if (s == "<<" || s == ">>") {
            if (!eval) return 0;
            if (b < 0 || b > 63) fail(op.loc, "shift count {} out of range in preprocessor expression", b);
            return s == "<<" ? static_cast<int64_t>(ua << b) : a >> b;
        }
        if (s == "<") return a < b;
        if (s == ">") return a > b;
        if (s == "<=") return a <= b;
        if (s == ">=") return a >= b;
        if (s == "==") return a == b;
        if (s == "!=") return a != b;
        if (s == "&") return a & b;
        if (s == "^") return a ^ b;
        if (s == "|") return a | b;
        if (s == "&&") return a != 0 && b != 0;
        return a != 0 || b != 0;  // ||
    }

    int64_t unary(bool eval) {
        if (at_end()) fail(last_loc(), "expected a value at the end of the preprocessor expression");
        const Token& t = cur();
        if (t.kind == Tok::Punct) {
            const std::string& s = t.text;
            if (s == "(") {
                ++pos_;
                int64_t v = ternary(eval);  // which counts the depth
                expect(")", "to close '('");
                return v;
            }
            if (s == "+" || s == "-" || s == "!" || s == "~") {
                ++pos_;
                enter();
                int64_t v = unary(eval);
                --depth_;
                if (s == "-") return static_cast<int64_t>(0 - static_cast<uint64_t>(v));
                if (s == "!") return v == 0;
                if (s == "~") return ~v;
                return v;
            }
            fail(t.loc, "expected a value in preprocessor expression, found '{}'", s);
        }
        ++pos_;
        switch (t.kind) {
            case Tok::IntLit: return int_value(t);
            case Tok::Ident: return 0;  // an undefined name is 0, as in C
            case Tok::FloatLit:
                fail(t.loc, "floating-point literal '{}' in preprocessor expression", t.text);
            case Tok::StringLit: fail(t.loc, "string literal in preprocessor expression");
            default: fail(t.loc, "expected a value in preprocessor expression");
        }
    }

    int64_t int_value(const Token& t) {
        const std::string& s = t.text;
        bool hex = s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X');
        uint64_t v = 0;
        const char* b = s.data() + (hex ? 2 : 0);
        auto r = std::from_chars(b, s.data() + s.size(), v, hex ? 16 : 10);
        if (r.ec != std::errc() || v > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()))
            fail(t.loc, "integer literal '{}' is too large for a preprocessor expression", s);
        return static_cast<int64_t>(v);
    }

    const TokenList& toks_;
    SourceLoc directive_;
    Diagnostics& diag_;
    size_t pos_ = 0;
    int depth_ = 0;
};

}  // namespace

std::optional<int64_t> eval_pp_expression(const TokenList& tokens, SourceLoc directive,
                                          Diagnostics& diag) {
    try {
        return Evaluator(tokens, directive, diag).run();
    } catch (const ExprError&) {
        return std::nullopt;
    }
}

}  // namespace cl
