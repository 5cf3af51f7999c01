#include <catch2/catch.hpp>
#include <string>

#include "core/diagnostics.h"
#include "core/source_manager.h"
#include "frontend/preprocessor.h"
#include "diag_checks.h"
#include "pp_test_util.h"

using namespace cl;
using cl::test::check_reported;
using cl::test::ScratchDir;
using cl::test::spell;

namespace {

// Preprocesses `main` (written to main.osl in a scratch folder with any other files).
struct Pp {
    ScratchDir dir;
    SourceManager sm;
    Diagnostics diag{sm};
    PreprocessOptions opt;
    TokenList toks;
    uint32_t id = 0;

    Pp& file(const std::string& rel, const std::string& text) {
        dir.write(rel, text);
        return *this;
    }
    Pp& run(const std::string& main, const std::string& rel = "main.osl") {
        std::string path = dir.write(rel, main);
        id = *sm.load(path);
        toks = preprocess(id, sm, diag, opt);
        return *this;
    }
    std::string out() const { return spell(toks); }
    std::string errors() const { return diag.format_all(); }
    bool has(const std::string& s) const { return errors().find(s) != std::string::npos; }
    // The first token spelled `text`.
    const Token& tok(const std::string& text) const {
        for (const Token& t : toks)
            if (t.text == text) return t;
        FAIL("no token " << text);
        return toks.back();
    }
};

}  // namespace

TEST_CASE("pp: plain text passes through and ends with End", "[pp]") {
    Pp p;
    p.run("shader s() { Ci = diffuse(N); }\n");
    CHECK(p.errors().empty());
    CHECK(p.out() == "shader s ( ) { Ci = diffuse ( N ) ; }");
    CHECK(p.toks.back().kind == Tok::End);
    CHECK(p.toks.back().loc.file == p.id);
}

TEST_CASE("pp: object-like macros, nesting and the no-recursion rule", "[pp]") {
    Pp p;
    p.run(
        "#define BSDF closure color\n"
        "#define TWO (ONE + ONE)\n"
        "#define ONE 1\n"
        "#define SELF SELF + 1\n"
        "#define A B\n#define B A\n"
        "BSDF x = TWO; SELF; A; B;\n"
        "#undef ONE\n"
        "TWO\n");
    CHECK(p.errors().empty());
    CHECK(p.out() ==
          "closure color x = ( 1 + 1 ) ; SELF + 1 ; A ; B ; ( ONE + ONE )");
}

TEST_CASE("pp: function-like macros", "[pp]") {
    Pp p;
    p.run(
        "#define SQ(x) ((x)*(x))\n"
        "#define ADD(a, b) a + b\n"
        "#define NOARGS() 42\n"
        "#define F(x) x + 1\n"
        "SQ(a+b) ADD(f(1,2), (c, d)) NOARGS() SQ (2)\n"
        "F(F(1)) SQ ;\n"
        "ADD(\n  1,\n  2)\n");
    CHECK(p.errors().empty());
    CHECK(p.out() ==
          "( ( a + b ) * ( a + b ) ) f ( 1 , 2 ) + ( c , d ) 42 ( ( 2 ) * ( 2 ) ) "
          "1 + 1 + 1 SQ ; 1 + 2");
}

TEST_CASE("pp: a macro expanding to the name of a function-like macro", "[pp]") {
    Pp p;
    p.run("#define G(x) [x]\n#define H G\n#define CALL(m, v) m(v)\nH(1) CALL(G, 2) CALL(H, 3)\n");
    CHECK(p.errors().empty());
    CHECK(p.out() == "[ 1 ] [ 2 ] [ 3 ]");
}

