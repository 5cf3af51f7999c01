// One line per rule behaviour of rules/glossy_diffuse.rules. gd(f0, f90, alpha, base)
// spells the normal form: a generalised Schlick GGX layered over `base`.
// Reference numbers: F0(1.5) = 0.04, Favg(1.5) = 0.089497, Schlick average of
// (0.04, 1) = 0.085714, conductor F0 (n = 0.2, k = 3) = 0.92337 and its Fresnel
// average 0.922644, GGX Eavg(0.1) = 0.974946, Eavg(0.3) = 0.843139, grazing share
// s(0.1) = 0.73345, s(0.3) = 0.36920. A conductor's Schlick f0 keeps its energy at its
// alpha: (F0 + s (Favg - F0 - 1/21)) / (1 - s/21), 0.918776 at alpha 0, 0.920046 at 0.1.
#include "rewrite_check.h"

using cl::rw::test::gd;

TEST_CASE("glossy_diffuse: the harness detects a wrong expectation", "[rewrite][glossy_diffuse]") {
    CHECK(cl::rw::test::check_rewrites("diffuse(N)", "glossy_diffuse", "color(0.5) * diffuse(N)") != "");
    CHECK(cl::rw::test::check_rewrites("diffuse(N)", "glossy_diffuse", "diffuse(Ng)") != "");
}

TEST_CASE("glossy_diffuse: diffuse-like lobes form the base", "[rewrite][glossy_diffuse]") {
    CHECK_REWRITES("subsurface(1.4, 0, color(1), color(0.7))", "glossy_diffuse", "color(0.7) * diffuse(N)");
    CHECK_REWRITES("subsurface_bssrdf(N, color(0.6), color(1), 0)", "glossy_diffuse", "color(0.6) * diffuse(N)");
}

TEST_CASE("glossy_diffuse: glossy lobes form the Fresnel-layered top", "[rewrite][glossy_diffuse]") {
    CHECK_REWRITES("phong(N, 0)", "glossy_diffuse", gd("1", "1", "1"));
    CHECK_REWRITES("ward(N, vector(1, 0, 0), 0.04, 0.09)", "glossy_diffuse", gd("1", "1", "0.06"));
    CHECK_REWRITES("glossy_toon(N, 0.5, 0)", "glossy_diffuse", gd("0.5", "0.5", "0.5"));
    CHECK_REWRITES("hair_reflection(N, 0.2, 0.1, vector(1, 0, 0), 0)", "glossy_diffuse", gd("1", "1", "0.2"));
    CHECK_REWRITES("microfacet(\"ggx\", N, vector(0), 0.1, 0.1, 1.5, 0)", "glossy_diffuse", gd("0.04", "1", "0.1"));
    CHECK_REWRITES("microfacet(\"ggx\", N, vector(0), 0.1, 0.1, 1.5, 1)", "glossy_diffuse", "color(0.910503) * transparent()");
    CHECK_REWRITES("microfacet(\"ggx\", N, vector(0), 0.1, 0.1, 1.5, 2)", "glossy_diffuse",
                   gd("0.04", "1", "0.1") + " + color(0.910503) * transparent()");
    CHECK_REWRITES("reflection(N)", "glossy_diffuse", gd("1", "1", "0"));
    CHECK_REWRITES("reflection(N, 1.5)", "glossy_diffuse", gd("0.04", "1", "0"));
    CHECK_REWRITES("dielectric_bsdf(N, vector(0), color(1), color(0), 0.1, 0.1, 1.5, \"ggx\")", "glossy_diffuse", gd("0.04", "1", "0.1"));
    CHECK_REWRITES("conductor_bsdf(N, vector(0), 0.1, 0.1, color(0.2), color(3), \"ggx\")", "glossy_diffuse", gd("0.920046", "1", "0.1"));
    CHECK_REWRITES("generalized_schlick_bsdf(N, vector(0), color(1), color(0), 0.1, 0.1, color(0.04), color(1), 5, \"ggx\")",
                   "glossy_diffuse", gd("0.04", "1", "0.1"));
    // Exponent 6 keeps its Fresnel average: f90 = 0.04 + 0.96 * 42 / 56 = 0.76.
    CHECK_REWRITES("generalized_schlick_bsdf(N, vector(0), color(1), color(0), 0.1, 0.1, color(0.04), color(1), 6, \"ggx\")",
                   "glossy_diffuse", gd("0.04", "0.76", "0.1"));
    CHECK_REWRITES("microfacet_f82_tint(\"ggx\", N, vector(0), 0.1, 0.1, color(0.5), color(1))", "glossy_diffuse", gd("0.5", "1", "0.1"));
    CHECK_REWRITES("microfacet_multi_ggx_aniso(N, vector(0), 0.1, 0.1, color(0.9))", "glossy_diffuse", gd("0.9", "0.9", "0.1"));
    CHECK_REWRITES("microfacet_multi_ggx_glass(N, 0.1, 1.5, color(1))", "glossy_diffuse",
                   gd("0.04", "1", "0.1") + " + color(0.910503) * transparent()");
    CHECK_REWRITES("thin_glass(N, vector(0), color(1), color(1), 1.5, 0.5, 0, 1.5)", "glossy_diffuse",
                   gd("0.04", "1", "0.25") + " + color(0.910503) * transparent()");
}

