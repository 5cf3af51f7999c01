// Lowering OSL into the closure algebra: canonical forms, control flow, functions,
// structs, closures against the catalog, the shader interface.
#include <catch2/catch.hpp>

#include "fe_test_util.h"

using namespace cl;
using cl::fetest::lower_expr;
using cl::fetest::lower_source;

namespace {

uint32_t cid(const Material& m, const char* name) { return static_cast<uint32_t>(m.closure_id(name)); }

// diffuse(N) built directly with the builder, in the same arena.
TermId diffuse_n(Material& m) {
    TermId args[] = {m.global(GlobalId::N), m.const_string("")};
    return m.closure(cid(m, "diffuse"), args);
}

const ClosureDecl& decl_of(const Material& m, TermId c) { return m.closure_decl(m.term(c).ival); }

void require_clean(const fetest::Lowered& r) {
    INFO(r.diag->format_all());
    REQUIRE(r.m);
    CHECK(check_invariants(*r.m).empty());
}

}  // namespace

TEST_CASE("equal lobes merge into one: 0.5*diffuse(N) + 0.5*diffuse(N) is diffuse(N)", "[lower]") {
    auto r = lower_expr("0.5*diffuse(N) + 0.5*diffuse(N)");
    require_clean(r);
    CHECK(r.m->root == diffuse_n(*r.m));
    CHECK(r.m->term(r.m->root).op == Op::Closure);
}

TEST_CASE("the microfacet 5-argument form lowers to the 7-argument one", "[lower]") {
    auto r = lower_expr(R"(microfacet("ggx", N, 0.2, 1.5, 0))");
    require_clean(r);
    const Material& m = *r.m;
    REQUIRE(m.term(m.root).op == Op::Closure);
    const ClosureDecl& d = decl_of(m, m.root);
    CHECK(d.name == "microfacet");
    CHECK(d.variant.empty());
    REQUIRE(m.kids(m.root).size() == 8);  // 7 params + label
    float v[3];
    REQUIRE(m.const_value(m.kid(m.root, 3), v));
    CHECK(v[0] == Approx(0.2f));
    CHECK(m.kid(m.root, 3) == m.kid(m.root, 4));  // xalpha == yalpha: the same term
    CHECK(m.term(m.kid(m.root, 2)).type == Type::Vector);
}

TEST_CASE("keyword arguments fill the catalog's keyword slots", "[lower]") {
    auto r = lower_expr(
        R"(dielectric_bsdf(N, vector(0), color(1), color(0), 0.1, 0.1, 1.5, "ggx", "thinfilm_thickness", 250.0))");
    require_clean(r);
    const Material& m = *r.m;
    const ClosureDecl& d = decl_of(m, m.root);
    REQUIRE(d.name == "dielectric_bsdf");
    size_t k = d.params.size() + d.keyword_index("thinfilm_thickness");
    float v[3];
    REQUIRE(m.const_value(m.kid(m.root, k), v));
    CHECK(v[0] == 250.0f);
    REQUIRE(m.const_value(m.kid(m.root, d.params.size() + d.keyword_index("thinfilm_ior")), v));
    CHECK(v[0] == 1.5f);  // the catalog default
}

TEST_CASE("a shader's parameters bind to their defaults or to overrides", "[lower]") {
    const char* src = R"(
surface matte [[ string description = "Lambertian" ]]
    (float Kd = 1 [[ float UImin = 0 ]], color Cs = 1)
{
    Ci = Kd * Cs * diffuse(N);
}
)";
    auto a = lower_source(src);
    require_clean(a);
    CHECK(a.m->name == "matte");
    CHECK(a.m->kind == "surface");
    REQUIRE(a.m->params.size() == 2);
    CHECK(a.m->params[0].metadata.at(0).first == "UImin");
    CHECK(a.m->root == diffuse_n(*a.m));  // weight 1 * 1 folds away

    FrontendOptions opt;
    opt.param_overrides = {{"Kd", "0.5"}};
    auto b = lower_source(src, opt);
    require_clean(b);
    auto [w, base] = b.m->split_scale(b.m->root);
    REQUIRE(w != kNoTerm);
    CHECK(base == diffuse_n(*b.m));
    float v[3];
    REQUIRE(b.m->const_value(w, v));
    CHECK(v[0] == 0.5f);

    opt.param_overrides.clear();
    opt.bind_params = false;
    auto c = lower_source(src, opt);
    require_clean(c);
    auto [wc, bc] = c.m->split_scale(c.m->root);
    REQUIRE(wc != kNoTerm);
    CHECK_FALSE(c.m->is_const(wc));  // Kd * Cs stays symbolic
}