TEST_CASE("pp: # stringizing and ## pasting", "[pp]") {
    Pp p;
    p.run(
        "#define STR(x) #x\n"
        "#define CAT(a, b) a ## b\n"
        "#define CAT3(a, b, c) a ## b ## c\n"
        "#define TEXTURE_PARAMS(MAPNAME) \\\n"
        "    string Texture_ ## MAPNAME ## _Name = \"\" \\\n"
        "        [[ string page = #MAPNAME \".Texture\" ]]\n"
        "STR(a  +   \"q\\\"\" b) CAT(x, 1) CAT(+, =) CAT3(a, , c) CAT(, y) CAT(z, ) CAT(1, .5)\n"
        "TEXTURE_PARAMS(Diffuse)\n");
    CHECK(p.errors().empty());
    CHECK(p.out() ==
          "\"a + \"q\\\"\" b\" x1 += ac y z 1.5 "
          "string Texture_Diffuse_Name = \"\" [[ string page = \"Diffuse\" \".Texture\" ]]");
    CHECK(p.tok("x1").kind == Tok::Ident);
    CHECK(p.tok("+=").kind == Tok::Punct);
    CHECK(p.tok("1.5").kind == Tok::FloatLit);
    CHECK(p.toks[0].kind == Tok::StringLit);
}

TEST_CASE("pp: pasting that does not give one token is an error", "[pp]") {
    Pp p;
    p.run("#define CAT(a, b) a ## b\nCAT(+, -)\n");
    CHECK(p.has("main.osl:2:1: error: pasting '+' and '-' does not give a valid token"));
    CHECK(p.out() == "+ -");
}

TEST_CASE("pp: macro argument errors", "[pp]") {
    Pp p;
    p.run("#define F(a, b) a\nF(1)\nF(1, 2, 3)\n#define G() 0\nG(1)\nF(1,\n");
    check_reported(p.diag,
                   {"main.osl:2:1: error: macro 'F' takes 2 arguments, but 1 was given",
                    "main.osl:3:1: error: macro 'F' takes 2 arguments, but 3 were given",
                    "main.osl:5:1: error: macro 'G' takes 0 arguments, but 1 was given",
                    "main.osl:6:1: error: unterminated argument list invoking macro 'F'"});
}

TEST_CASE("pp: #define errors", "[pp]") {
    Pp p;
    p.run(
        "#define\n#define 3 x\n#define F(a, a) a\n#define G(a b) a\n#define H(x) #y\n"
        "#define K ## x\n#define defined 1\n#define V(...) 1\n");
    check_reported(p.diag,
                   {"main.osl:1:2: error: macro name missing after #define",
                    "main.osl:2:9: error: macro name must be an identifier, found '3'",
                    "main.osl:3:14: error: duplicate parameter 'a' in macro 'F'",
                    "main.osl:4:13: error: expected ',' or ')' in the parameter list of macro 'G'",
                    "main.osl:5:14: error: '#' is not followed by a parameter of macro 'H'",
                    "main.osl:6:11: error: '##' cannot be at either end of a macro body",
                    "main.osl:7:9: error: 'defined' cannot be used as a macro name",
                    "main.osl:8:11: error: variadic macros are not supported ('V')"}, 8);
}

TEST_CASE("pp: redefinition warns only when the body differs", "[pp]") {
    Pp p;
    p.run("#define X 1\n#define X 1\n#define X 2\nX\n");
    check_reported(p.diag,
                   {"main.osl:3:9: warning: macro 'X' redefined",
                    "main.osl:1:9: note: the previous definition of 'X' is here"}, 0);
    CHECK(p.diag.all().size() == 2);
    CHECK(p.out() == "2");
}

