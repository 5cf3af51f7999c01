#include "frontend/lexer.h"

#include <fmt/format.h>

#include <string_view>

namespace cl {
namespace {

bool is_ident_start(unsigned char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}
bool is_digit(unsigned char c) { return c >= '0' && c <= '9'; }
bool is_ident_char(unsigned char c) { return is_ident_start(c) || is_digit(c); }
bool is_hex(unsigned char c) {
    return is_digit(c) || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
}

// Length of the well-formed UTF-8 sequence at p (RFC 3629: no overlongs, no surrogates,
// nothing above U+10FFFF), or 0 if it is malformed. *cp receives the code point.
size_t utf8_sequence(const unsigned char* p, const unsigned char* end, uint32_t* cp) {
    unsigned char c = p[0];
    size_t n;
    uint32_t v;
    if (c < 0x80) {
        *cp = c;
        return 1;
    } else if (c >= 0xC2 && c <= 0xDF) {
        n = 2, v = c & 0x1F;
    } else if (c >= 0xE0 && c <= 0xEF) {
        n = 3, v = c & 0x0F;
    } else if (c >= 0xF0 && c <= 0xF4) {
        n = 4, v = c & 0x07;
    } else {
        return 0;
    }
    if (static_cast<size_t>(end - p) < n) return 0;
    for (size_t i = 1; i < n; ++i) {
        if ((p[i] & 0xC0) != 0x80) return 0;
        v = (v << 6) | (p[i] & 0x3F);
    }
    if ((n == 3 && v < 0x800) || (n == 4 && (v < 0x10000 || v > 0x10FFFF)) ||
        (v >= 0xD800 && v <= 0xDFFF))
        return 0;
    *cp = v;
    return n;
}

// Length of a malformed sequence: its lead byte plus the continuation bytes that follow
// (at most 3), so that one bad character gives one error, not one per byte.
size_t malformed_length(const unsigned char* p, const unsigned char* end) {
    size_t n = 1;
    while (n < 4 && p + n < end && (p[n] & 0xC0) == 0x80) ++n;
    return n;
}

class Lexer {
public:
    Lexer(uint32_t file, std::string_view text, size_t max_errors)
        : file_(file),
          p_(reinterpret_cast<const unsigned char*>(text.data())),
          end_(p_ + text.size()),
          line_start_(p_),
          max_errors_(max_errors) {
        // Typical OSL averages well over 4 bytes per token; this avoids most regrowth.
        out_.tokens.reserve(text.size() / 5 + 16);
    }

    LexResult run() {
        while (out_.errors.size() < max_errors_) {
            skip_space_and_comments();
            if (p_ >= end_) break;
            lex_token();
        }
        Token end;
        end.kind = Tok::End;
        end.loc = here();
        end.at_line_start = at_line_start_;
        end.space_before = space_before_;
        out_.tokens.push_back(std::move(end));
        return std::move(out_);
    }

private:
    SourceLoc here() const { return loc_at(p_); }
    SourceLoc loc_at(const unsigned char* q) const {
        return {file_, line_, static_cast<uint32_t>(q - line_start_) + 1};
    }
    void newline(const unsigned char* after) {
        ++line_;
        line_start_ = after;
    }
    void error(SourceLoc loc, std::string msg, bool skippable = true) {
        out_.errors.push_back({loc, std::move(msg), out_.tokens.size(), skippable});
    }

    // Validates one non-ASCII sequence at p_ (inside a comment or string) and steps over
    // it; malformed bytes are reported and skipped one at a time.
    void step_non_ascii() {
        uint32_t cp;
        size_t n = utf8_sequence(p_, end_, &cp);
        if (n == 0) {
            error(here(), fmt::format("invalid UTF-8 byte 0x{:02X}", *p_), false);
            n = malformed_length(p_, end_);
        }
        p_ += n;
    }

    void skip_space_and_comments() {
        while (p_ < end_) {
            unsigned char c = *p_;
            if (c == '\n') {
                newline(++p_);
                at_line_start_ = true;
                space_before_ = true;
            } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
                ++p_;
                space_before_ = true;
            } else if (c == '\\' && splice_length() > 0) {
                p_ += splice_length();
                newline(p_);
                space_before_ = true;
            } else if (c == '/' && p_ + 1 < end_ && p_[1] == '/') {
                skip_line_comment();
                space_before_ = true;
            } else if (c == '/' && p_ + 1 < end_ && p_[1] == '*') {
                skip_block_comment();
                space_before_ = true;
            } else {
                return;
            }
        }
    }

    // Length of "\\\n" or "\\\r\n" at p_ (with trailing blanks tolerated before the
    // newline, as compilers do), else 0.
    size_t splice_length() const {
        const unsigned char* q = p_ + 1;
        while (q < end_ && (*q == ' ' || *q == '\t' || *q == '\r')) ++q;
        return q < end_ && *q == '\n' ? static_cast<size_t>(q + 1 - p_) : 0;
    }