TEST_CASE("if on a constant picks a branch; on a varying condition both merge by weight", "[lower]") {
    auto a = lower_source(R"(
shader s(int mode = 2) {
    if (mode == 2) Ci = diffuse(N); else Ci = emission();
})");
    require_clean(a);
    CHECK(a.m->root == diffuse_n(*a.m));

    auto b = lower_source(R"(
shader s() {
    if (u > 0.5) Ci = diffuse(N); else Ci = emission();
})");
    require_clean(b);
    const Material& m = *b.m;
    auto terms = m.summands(m.root);
    REQUIRE(terms.size() == 2);
    for (TermId t : terms) {
        auto [w, base] = m.split_scale(t);
        CHECK(w != kNoTerm);
        CHECK_FALSE(m.is_const(w));
    }
}

TEST_CASE("loops with constant bounds unroll; break and continue work", "[lower]") {
    auto r = lower_source(R"(
shader s() {
    float k = 0;
    for (int i = 0; i < 10; i++) {
        if (i == 2) continue;
        if (i == 5) break;
        k += 1;
    }
    int j = 0;
    while (j < 3) j += 1;
    Ci = (k * 0.25) * diffuse(N) + float(j) * emission();
})");
    require_clean(r);
    const Material& m = *r.m;
    auto terms = m.summands(m.root);
    REQUIRE(terms.size() == 2);
    float v[3];
    for (TermId t : terms) {
        auto [w, base] = m.split_scale(t);
        if (decl_of(m, base).name == "diffuse") {
            CHECK(w == kNoTerm);  // 4 iterations counted (0, 1, 3, 4): weight 4 * 0.25 = 1
            continue;
        }
        REQUIRE(w != kNoTerm);
        REQUIRE(m.const_value(w, v));
        CHECK(v[0] == 3.0f);
    }
}

TEST_CASE("a loop without constant bounds is a clear error", "[lower][errors]") {
    auto r = lower_source("shader s() {\n  float k = 0;\n  while (k < u) k += 1;\n  Ci = diffuse(N);\n}\n");
    CHECK_FALSE(r.m);
    CHECK(r.error() == "3:12: loop condition is not constant: only loops with constant bounds can be unrolled");
}

TEST_CASE("user functions inline: overloads, output parameters, early return", "[lower]") {
    auto r = lower_source(R"(
float pick(float x) { return x * 2; }
color pick(color c) { return c * 3; }
void split(float x, output float lo, output float hi) { lo = x * 0.25; hi = x - lo; }
float clip(float x) {
    if (x > 1) return 1;
    return x;
}
shader s() {
    float lo, hi;
    split(pick(0.5), lo, hi);       // pick(float): 1.0 -> lo 0.25, hi 0.75
    color c = pick(color(0.1));     // pick(color): 0.3
    Ci = lo * diffuse(N) + hi * emission() + c * transparent() + clip(u) * holdout();
})");
    require_clean(r);
    const Material& m = *r.m;
    auto terms = m.summands(m.root);
    REQUIRE(terms.size() == 4);
    for (TermId t : terms) {
        auto [w, base] = m.split_scale(t);
        REQUIRE(w != kNoTerm);
        std::string name = decl_of(m, base).name;
        float v[3];
        if (name == "holdout") {
            // clip(u) with a varying early return: a select between 1 and u.
            CHECK_FALSE(m.is_const(w));
            continue;
        }
        REQUIRE(m.const_value(w, v));
        if (name == "diffuse") CHECK(v[0] == 0.25f);
        if (name == "emission") CHECK(v[0] == 0.75f);
        if (name == "transparent") CHECK(v[0] == Approx(0.3f));
    }
}

TEST_CASE("recursion is refused with a clear error", "[lower][errors]") {
    auto r = lower_source("float f(float x) {\n    return f(x);\n}\nshader s() { Ci = f(1) * diffuse(N); }\n");
    CHECK_FALSE(r.m);
    CHECK(r.error() == "2:12: recursive call to 'f': functions are inlined, so recursion is not supported");
}

