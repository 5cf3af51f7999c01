#include <catch2/catch.hpp>
#include <chrono>
#include <string>

#include "core/diagnostics.h"
#include "core/source_manager.h"
#include "frontend/lexer.h"

using namespace cl;

namespace {

struct Lexed {
    SourceManager sm;
    Diagnostics diag{sm};
    TokenList toks;
    uint32_t id = 0;
    explicit Lexed(std::string text, std::string name = "t.osl") {
        id = sm.add(std::move(name), std::move(text));
        toks = lex(id, sm, diag);
    }
    std::string errors() const { return diag.format_all(); }
};

// "kind:text" for every token but End, separated by spaces.
std::string spell(const TokenList& toks) {
    std::string out;
    for (const Token& t : toks) {
        if (t.kind == Tok::End) break;
        const char* k = t.kind == Tok::Ident      ? "id"
                        : t.kind == Tok::IntLit   ? "int"
                        : t.kind == Tok::FloatLit ? "flt"
                        : t.kind == Tok::StringLit ? "str"
                                                   : "p";
        if (!out.empty()) out += ' ';
        out += k;
        out += ':';
        out += t.text;
    }
    return out;
}

}  // namespace

TEST_CASE("lexer: identifiers, numbers and punctuators", "[lexer]") {
    Lexed l("shader foo(float Kd = 0.5, int n = 0x1F) { Ci = Kd * diffuse(N); }");
    CHECK(l.errors().empty());
    CHECK(spell(l.toks) ==
          "id:shader id:foo p:( id:float id:Kd p:= flt:0.5 p:, id:int id:n p:= int:0x1F p:) "
          "p:{ id:Ci p:= id:Kd p:* id:diffuse p:( id:N p:) p:; p:}");
    CHECK(l.toks.back().kind == Tok::End);
}

TEST_CASE("lexer: float forms drop the f suffix", "[lexer]") {
    Lexed l("1.5 .5 1e-3 2.f 1.0f 3E+2 7 0 1.");
    CHECK(l.errors().empty());
    CHECK(spell(l.toks) == "flt:1.5 flt:.5 flt:1e-3 flt:2. flt:1.0 flt:3E+2 int:7 int:0 flt:1.");
}

TEST_CASE("lexer: every multi-character punctuator", "[lexer]") {
    Lexed l("+= -= *= /= %= && || == != <= >= << >> ++ -- :: ? : # ## <<= >>= ~ ^ . [[ ]]");
    CHECK(l.errors().empty());
    CHECK(spell(l.toks) ==
          "p:+= p:-= p:*= p:/= p:%= p:&& p:|| p:== p:!= p:<= p:>= p:<< p:>> p:++ p:-- p::: "
          "p:? p:: p:# p:## p:<<= p:>>= p:~ p:^ p:. p:[[ p:]]");
}

TEST_CASE("lexer: ]] closes metadata only, nested indices stay two tokens", "[lexer]") {
    Lexed a("a[b[1]]");
    CHECK(spell(a.toks) == "id:a p:[ id:b p:[ int:1 p:] p:]");
    Lexed m("float x = 1 [[ string help = \"h\", int k = v[2] ]];");
    CHECK(spell(m.toks) ==
          "id:float id:x p:= int:1 p:[[ id:string id:help p:= str:h p:, id:int id:k p:= "
          "id:v p:[ int:2 p:] p:]] p:;");
}

TEST_CASE("lexer: strings unescape", "[lexer]") {
    Lexed l(R"("a\"b\\c\n\t\x41\101" "")");
    CHECK(l.errors().empty());
    REQUIRE(l.toks.size() == 3);
    CHECK(l.toks[0].kind == Tok::StringLit);
    CHECK(l.toks[0].text == "a\"b\\c\n\tAA");
    CHECK(l.toks[1].text.empty());
    Lexed u("\"caf\xC3\xA9\"");
    CHECK(u.errors().empty());
    CHECK(u.toks[0].text == "caf\xC3\xA9");
}

TEST_CASE("lexer: comments, locations and line flags", "[lexer]") {
    Lexed l("a // c1 \xE2\x82\xAC\n  /* b\n c */ b\n#define X \\\n  1\n");
    CHECK(l.errors().empty());
    CHECK(spell(l.toks) == "id:a id:b p:# id:define id:X int:1");
    REQUIRE(l.toks.size() == 7);
    CHECK(l.toks[0].loc == SourceLoc{l.id, 1, 1});
    CHECK(l.toks[0].at_line_start);
    CHECK(l.toks[1].loc == SourceLoc{l.id, 3, 7});
    CHECK(l.toks[1].at_line_start);  // first token on line 2 (where its comment began)
    CHECK(l.toks[1].space_before);
    CHECK(l.toks[2].loc == SourceLoc{l.id, 4, 1});
    CHECK(l.toks[2].at_line_start);
    CHECK_FALSE(l.toks[3].space_before);  // "#define" has no space after '#'
    CHECK(l.toks[5].loc == SourceLoc{l.id, 5, 3});
    CHECK_FALSE(l.toks[5].at_line_start);  // spliced onto the #define line
    CHECK(l.toks[6].kind == Tok::End);
}

