// Every bad-input case of issue 2, each with its exact location and message.
#include <catch2/catch.hpp>
#include <chrono>
#include <string>

#include "diag_checks.h"
#include "fe_test_util.h"

using namespace cl;
using cl::fetest::check_error;
using cl::fetest::lower_expr;
using cl::test::check_first_error;
using cl::fetest::lower_source;

TEST_CASE("unknown closure or function", "[errors]") {
    auto r = lower_expr("0.5 * diffuze(N)");
    CHECK_FALSE(r.m);
    CHECK(r.file_of_error() == "<expr>");
    CHECK(r.error() == "1:7: unknown function or closure 'diffuze'");
}

TEST_CASE("unknown variable", "[errors]") {
    auto r = lower_source("shader s() {\n    Ci = Kd * diffuse(N);\n}\n");
    CHECK_FALSE(r.m);
    CHECK(r.file_of_error() == "test.osl");
    CHECK(r.error() == "2:10: unknown variable 'Kd'");
}

TEST_CASE("wrong closure argument count", "[errors]") {
    auto r = lower_expr("diffuse(N, N)");
    check_error(r,
                "1:1: wrong arguments for closure 'diffuse': 2 given, expected diffuse(normal N) "
                "(then optional \"keyword\", value pairs)");
}

TEST_CASE("wrong closure argument type", "[errors]") {
    auto r = lower_expr(R"(oren_nayar_diffuse_bsdf(N, "red", 0.5))");
    check_error(r,
                "1:28: cannot convert string to color in argument 2 ('albedo') of closure 'oren_nayar_diffuse_bsdf'");
}

TEST_CASE("wrong built-in argument count", "[errors]") {
    auto r = lower_expr("clamp(u, 0) * diffuse(N)");
    check_error(r, "1:1: 'clamp' takes 3 arguments, got 2");
}

TEST_CASE("closure * closure", "[errors]") {
    auto r = lower_expr("diffuse(N) * emission()");
    check_error(r, "1:12: cannot multiply two closures (closure * closure); scale a closure by a float or a color");
}

TEST_CASE("closure - closure", "[errors]") {
    auto r = lower_expr("diffuse(N) - emission()");
    check_error(r, "1:12: cannot subtract closures (closure - closure); closures can only be added and scaled");
}

TEST_CASE("closure in a float context", "[errors]") {
    auto r = lower_source("shader s() {\n    float f = diffuse(N);\n    Ci = f * emission();\n}\n");
    check_error(r, "2:15: closure used where a float is expected in an initialiser");
}

TEST_CASE("a non-closure expression", "[errors]") {
    auto r = lower_expr("1 + 2");
    check_error(r,
                "1:3: cannot use a int as a closure in the closure expression (only the constant 0, the null closure, "
                "converts)");
}

TEST_CASE("every error in the file is reported", "[errors]") {
    auto r = lower_source("shader s() {\n    float a = nope1;\n    float b = nope2;\n    Ci = a * b * diffuse(N);\n}\n");
    CHECK_FALSE(r.m);
    int errors = 0;
    for (const Diagnostic& d : r.diag->all()) errors += d.severity == Severity::Error;
    CHECK(errors == 2);  // the poisoned a and b do not add follow-up errors
}

TEST_CASE("syntax error with what was expected", "[errors]") {
    auto r = lower_source("shader s() {\n    Ci = diffuse(N)\n}\n");
    check_error(r, "3:1: expected ';' after expression, found '}'");
}

TEST_CASE("unterminated string", "[errors]") {
    auto r = lower_source("shader s(string t = \"abc) {\n}\n");
    CHECK_FALSE(r.m);
    check_first_error(*r.diag, 1, 21, "unterminated string");
}

TEST_CASE("unterminated comment", "[errors]") {
    auto r = lower_source("shader s() {\n  /* never closed\n  Ci = diffuse(N);\n}\n");
    CHECK_FALSE(r.m);
    check_first_error(*r.diag, 2, 3, "unterminated comment");
}

TEST_CASE("invalid UTF-8", "[errors]") {
    auto r = lower_source("shader s() {\n  Ci = diffuse(N); // caf\xC3\x28\n}\n");
    CHECK_FALSE(r.m);
    check_first_error(*r.diag, 2, 26, "UTF-8");
}

TEST_CASE("nesting 100,000 deep gives a depth error, not a stack overflow", "[errors]") {
    std::string deep = std::string(100000, '(') + "diffuse(N)" + std::string(100000, ')');
    auto r = lower_expr(deep);
    check_error(r, "1:501: nesting too deep: more than 1000 levels of parentheses, blocks or operators");

    // A long flat chain is not nesting: it lowers (iteratively), and 100,001 equal
    // lobes merge into one.
    std::string chain = "diffuse(N)";
    for (int i = 0; i < 100000; ++i) chain += " + diffuse(N)";
    auto c = lower_expr(chain);
    INFO(c.diag->format_all());
    REQUIRE(c.m);
    auto [w, base] = c.m->split_scale(c.m->root);
    REQUIRE(w != kNoTerm);
    float wv[3];
    REQUIRE(c.m->const_value(w, wv));
    CHECK(wv[0] == 100001.0f);
    CHECK(c.m->term(base).op == Op::Closure);

    // Parenthesised, the same chain is real nesting.
    std::string nested = "diffuse(N)";
    for (int i = 0; i < 2000; ++i) nested = "(" + nested + " + diffuse(N))";
    auto n = lower_expr(nested);
    check_error(n, "1:501: nesting too deep: more than 1000 levels of parentheses, blocks or operators");

    std::string blocks = "shader s() " + std::string(100000, '{') + std::string(100000, '}');
    auto b = lower_source(blocks);
    check_error(b, "1:512: nesting too deep: more than 1000 levels of parentheses, blocks or operators");
}

TEST_CASE("a 50 MB file is handled in bounded time and errors", "[errors]") {
    // 50 MB of statements at file scope: one error per statement, capped.
    std::string text;
    text.reserve(50u << 20);
    const std::string line = "x = 1; // " + std::string(200, 'f') + "\n";
    while (text.size() < (50u << 20)) text += line;
    auto t0 = std::chrono::steady_clock::now();
    auto r = lower_source(text);
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    check_error(r, "1:1: expected a shader, function or struct declaration, found 'x'");
    CHECK(r.diag->saturated());
    CHECK(seconds < 20.0);

    // And 50 MB of comment around a valid shader lowers.
    std::string big = "// " + std::string(50u << 20, 'c') + "\nshader s() { Ci = diffuse(N); }\n";
    auto ok = lower_source(big);
    INFO(ok.diag->format_all());
    CHECK(ok.m);
}

TEST_CASE("an empty file", "[errors]") {
    auto r = lower_source("");
    CHECK_FALSE(r.m);
    CHECK(r.file_of_error() == "test.osl");
    CHECK(r.error() == "1:1: empty file: expected a shader declaration");
    auto e = lower_expr("");
    check_error(e, "1:1: expected an expression, found end of input");
}

TEST_CASE("unsupported constructs name themselves", "[errors]") {
    auto r = lower_source("float g = 1;\nshader s() { Ci = diffuse(N); }\n");
    check_error(r, "1:9: expected '(' after function name 'g' (global variables are not supported), found '='");
    // Reading a[i] with a varying i is a select chain; writing through one is not supported.
    auto v = lower_source("shader s() {\n  float a[3];\n  int i = int(u * 3);\n  a[i] = 1;\n  Ci = a[0] * diffuse(N);\n}\n");
    check_error(v, "4:5: array index must be a constant int here");
}