    void skip_line_comment() {
        p_ += 2;
        while (p_ < end_ && *p_ != '\n') {
            if (*p_ < 0x80)
                ++p_;
            else
                step_non_ascii();
        }
    }

    void skip_block_comment() {
        SourceLoc start = here();
        p_ += 2;
        while (p_ < end_) {
            unsigned char c = *p_;
            if (c == '*' && p_ + 1 < end_ && p_[1] == '/') {
                p_ += 2;
                return;
            }
            if (c == '\n')
                newline(++p_);
            else if (c < 0x80)
                ++p_;
            else
                step_non_ascii();
        }
        error(start, "unterminated comment: '/*' has no matching '*/'", false);
    }

    Token& push(Tok kind, const unsigned char* start, std::string text) {
        Token t;
        t.kind = kind;
        t.text = std::move(text);
        t.loc = loc_at(start);
        t.at_line_start = at_line_start_;
        t.space_before = space_before_;
        at_line_start_ = false;
        space_before_ = false;
        out_.tokens.push_back(std::move(t));
        return out_.tokens.back();
    }
    static std::string span(const unsigned char* a, const unsigned char* b) {
        return std::string(reinterpret_cast<const char*>(a), static_cast<size_t>(b - a));
    }

    void lex_token() {
        unsigned char c = *p_;
        if (is_ident_start(c)) {
            const unsigned char* s = p_;
            while (p_ < end_ && is_ident_char(*p_)) ++p_;
            push(Tok::Ident, s, span(s, p_));
        } else if (is_digit(c) || (c == '.' && p_ + 1 < end_ && is_digit(p_[1]))) {
            lex_number();
        } else if (c == '"') {
            lex_string();
        } else if (c < 0x80 && lex_punct()) {
            // done
        } else {
            lex_stray();
        }
    }

    void lex_number() {
        const unsigned char* s = p_;
        bool is_float = false;
        if (*p_ == '0' && p_ + 1 < end_ && (p_[1] == 'x' || p_[1] == 'X')) {
            p_ += 2;
            const unsigned char* digits = p_;
            while (p_ < end_ && is_hex(*p_)) ++p_;
            if (p_ == digits) {
                error(loc_at(s), "hexadecimal literal has no digits after '0x'");
                skip_ident_tail();
                return;
            }
        } else {
            while (p_ < end_ && is_digit(*p_)) ++p_;
            if (p_ < end_ && *p_ == '.') {
                is_float = true;
                ++p_;
                while (p_ < end_ && is_digit(*p_)) ++p_;
            }
            if (p_ < end_ && (*p_ == 'e' || *p_ == 'E')) {
                const unsigned char* q = p_ + 1;
                if (q < end_ && (*q == '+' || *q == '-')) ++q;
                if (q < end_ && is_digit(*q)) {
                    while (q < end_ && is_digit(*q)) ++q;
                    p_ = q;
                    is_float = true;
                } else {
                    error(loc_at(p_), "exponent has no digits");
                    p_ = q;
                    skip_ident_tail();
                    return;
                }
            }
        }
        const unsigned char* e = p_;
        if (is_float && p_ < end_ && (*p_ == 'f' || *p_ == 'F')) ++p_;
        if (p_ < end_ && is_ident_char(*p_)) {
            const unsigned char* bad = p_;
            skip_ident_tail();
            error(loc_at(bad), fmt::format("invalid suffix '{}' on number '{}'", span(bad, p_),
                                           span(s, bad)));
            return;
        }
        push(is_float ? Tok::FloatLit : Tok::IntLit, s, span(s, e));
    }
    void skip_ident_tail() {
        while (p_ < end_ && is_ident_char(*p_)) ++p_;
    }

    void lex_string() {
        const unsigned char* s = p_;
        SourceLoc start = here();
        ++p_;
        std::string text;
        while (true) {
            if (p_ >= end_ || *p_ == '\n') {
                error(start, "unterminated string: missing closing '\"' before end of line");
                return;
            }
            unsigned char c = *p_;
            if (c == '"') {
                ++p_;
                break;
            }
            if (c == '\\') {
                lex_escape(text);
                continue;
            }
            if (c < 0x80) {
                text += static_cast<char>(c);
                ++p_;
            } else {
                const unsigned char* q = p_;
                step_non_ascii();
                text.append(reinterpret_cast<const char*>(q), static_cast<size_t>(p_ - q));
            }
        }
        push(Tok::StringLit, s, std::move(text));
    }