TEST_CASE("pp: #if with full constant expressions", "[pp]") {
    Pp p;
    p.run(
        "#define TEN 10\n"
        "#if (TEN * 2 + 1) % 7 == 0 && -1 < 0 && (1 << 4) == 0x10 && ~0 == -1 && !0\n ok1\n#endif\n"
        "#if 1 ? 0 : 1\n bad1\n#else\n ok2\n#endif\n"
        "#if UNDEFINED_NAME\n bad2\n#elif defined(TEN) && defined TEN && !defined(NOPE)\n ok3\n"
        "#elif 1\n bad3\n#else\n bad4\n#endif\n"
        "#if 0 && (1 / 0)\n bad5\n#elif 1 || 1 % 0\n ok4\n#endif\n"
        "#if 0\n #if 1\n bad6\n #else\n bad7\n #endif\n#elif 0\n bad8\n#else\n ok5\n#endif\n"
        "#if (5 > 3) != (3 >= 5) && 7 / 2 == 3 && (8 >> 1 | 1) == 5 && (6 & 3 ^ 1) == 3\n ok6\n#endif\n");
    CHECK(p.errors().empty());
    CHECK(p.out() == "ok1 ok2 ok3 ok4 ok5 ok6");
}

TEST_CASE("pp: #ifdef and #ifndef", "[pp]") {
    Pp p;
    p.run("#define A\n#ifdef A\n a\n#endif\n#ifdef B\n b\n#endif\n#ifndef B\n nb\n#else\n x\n#endif\n");
    CHECK(p.errors().empty());
    CHECK(p.out() == "a nb");
}

TEST_CASE("pp: #if expression errors", "[pp]") {
    Pp p;
    p.run(
        "#if 1 / 0\n#endif\n#if (1\n#endif\n#if\n#endif\n#if 1.5\n#endif\n#if defined(\n#endif\n"
        "#if 1 +\n#endif\n#if 2 3\n#endif\n");
    check_reported(p.diag,
                   {"main.osl:1:7: error: division by zero in preprocessor expression",
                    "main.osl:3:6: error: expected ')' to close '('",
                    "main.osl:5:2: error: #if with no expression",
                    "main.osl:7:5: error: floating-point literal '1.5'",
                    "main.osl:9:5: error: expected a macro name after 'defined'",
                    "main.osl:11:7: error: expected a value at the end",
                    "main.osl:13:7: error: unexpected '3' in preprocessor expression"}, 7);
}

TEST_CASE("pp: conditional structure errors", "[pp]") {
    Pp p;
    p.run("#else\n#endif\n#if 1\n#else\n#elif 1\n#endif\n#ifdef\n#endif\n#if 1\n a\n");
    check_reported(p.diag,
                   {"main.osl:1:2: error: '#else' without a matching '#if'",
                    "main.osl:2:2: error: '#endif' without a matching '#if'",
                    "main.osl:5:2: error: '#elif' after '#else'",
                    "main.osl:7:2: error: macro name missing after #ifdef",
                    "main.osl:9:2: error: unterminated '#if': no matching '#endif'"});
    CHECK(p.out() == "a");
}

TEST_CASE("pp: #error, #warning, #pragma and unknown directives", "[pp]") {
    Pp p;
    p.run(
        "#pragma osl whatever\n#if 0\n#error not this one\n#bogus\n#endif\n"
        "#error   this shader needs OSL 2  \n#warning careful\n#bogus x\n# \n#line 7\nend\n");
    check_reported(p.diag,
                   {"main.osl:6:2: error: #error this shader needs OSL 2\n",
                    "main.osl:7:2: warning: #warning careful\n",
                    "main.osl:8:2: error: unknown preprocessor directive '#bogus'"}, 2);
    CHECK(p.out() == "end");
}

TEST_CASE("pp: predefined OSL version macros and -D defines", "[pp]") {
    Pp p;
    p.opt.osl_version_major = 1;
    p.opt.osl_version_minor = 13;
    p.opt.defines = {{"FOO", "3 + 4"}, {"BAR", ""}};
    p.run(
        "OSL_VERSION_MAJOR OSL_VERSION_MINOR OSL_VERSION FOO BAR\n"
        "#if (OSL_VERSION_MAJOR == 1 && OSL_VERSION_MINOR >= 14) || (OSL_VERSION_MAJOR > 1)\n"
        " new\n#else\n old\n#endif\n");
    CHECK(p.errors().empty());
    CHECK(p.out() == "1 13 11300 3 + 4 1 old");
    Pp q;
    q.run("#if OSL_VERSION >= 11400\n new\n#endif\n");
    CHECK(q.out() == "new");
}

