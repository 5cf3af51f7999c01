// One line per rule behaviour of rules/diffuse.rules: input -> expected output.
// Reference numbers: Favg(1.5) = 0.5 / 5.58674 = 0.089497 (so 1 - Favg = 0.910503);
// conductor n = 0.2, k = 3: its exact Fresnel average 0.92264 (numerical integration; the
// rule's 4-node Gauss-Legendre agrees to 1e-5); Oren-Nayar white-sky albedos (A + 0.21396 B): Fujii's
// form at s = 1, (1 + 0.21396) / 1.9041297 = 0.63754; MaterialX's at roughness 1,
// 1 - 0.5 / 1.33 + 0.21396 * 0.45 / 1.09 = 0.71239 (times albedo 0.5: 0.35620).
// Burley white-sky albedo 0.952948 + 0.108702 r + 0.003519 r^2: 1.06517 at r = 1, 0.98957
// at r = 1/3 (times 0.8: 0.79166). Sheen average 0.3612 r^0.48 / (1 + 0.5 r^1.15): 0.2408 at r = 1.
#include "rewrite_check.h"

TEST_CASE("diffuse: diffuse-like lobes keep their albedo", "[rewrite][diffuse]") {
    CHECK_REWRITES("oren_nayar(N, 0)", "diffuse", "diffuse(N)");
    CHECK_REWRITES("oren_nayar_diffuse_bsdf(N, color(0.5), 1)", "diffuse", "color(0.35620) * diffuse(N)");
    CHECK_REWRITES("burley_diffuse_bsdf(N, color(1), 1)", "diffuse", "color(1.06517) * diffuse(N)");
    CHECK_REWRITES("diffuse_toon(N, 1, 0)", "diffuse", "diffuse(N)");
    CHECK_REWRITES("subsurface(1.4, 0, color(1), color(0.7, 0.5, 0.4))", "diffuse", "color(0.7, 0.5, 0.4) * diffuse(N)");
    CHECK_REWRITES("subsurface_bssrdf(Ng, color(0.6), color(1), 0)", "diffuse", "color(0.6) * diffuse(Ng)");
}

TEST_CASE("diffuse: glossy and specular lobes become their directional albedo", "[rewrite][diffuse]") {
    CHECK_REWRITES("phong(N, 50)", "diffuse", "diffuse(N)");
    CHECK_REWRITES("ward(N, vector(1, 0, 0), 0.1, 0.2)", "diffuse", "diffuse(N)");
    CHECK_REWRITES("glossy_toon(N, 0.5, 0)", "diffuse", "color(0.5) * diffuse(N)");
    CHECK_REWRITES("microfacet(\"ggx\", N, vector(0), 0, 0, 1.5, 0)", "diffuse", "color(0.089497) * diffuse(N)");
    // GGX albedo at alpha 0.5: 1 - 2.86 * 0.25 / (1 + 0.925 + 0.4875) = 0.70363.
    CHECK_REWRITES("microfacet(\"ggx\", N, vector(0), 0.5, 0.5, 1.5, 0)", "diffuse", "color(0.035267) * diffuse(N)");
    CHECK_REWRITES("microfacet(\"ggx\", N, vector(0), 0, 0, 1.5, 1)", "diffuse", "color(0.910503) * transparent()");
    CHECK_REWRITES("microfacet(\"ggx\", N, vector(0), 0, 0, 1.5, 2)", "diffuse",
                   "color(0.089497) * diffuse(N) + color(0.910503) * transparent()");
    CHECK_REWRITES("reflection(N)", "diffuse", "diffuse(N)");
    CHECK_REWRITES("reflection(N, 1.5)", "diffuse", "color(0.089497) * diffuse(N)");
    CHECK_REWRITES("dielectric_bsdf(N, vector(0), color(1), color(1), 0, 0, 1.5, \"ggx\")", "diffuse",
                   "color(0.089497) * diffuse(N) + color(0.910503) * transparent()");
    CHECK_REWRITES("conductor_bsdf(N, vector(0), 0, 0, color(0.2), color(3), \"ggx\")", "diffuse", "color(0.92264) * diffuse(N)");
    // Rough: times the GGX albedo (separable Smith) at alpha 0.5, 1 - 3.015 * 0.25 / 2.41575 = 0.68799
    // (0.92264 * 0.68799 = 0.63477).
    CHECK_REWRITES("conductor_bsdf(N, vector(0), 0.5, 0.5, color(0.2), color(3), \"ggx\")", "diffuse", "color(0.63477) * diffuse(N)");
    CHECK_REWRITES("generalized_schlick_bsdf(N, vector(0), color(1), color(0), 0, 0, color(0.04), color(1), 5, \"ggx\")",
                   "diffuse", "color(0.085714) * diffuse(N)");
    CHECK_REWRITES("microfacet_f82_tint(\"ggx\", N, vector(0), 0, 0, color(0.5), color(1))", "diffuse", "color(0.52381) * diffuse(N)");
    CHECK_REWRITES("microfacet_multi_ggx_aniso(N, vector(0), 0.1, 0.1, color(0.9, 0.5, 0.2))", "diffuse",
                   "color(0.9, 0.5, 0.2) * diffuse(N)");
    CHECK_REWRITES("microfacet_multi_ggx_glass(N, 0.1, 1.5, color(1))", "diffuse",
                   "color(0.089497) * diffuse(N) + color(0.910503) * transparent()");
    CHECK_REWRITES("thin_glass(N, vector(0), color(1), color(1), 1.5, 0, 0, 1.5)", "diffuse",
                   "color(0.089497) * diffuse(N) + color(0.910503) * transparent()");
}