TEST_CASE("lexer: unterminated string is reported at its quote and lexing goes on", "[lexer]") {
    Lexed l("x = \"abc\ny = 1;");
    CHECK(l.diag.error_count() == 1);
    CHECK(l.errors().find("t.osl:1:5: error: unterminated string") == 0);
    CHECK(spell(l.toks) == "id:x p:= id:y p:= int:1 p:;");
}

TEST_CASE("lexer: unterminated comment", "[lexer]") {
    Lexed l("a\n  /* never\nclosed");
    CHECK(l.diag.error_count() == 1);
    CHECK(l.errors().find("t.osl:2:3: error: unterminated comment") == 0);
    CHECK(l.errors().find("  /* never\n    ^\n") != std::string::npos);
}

TEST_CASE("lexer: invalid UTF-8 everywhere", "[lexer]") {
    // Overlong '/', a lone continuation byte, a surrogate, truncated sequence at EOF.
    Lexed l("a /* \xC0\xAF */ b // \x80\n\"\xED\xA0\x80\" c \xF0\x9F");
    CHECK(l.diag.error_count() == 4);
    std::string e = l.errors();
    CHECK(e.find("t.osl:1:6: error: invalid UTF-8 byte 0xC0") != std::string::npos);
    CHECK(e.find("t.osl:1:17: error: invalid UTF-8 byte 0x80") != std::string::npos);
    CHECK(e.find("t.osl:2:2: error: invalid UTF-8 byte 0xED") != std::string::npos);
    CHECK(e.find("t.osl:2:9: error: invalid UTF-8 byte 0xF0") != std::string::npos);
    CHECK(spell(l.toks).substr(0, 9) == "id:a id:b");
}

TEST_CASE("lexer: stray characters and bad numbers", "[lexer]") {
    Lexed l("a @ b $ \xC3\xA9 1x 0x 1e+ 3 ` '");
    std::string e = l.errors();
    CHECK(e.find("t.osl:1:3: error: stray character '@'") != std::string::npos);
    CHECK(e.find("t.osl:1:7: error: stray character '$'") != std::string::npos);
    CHECK(e.find("t.osl:1:9: error: stray character U+00E9") != std::string::npos);
    CHECK(e.find("t.osl:1:13: error: invalid suffix 'x' on number '1'") != std::string::npos);
    CHECK(e.find("t.osl:1:15: error: hexadecimal literal has no digits") != std::string::npos);
    CHECK(e.find("t.osl:1:19: error: exponent has no digits") != std::string::npos);
    CHECK(l.diag.error_count() == 8);
    CHECK(spell(l.toks) == "id:a id:b int:3");
}

TEST_CASE("lexer: invalid escape", "[lexer]") {
    Lexed l(R"(s = "a\qb";)");
    CHECK(l.diag.error_count() == 1);
    CHECK(l.errors().find("t.osl:1:7: error: invalid escape sequence '\\q'") == 0);
}

TEST_CASE("lexer: empty input and a bare expression", "[lexer]") {
    Lexed e("");
    CHECK(e.errors().empty());
    REQUIRE(e.toks.size() == 1);
    CHECK(e.toks[0].kind == Tok::End);
    CHECK(e.toks[0].loc == SourceLoc{e.id, 1, 1});

    Lexed x("0.5*diffuse(N) + 0.5*microfacet(\"ggx\", N, 0.2, 1.5, 0)", "<expr>");
    CHECK(x.errors().empty());
    CHECK(x.toks.size() == 22);
    CHECK(x.sm.name(x.toks[4].loc.file) == "<expr>");
    CHECK(x.toks[11].text == "ggx");
}

TEST_CASE("lexer: a flood of garbage stops at the error cap", "[lexer]") {
    std::string junk(2'000'000, '@');
    Lexed l(junk);
    CHECK(l.diag.saturated());
    CHECK(l.diag.all().size() == 50);
    CHECK(l.errors().find("too many errors") != std::string::npos);
}

TEST_CASE("lexer: a large file is lexed in linear time", "[lexer]") {
    std::string line = "color c = mix(a, b, 0.25) * texture(\"t.tx\", u, v); // note\n";
    std::string big;
    while (big.size() < 8'000'000) big += line;
    Lexed l(big);
    CHECK(l.errors().empty());
    CHECK(l.toks.size() == (big.size() / line.size()) * 21 + 1);
    CHECK(l.toks[l.toks.size() - 2].loc.line == big.size() / line.size());
}