    void lex_escape(std::string& text) {
        SourceLoc at = here();
        if (p_ + 1 >= end_ || p_[1] == '\n') {  // backslash-newline continues the string
            if (p_ + 1 < end_) {
                p_ += 2;
                newline(p_);
            } else {
                ++p_;
            }
            return;
        }
        unsigned char e = p_[1];
        p_ += 2;
        switch (e) {
            case 'n': text += '\n'; return;
            case 't': text += '\t'; return;
            case 'r': text += '\r'; return;
            case 'a': text += '\a'; return;
            case 'b': text += '\b'; return;
            case 'f': text += '\f'; return;
            case 'v': text += '\v'; return;
            case '\\': text += '\\'; return;
            case '"': text += '"'; return;
            case '\'': text += '\''; return;
            case '?': text += '?'; return;
            case 'x': {
                unsigned v = 0;
                int n = 0;
                while (n < 2 && p_ < end_ && is_hex(*p_)) {
                    v = v * 16 + (is_digit(*p_) ? *p_ - '0' : (*p_ | 0x20) - 'a' + 10);
                    ++p_, ++n;
                }
                if (n == 0) error(at, "'\\x' escape has no hexadecimal digits");
                text += static_cast<char>(v);
                return;
            }
            default:
                if (e >= '0' && e <= '7') {
                    unsigned v = e - '0';
                    for (int n = 1; n < 3 && p_ < end_ && *p_ >= '0' && *p_ <= '7'; ++n, ++p_)
                        v = v * 8 + (*p_ - '0');
                    text += static_cast<char>(v & 0xFF);
                    return;
                }
                if (e >= 0x80) {  // let the string loop validate the UTF-8 sequence
                    --p_;
                    error(at, "invalid escape: '\\' followed by a non-ASCII character");
                    return;
                }
                error(at, fmt::format("invalid escape sequence '\\{}' in string",
                                      static_cast<char>(e)));
                text += static_cast<char>(e);
        }
    }

    // Longest-match punctuators, dispatched on the first character (no string compares:
    // this is the hot path on large inputs).
    bool lex_punct() {
        const unsigned char* s = p_;
        unsigned char c = *p_;
        unsigned char n1 = p_ + 1 < end_ ? p_[1] : 0;
        unsigned char n2 = p_ + 2 < end_ ? p_[2] : 0;
        size_t len = 1;
        switch (c) {
            case '(': case ')': case '{': case '}': case ',': case ';': case '.': case '~':
            case '?':
                break;
            case '+': case '-':
                len = (n1 == '=' || n1 == c) ? 2 : 1;
                break;
            case '*': case '/': case '%': case '=': case '!': case '^':
                len = n1 == '=' ? 2 : 1;
                break;
            case '&': case '|':
                len = (n1 == '=' || n1 == c) ? 2 : 1;
                break;
            case '<': case '>':
                if (n1 == c) len = n2 == '=' ? 3 : 2;
                else if (n1 == '=') len = 2;
                break;
            case ':': case '#':
                len = n1 == c ? 2 : 1;
                break;
            case '[':
                len = n1 == '[' ? 2 : 1;
                brackets_.push_back(static_cast<uint8_t>(len));
                break;
            case ']':
                // `]]` closes metadata only when `[[` is the innermost open bracket.
                if (n1 == ']' && !brackets_.empty() && brackets_.back() == 2) len = 2;
                if (!brackets_.empty()) brackets_.pop_back();
                break;
            default:
                return false;
        }
        p_ += len;
        push(Tok::Punct, s, span(s, p_));
        return true;
    }

    void lex_stray() {
        SourceLoc at = here();
        uint32_t cp;
        size_t n = utf8_sequence(p_, end_, &cp);
        if (n == 0) {
            error(at, fmt::format("invalid UTF-8 byte 0x{:02X}", *p_), false);
            p_ += malformed_length(p_, end_);
        } else if (cp < 0x80) {
            if (cp >= 0x20 && cp < 0x7F)
                error(at, fmt::format("stray character '{}' in program", static_cast<char>(cp)));
            else
                error(at, fmt::format("stray control character 0x{:02X} in program", cp));
            ++p_;
        } else {
            error(at, fmt::format("stray character U+{:04X} ('{}') in program", cp,
                                  span(p_, p_ + n)));
            p_ += n;
        }
        space_before_ = true;  // the dropped character separated its neighbours
    }

    uint32_t file_;
    const unsigned char* p_;
    const unsigned char* end_;
    const unsigned char* line_start_;
    uint32_t line_ = 1;
    bool at_line_start_ = true;
    bool space_before_ = false;
    size_t max_errors_;
    std::vector<uint8_t> brackets_;  // 1 for '[', 2 for '[['
    LexResult out_;
};

constexpr size_t kMaxLexErrors = 1000;

}  // namespace

LexResult lex_deferred(uint32_t file_id, const SourceManager& sm, size_t max_errors) {
    return Lexer(file_id, sm.text(file_id), max_errors).run();
}

LexResult lex_text(uint32_t file_id, std::string_view text, size_t max_errors) {
    return Lexer(file_id, text, max_errors).run();
}

TokenList lex(uint32_t file_id, const SourceManager& sm, Diagnostics& diag) {
    // The lexer stops at a generous cap of its own; Diagnostics counts them all and
    // decides how many are shown.
    LexResult r = lex_deferred(file_id, sm, kMaxLexErrors);
    for (LexError& e : r.errors) diag.error(e.loc, "{}", e.message);
    return std::move(r.tokens);
}

}  // namespace cl