TEST_CASE("pp: include search order: includer's folder, then -I in order", "[pp]") {
    Pp p;
    p.file("a/inc.h", "from_a\n")
        .file("b/inc.h", "from_b\n")
        .file("b/only_b.h", "only_b\n")
        .file("c/only_b.h", "only_c\n")
        .file("src/inc.h", "from_src\n")
        .file("src/sub/nested.h", "#include \"inc.h\"\n")  // nested.h's folder has none
        .file("a/sys.h", "sys_a\n");
    p.opt.include_dirs = {p.dir.path("a"), p.dir.path("b"), p.dir.path("c")};
    p.run("#include \"inc.h\"\n#include \"only_b.h\"\n#include <sys.h>\n#include \"sub/nested.h\"\n",
          "src/main.osl");
    CHECK(p.errors().empty());
    CHECK(p.out() == "from_src only_b sys_a from_a");
}

TEST_CASE("pp: stdosl.h is known and never read", "[pp]") {
    Pp p;
    p.file("stdosl.h", "garbage @@@\n");
    p.opt.include_dirs = {p.dir.path()};
    p.run("#include \"stdosl.h\"\n#include <stdosl.h>\nx\n");
    CHECK(p.errors().empty());
    CHECK(p.out() == "x");
    CHECK(p.sm.file_count() == 2);  // main.osl and <built-in>
}

TEST_CASE("pp: a missing include names the file and the folders searched", "[pp]") {
    Pp p;
    p.opt.include_dirs = {"/nonexistent/inc"};
    p.run("a\n#include \"appleseed/math/as_math_helpers.h\"\nb\n");
    std::string want = p.sm.name(p.id) +
                       ":2:10: error: cannot find include file 'appleseed/math/as_math_helpers.h' "
                       "(searched: " + p.dir.path() + ", /nonexistent/inc)\n";
    INFO(p.errors());
    CHECK(p.errors().find(want) == 0);
    CHECK(p.out() == "a b");
    Pp q;
    q.run("#include\n#include foo\n#include <unclosed\n");
    CHECK(q.has(":1:2: error: expected \"FILE\" or <FILE> after #include"));
    CHECK(q.has(":2:10: error: expected \"FILE\" or <FILE> after #include, found 'foo'"));
    CHECK(q.has(":3:10: error: expected '>' to close the #include file name"));
}

TEST_CASE("pp: include guards and #pragma once read a file once", "[pp]") {
    Pp p;
    p.file("g.h", "// guard\n#ifndef G_H\n#define G_H\nguarded\n#endif\n")
        .file("o.h", "#pragma once\nonce\n")
        .file("plain.h", "plain\n");
    p.run(
        "#include \"g.h\"\n#include \"g.h\"\n#include \"o.h\"\n#include \"o.h\"\n"
        "#include \"plain.h\"\n#include \"plain.h\"\n");
    CHECK(p.errors().empty());
    CHECK(p.out() == "guarded once plain plain");
    CHECK(p.sm.file_count() == 5);  // main, <built-in>, g.h, o.h, plain.h: each loaded once
}

TEST_CASE("pp: include depth limit catches a cycle", "[pp]") {
    Pp p;
    p.file("self.h", "x\n#include \"self.h\"\n");
    p.run("#include \"self.h\"\n");
    CHECK(p.diag.error_count() == 1);
    CHECK(p.has("self.h:2:10: error: #include nested more than 200 levels deep, including "
                "'self.h' (an include cycle?)"));
}

