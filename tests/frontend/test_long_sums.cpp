// Long closure sums (issue 2's extremes): a flat 10^4..10^5-term `+` chain is not
// nesting, and `Ci += ...` statements are summed once, so both lower in linear time.
// The sizes are chosen so that a quadratic lowering would take minutes; the tests
// assert the result; bench_parse prints the time.
#include <catch2/catch.hpp>
#include <string>

#include "dag_compare.h"
#include "fe_test_util.h"

using namespace cl;
using cl::fetest::lower_expr;
using cl::fetest::lower_source;

namespace {

void require_clean(const fetest::Lowered& r) {
    INFO(r.diag->format_all());
    REQUIRE(r.m);
    CHECK(check_invariants(*r.m).empty());
}

// True when the roots of a and b are the same DAG (up to arena ids).
bool same_root(const Material& a, const Material& b) {
    test::DagClasses classes;
    std::vector<int> ca = classes.classify(a), cb = classes.classify(b);
    return ca[a.root] == cb[b.root];
}

}  // namespace

TEST_CASE("a 20,000-term `+` expression of distinct lobes lowers to one 20,000-term sum", "[lower][sum]") {
    std::string src = "shader s() {\n    Ci = ";
    for (int i = 0; i < 20000; ++i)
        src += (i ? " + " : "") + std::string("1e-4 * oren_nayar_diffuse_bsdf(N, color(0.5), ") +
               std::to_string(i + 1) + " * 1e-5)";
    src += ";\n}\n";
    auto r = lower_source(src);
    require_clean(r);
    CHECK(r.m->term(r.m->root).op == Op::Sum);
    CHECK(r.m->summands(r.m->root).size() == 20000);
}

TEST_CASE("20,000 `Ci +=` loop iterations are summed once", "[lower][sum]") {
    auto r = lower_source(R"(
shader s(color Cs = color(0.5)) {
    Ci = 0;
    for (int i = 0; i < 20000; i++) {
        float r = (i + 1) * 1e-5;
        Ci += 1e-4 * oren_nayar_diffuse_bsdf(N, Cs, r);
    }
})");
    require_clean(r);
    REQUIRE(r.m->term(r.m->root).op == Op::Sum);
    CHECK(r.m->summands(r.m->root).size() == 20000);
}

TEST_CASE("`+=` on closures means the same as the eager sum wherever the value is read", "[lower][sum]") {
    // Read between additions, scaled, merged by a varying branch, passed through a
    // struct field and an output parameter of an inlined function.
    auto lazy = lower_source(R"(
struct S { closure color bsdf; };
void addto(output closure color c, float w) { c += w * emission(); c += translucent(N); }
shader s(float k = 0.3, output closure color out = 0) {
    Ci = diffuse(N);
    Ci += 0.5 * reflection(N);
    closure color copy = Ci;
    Ci += transparent();
    if (u > k) Ci += 0.25 * emission();
    S st;
    st.bsdf = 0;
    st.bsdf += copy;
    st.bsdf += 0.5 * translucent(N);
    addto(out, k);
    Ci = 0.5 * Ci + st.bsdf;
    out += Ci;
})");
    auto eager = lower_source(R"(
shader s(float k = 0.3, output closure color out = 0) {
    closure color copy = diffuse(N) + 0.5 * reflection(N);
    closure color c = copy + transparent();
    c = (u > k) ? c + 0.25 * emission() : c;
    closure color st = copy + 0.5 * translucent(N);
    closure color o = k * emission() + translucent(N);
    Ci = 0.5 * c + st;
    out = o + Ci;
})");
    require_clean(lazy);
    require_clean(eager);
    CHECK(same_root(*lazy.m, *eager.m));
    REQUIRE(lazy.m->outputs.size() == eager.m->outputs.size());
}

TEST_CASE("`+=` of a non-closure onto a closure variable is still checked", "[lower][sum][errors]") {
    auto r = lower_source("shader s() {\n    Ci = diffuse(N);\n    Ci += 1;\n}\n");
    CHECK_FALSE(r.m);
    CHECK(r.error() == "3:8: cannot add a closure and a int: both operands of '+' must be closures");
}