TEST_CASE("diffuse: transmission, sheen and hair", "[rewrite][diffuse]") {
    CHECK_REWRITES_OPT("translucent(N)", "diffuse", "color(0.25) * diffuse(N)", {"translucency_as_reflection", 0.25});
    CHECK_REWRITES("hair_reflection(N, 0.1, 0.1, vector(1, 0, 0), 0)", "diffuse", "diffuse(N)");
}

TEST_CASE("diffuse: emission, cutout and non-surface closures", "[rewrite][diffuse]") {
    CHECK_REWRITES("0.3 * transparent_bsdf() + 0.7 * diffuse(N)", "diffuse", "color(0.7) * diffuse(N) + color(0.3) * transparent()");
    CHECK_REWRITES("background() + debug(\"x\") + diffuse(N)", "diffuse", "diffuse(N)");
    CHECK_REWRITES("diffuse(N) + henyey_greenstein(0.5) + absorption()", "diffuse", "diffuse(N)");
}

TEST_CASE("diffuse: sums, weights and layers", "[rewrite][diffuse]") {
    CHECK_REWRITES("0.5*diffuse(N) + 0.5*diffuse(N)", "diffuse", "diffuse(N)");
    // Different normals merge into the albedo-weighted mean normal (see
    // test_diffuse_base_rules.cpp) or, with merge_normals = 0, keep the stronger lobe's.
    CHECK_REWRITES_OPT("0.7*diffuse(N) + 0.3*diffuse(Ng)", "diffuse", "diffuse(N)", {"merge_normals", 0});
    CHECK_REWRITES_OPT("0.3*diffuse(N) + 0.7*diffuse(Ng)", "diffuse", "diffuse(Ng)", {"merge_normals", 0});
    CHECK_REWRITES("0.5*diffuse(N)", "diffuse", "color(0.5) * diffuse(N)");
    CHECK_REWRITES("color(0.2, 0.4, 0.6) * (diffuse(N) + emission())", "diffuse",
                   "color(0.2, 0.4, 0.6) * diffuse(N) + color(0.2, 0.4, 0.6) * emission()");
    CHECK_REWRITES("layer(0.3*diffuse(N), 0.5*diffuse(N) + emission())", "diffuse",
                   "color(0.65) * diffuse(N) + color(0.7) * emission()");
    // Varying weights stay in the function graph.
    CHECK_REWRITES("u * diffuse(N) + (1 - u) * conductor_bsdf(N, vector(0), 0, 0, color(0.2), color(3), \"ggx\")", "diffuse",
                   "(color(u) + color(1 - u) * color(0.92264)) * diffuse(N)");
}

TEST_CASE("diffuse: n-ary sums have no argument limit", "[rewrite][diffuse]") {
    std::string in, want_albedo;
    for (int i = 0; i < 40; ++i) in += (i ? " + " : "") + std::string("0.025 * oren_nayar(N, ") + std::to_string(i) + ")";
    auto o = cl::rw::test::rewrite_text(in, "diffuse");
    REQUIRE(o.error.empty());
    CHECK(o.form.name == "Diffuse");
    float v[3];
    REQUIRE(o.material->const_value(o.form.fields[0].term, v));
    // The mean of the 40 lobes' white-sky albedos (1 + 0.21396 s) / (1 + 0.9041297 s),
    // s = 0..39: each weight 0.025 is applied, none dropped by an argument limit.
    double want = 0;
    for (int i = 0; i < 40; ++i) want += 0.025 * (1 + 0.21396 * i) / (1 + 0.9041297 * i);
    CHECK(v[0] == Approx(want).epsilon(1e-5));
}