TEST_CASE("pp: locations through includes and macros", "[pp]") {
    Pp p;
    p.file("h.h", "\n  hdr_tok\n#define MAC(v) (body v)\n");
    p.run("#include \"h.h\"\nfirst\n   MAC(arg)\n");
    CHECK(p.errors().empty());
    CHECK(p.out() == "hdr_tok first ( body arg )");
    const Token& h = p.tok("hdr_tok");
    CHECK(p.sm.name(h.loc.file) == p.dir.path("h.h"));
    CHECK(h.loc.line == 2);
    CHECK(h.loc.col == 3);
    CHECK_FALSE(h.expanded_from.valid());
    const Token& body = p.tok("body");
    CHECK(body.loc == SourceLoc{p.id, 3, 4});  // the invocation
    CHECK(p.sm.name(body.expanded_from.file) == p.dir.path("h.h"));
    CHECK(body.expanded_from.line == 3);
    CHECK(body.expanded_from.col == 17);
    const Token& arg = p.tok("arg");
    CHECK(arg.loc == SourceLoc{p.id, 3, 8});  // arguments keep their own place
    CHECK_FALSE(arg.expanded_from.valid());
}

TEST_CASE("pp: nested macro tokens point at the outermost invocation", "[pp]") {
    Pp p;
    p.run("#define IN inner\n#define OUT [IN]\n\n  OUT\n");
    const Token& t = p.tok("inner");
    CHECK(t.loc == SourceLoc{p.id, 4, 3});
    CHECK(t.expanded_from == SourceLoc{p.id, 1, 12});
}

TEST_CASE("pp: diagnostics in a header point at the header", "[pp]") {
    Pp p;
    p.file("bad.h", "ok\n  \"unterminated\n");
    p.run("#include \"bad.h\"\n");
    CHECK(p.errors().find(p.dir.path("bad.h") + ":2:3: error: unterminated string") == 0);
}

TEST_CASE("pp: lexing errors in skipped regions", "[pp]") {
    Pp p;
    p.run("#if 0\n don't @ $\n bad \xFF byte\n#endif\nlive @\n");
    // The apostrophe and the stray characters are skipped; invalid UTF-8 is not.
    check_reported(p.diag,
                   {"main.osl:3:6: error: invalid UTF-8 byte 0xFF",
                    "main.osl:5:6: error: stray character '@'"}, 2);
    CHECK(p.out() == "live");
}

TEST_CASE("pp: a runaway macro is stopped", "[pp]") {
    Pp p;
    p.opt.max_expansion_tokens = 100'000;
    // Each level doubles the output: 2^30 tokens would never fit in memory.
    std::string src = "#define L0 x\n";
    for (int i = 1; i <= 30; ++i)
        src += "#define L" + std::to_string(i) + " L" + std::to_string(i - 1) + " L" +
               std::to_string(i - 1) + "\n";
    src += "L30\n";
    p.run(src);
    CHECK(p.has("main.osl:32:1: error: macro expansion produced more than"));
}

TEST_CASE("pp: deep nesting is an error or fine, never a stack overflow", "[pp]") {
    Pp p;
    std::string src = "#if " + std::string(100000, '(') + "1" + std::string(100000, ')') + "\nx\n#endif\n";
    for (int i = 0; i < 100000; ++i) src += "#if 1\n";
    src += "deep\n";
    for (int i = 0; i < 100000; ++i) src += "#endif\n";
    p.run(src);
    INFO(p.errors().substr(0, 200));
    CHECK(p.has("main.osl:1:261: error: preprocessor expression nested too deeply (limit 256)"));
    CHECK(p.diag.error_count() == 1);
    CHECK(p.out() == "deep");
}

TEST_CASE("pp: an empty file gives just End", "[pp]") {
    Pp p;
    p.run("");
    CHECK(p.errors().empty());
    REQUIRE(p.toks.size() == 1);
    CHECK(p.toks[0].kind == Tok::End);
    CHECK(p.toks[0].loc == SourceLoc{p.id, 1, 1});
}