TEST_CASE("structs with closure fields, constructors, field access, arrays", "[lower]") {
    auto r = lower_source(R"(
struct surfaceshader { closure color bsdf; closure color edf; float opacity; };
struct vector2 { float x; float y; };
vector2 __operator__add__(vector2 a, vector2 b) { return vector2(a.x + b.x, a.y + b.y); }
shader s(surfaceshader back = { 0, 0, 1.0 }) {
    surfaceshader ss = surfaceshader(diffuse(N), emission(), 0.5);
    vector2 p = vector2(0.25, 0.5) + vector2(0.25, 0.5);
    float w[3] = { 0.1, 0.2, p.y };
    ss.opacity = w[2];
    Ci = ss.opacity * ss.bsdf + back.bsdf + p.x * ss.edf;
})");
    require_clean(r);
    const Material& m = *r.m;
    auto terms = m.summands(m.root);
    // opacity = w[2] = p.y = 1 (no weight on the bsdf), p.x = 0.5, back.bsdf is null.
    REQUIRE(terms.size() == 2);
    int weighted = 0;
    for (TermId t : terms) {
        auto [w, base] = m.split_scale(t);
        std::string name = decl_of(m, base).name;
        if (name == "diffuse") {
            CHECK(w == kNoTerm);
        } else {
            CHECK(name == "emission");
            float v[3];
            REQUIRE(w != kNoTerm);
            REQUIRE(m.const_value(w, v));
            CHECK(v[0] == 0.5f);
            ++weighted;
        }
    }
    CHECK(weighted == 1);
}

TEST_CASE("closure operators: +=, *=, unary +, mix() and layer()", "[lower]") {
    auto r = lower_source(R"(
shader s(float t = 0.25) {
    closure color c = 0;
    c += diffuse(N);
    c *= 0.5;
    closure color l = layer(sheen_bsdf(N, color(1), 0.3), c);
    Ci = mix(l, emission(), t) + + transparent() * 0;
})");
    require_clean(r);
    const Material& m = *r.m;
    auto terms = m.summands(m.root);
    REQUIRE(terms.size() == 2);  // the zero-weight transparent() is dropped
    bool saw_layer = false;
    for (TermId t : terms) {
        auto [w, base] = m.split_scale(t);
        REQUIRE(w != kNoTerm);
        float v[3];
        REQUIRE(m.const_value(w, v));
        if (m.term(base).op == Op::Layer) {
            saw_layer = true;
            CHECK(v[0] == 0.75f);
        } else {
            CHECK(decl_of(m, base).name == "emission");
            CHECK(v[0] == 0.25f);
        }
    }
    CHECK(saw_layer);
}

TEST_CASE("declared renderer closures are opaque, closure inputs are free, both noted", "[lower]") {
    auto r = lower_source(R"(
closure color thinlayer(normal N, float IOR) [[ int builtin = 1 ]];
shader s(closure color base = 0, output closure color out = 0) {
    out = thinlayer(N, 1.5) + base;
})");
    require_clean(r);
    const Material& m = *r.m;
    auto terms = m.summands(m.root);
    REQUIRE(terms.size() == 2);
    REQUIRE(m.opaque_closures().size() == 2);
    CHECK(m.opaque_closures()[0].name == "base");
    CHECK(m.opaque_closures()[1].name == "thinlayer");
    CHECK(m.opaque_closures()[1].params.size() == 2);
    REQUIRE(m.notes.size() == 2);
    CHECK(m.notes[0] == "closure input 'base' left free");
    CHECK(m.notes[1] == "closure 'thinlayer' is renderer-specific (declared in the shader): kept opaque");
    REQUIRE(m.outputs.size() == 1);
    CHECK(m.outputs[0].name == "out");
}

TEST_CASE("globals, component access, type constructors and built-ins", "[lower]") {
    auto r = lower_source(R"(
shader s(string tex = "wood.tx") {
    color c = texture(tex, u, v);
    vector d = normalize(I);
    float g = clamp(d[1] + c.g, 0, 1) * smoothstep(0, 1, v);
    point p = P;
    p[2] = 0;
    Ci = color(g, luminance(c), p.x) * oren_nayar_diffuse_bsdf(N, c, 0.2);
})");
    require_clean(r);
    const Material& m = *r.m;
    auto [w, base] = m.split_scale(m.root);
    REQUIRE(w != kNoTerm);
    CHECK(m.term(w).type == Type::Color);
    // The texture lookup is one shared sub-term: used by the weight and by albedo.
    TermId albedo = m.kid(base, 1);
    CHECK(m.term(albedo).op == Op::Call);
    CHECK(m.term(albedo).fn() == Fn::Texture);
}
