#include <catch2/catch.hpp>

#include "algebra/material.h"

using namespace cl;

namespace {
TermId diffuse(Material& m, TermId n) {
    int id = m.closure_id("diffuse");
    REQUIRE(id >= 0);
    const ClosureDecl& d = m.closure_decl(id);
    std::vector<TermId> args{n};
    for (size_t i = 0; i < d.keywords.size(); ++i) args.push_back(m.const_string(""));
    return m.closure(id, args);
}
}  // namespace

TEST_CASE("catalog loads every closure named by issue 2", "[catalog]") {
    const Catalog& c = Catalog::builtin();
    for (const char* n : {"diffuse", "oren_nayar", "translucent", "phong", "ward", "microfacet", "reflection", "refraction",
                          "transparent", "emission", "background", "holdout", "debug", "subsurface",
                          "oren_nayar_diffuse_bsdf", "burley_diffuse_bsdf", "dielectric_bsdf", "conductor_bsdf",
                          "generalized_schlick_bsdf", "translucent_bsdf", "transparent_bsdf", "subsurface_bssrdf",
                          "sheen_bsdf", "chiang_hair_bsdf", "uniform_edf", "anisotropic_vdf", "medium_vdf", "layer"})
        CHECK(c.find(n) != nullptr);
    REQUIRE(c.find_all("microfacet").size() == 2);
    CHECK(c.find_all("microfacet")[0]->params.size() == 7);
    CHECK(c.find_all("microfacet")[1]->params.size() == 5);
    CHECK(c.find("dielectric_bsdf")->keyword_index("thinfilm_thickness") == 0);
    CHECK(c.find("conductor_bsdf")->has(kReflects));
    CHECK_FALSE(c.find("conductor_bsdf")->has(kTransmits));
}

TEST_CASE("hash-consing gives one id per distinct term", "[material]") {
    Material m;
    TermId a = m.const_float(0.5f), b = m.const_float(0.5f);
    CHECK(a == b);
    CHECK(m.const_float(-0.0f) == m.const_float(0.0f));
    TermId u = m.global(GlobalId::u);
    TermId x = m.apply(Fn::Mul, {u, a});
    CHECK(x == m.apply(Fn::Mul, {u, b}));
    CHECK(m.term(x).type == Type::Float);
    CHECK(check_invariants(m).empty());
}

TEST_CASE("constants fold and identities apply", "[material]") {
    Material m;
    TermId s = m.apply(Fn::Add, {m.const_float(1.5f), m.const_float(2.0f)});
    float v[3];
    REQUIRE(m.const_value(s, v));
    CHECK(v[0] == 3.5f);
    TermId u = m.global(GlobalId::u);
    CHECK(m.apply(Fn::Mul, {u, m.const_float(1)}) == u);
    CHECK(m.is_const_zero(m.apply(Fn::Mul, {u, m.const_float(0)})));
    TermId c = m.apply(Fn::Mul, {m.const_color(1, 2, 3), m.const_float(2)});
    REQUIRE(m.const_value(c, v));
    CHECK(m.term(c).type == Type::Color);
    CHECK(v[2] == 6.0f);
    // Division by zero is 0 in OSL, not Inf.
    REQUIRE(m.const_value(m.apply(Fn::Div, {m.const_float(1), m.const_float(0)}), v));
    CHECK(v[0] == 0.0f);
}

TEST_CASE("closure sums are canonical", "[material][canonical]") {
    Material m;
    TermId n = m.global(GlobalId::N);
    TermId d = diffuse(m, n);
    TermId half = m.const_float(0.5f);
    TermId two_halves = m.add(m.scale(half, d), m.scale(half, d));
    CHECK(two_halves == d);  // 0.5*diffuse(N) + 0.5*diffuse(N) == diffuse(N)
    TermId e = m.closure(m.closure_id("emission"), std::vector<TermId>{m.const_string("")});
    CHECK(m.add(d, e) == m.add(e, d));                      // commutative
    CHECK(m.add(m.add(d, e), e) == m.add(d, m.scale(m.const_float(2), e)));
    CHECK(m.scale(m.const_float(0), d) == m.null_closure());  // zero weights drop
    CHECK(m.add(d, m.null_closure()) == d);
    TermId w = m.global(GlobalId::u);
    TermId nested = m.scale(w, m.scale(w, d));
    REQUIRE(m.term(nested).op == Op::Scale);
    CHECK(m.term(m.kid(nested, 1)).op == Op::Closure);  // no scale of scale
    TermId mixed = m.mix(d, e, m.const_float(1));
    CHECK(mixed == e);  // mix with constant 1 is the second closure
    CHECK(m.layer(m.null_closure(), d) == d);
    CHECK(check_invariants(m).empty());
}