TEST_CASE("glossy_diffuse: emission, cutout and non-surface closures", "[rewrite][glossy_diffuse]") {
    CHECK_REWRITES("transparent_bsdf()", "glossy_diffuse", "transparent()");
    CHECK_REWRITES("medium_vdf(color(1), 1, color(1), 0, 1.3, 0) + diffuse(N)", "glossy_diffuse", "diffuse(N)");
}

TEST_CASE("glossy_diffuse: sums keep the reflected energy", "[rewrite][glossy_diffuse]") {
    // A diffuse lobe joins the base divided by 1 - A: 1 / (1 - 0.085714) = 1.09375.
    CHECK_REWRITES("diffuse(N) + microfacet(\"ggx\", N, vector(0), 0, 0, 1.5, 0)", "glossy_diffuse",
                   gd("0.04", "1", "0", "color(1.09375) * diffuse(N)"));
    // Glossy lobes of one roughness: f0 and f90 add.
    CHECK_REWRITES("0.5*microfacet(\"ggx\", N, vector(0), 0.1, 0.1, 1.5, 0) + 0.5*conductor_bsdf(N, vector(0), 0.1, 0.1, color(0.2), color(3), \"ggx\")",
                   "glossy_diffuse", gd("0.481685", "1", "0.1"));
    // Different roughness: alpha^2 weighted by albedo, w = Eavg (0.04 + 0.96 s / 21):
    // w1 = 0.071687, w2 = 0.047956, sqrt((w1 0.01 + w2 0.09) / (w1 + w2)) = 0.205100.
    CHECK_REWRITES("0.5*microfacet(\"ggx\", N, vector(0), 0.1, 0.1, 1.5, 0) + 0.5*microfacet(\"ggx\", N, vector(0), 0.3, 0.3, 1.5, 0)",
                   "glossy_diffuse", gd("0.04", "1", "0.205099"));
    // Two-layer normal maps: the glossy and the diffuse normal stay apart.
    CHECK_REWRITES("diffuse(Ng) + microfacet(\"ggx\", N, vector(0), 0, 0, 1.5, 0)", "glossy_diffuse",
                   "layer(generalized_schlick_bsdf(N, vector(0), color(1), color(0), 0, 0, color(0.04), color(1), 5, \"ggx\"), color(1.09375) * diffuse(Ng))");
    CHECK_REWRITES("0.5*microfacet(\"ggx\", N, vector(0), 0, 0, 1.5, 0)", "glossy_diffuse", gd("0.02", "0.5", "0"));
    CHECK_REWRITES("0.25*diffuse(N)", "glossy_diffuse", "color(0.25) * diffuse(N)");
}

TEST_CASE("glossy_diffuse: layers", "[rewrite][glossy_diffuse]") {
    // The normal form itself is a fixed point.
    CHECK_REWRITES("layer(microfacet(\"ggx\", N, vector(0), 0, 0, 1.5, 0), diffuse(N))", "glossy_diffuse",
                   gd("0.04", "1", "0", "diffuse(N)"));
    // Dust over a mirror: 0.5 of the mirror shows, the dust is the base.
    CHECK_REWRITES("layer(0.5*diffuse(N), reflection(N))", "glossy_diffuse", gd("0.5", "0.5", "0", "diffuse(N)"));
    // A clear coat over a metal: f0 = 0.04 + 0.96 * 0.918776 = 0.922025; f90 stays 1.
    CHECK_REWRITES("layer(dielectric_bsdf(N, vector(0), color(1), color(0), 0, 0, 1.5, \"ggx\"), conductor_bsdf(N, vector(0), 0, 0, color(0.2), color(3), \"ggx\"))",
                   "glossy_diffuse", gd("0.922025", "1", "0"));
}
