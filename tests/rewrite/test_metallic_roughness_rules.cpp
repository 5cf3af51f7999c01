// One line per rule behaviour of rules/metallic_roughness.rules, checked on the fields
// of the Surface normal form (base_color, metallic, roughness = sqrt(alpha), specular,
// ior, N, emission, transparency, clearcoat, clearcoat_roughness, clearcoat_N).
#include "rewrite_check.h"

static const char* kMR = "metallic_roughness";

TEST_CASE("metallic_roughness: a diffuse lobe realises as a plain diffuse", "[rewrite][metallic_roughness]") {
    CHECK_REWRITES("diffuse(N)", kMR, "diffuse(N)");
    CHECK_REWRITES("0.5*diffuse(N)", kMR, "color(0.5) * diffuse(N)");
    // A dielectric: its specular lobe layered over the (black) base, IOR 1.5, alpha 0.25.
    CHECK_REWRITES("microfacet(\"ggx\", N, vector(0), 0.25, 0.25, 1.5, 0)", kMR,
                   "generalized_schlick_bsdf(N, vector(0), color(1), color(0), 0.25, 0.25, color(0.04), color(1), 5, \"ggx\")");
}

TEST_CASE("metallic_roughness: diffuse-like lobes give the base colour", "[rewrite][metallic_roughness]") {
    CHECK_FIELDS("oren_nayar(N, 1)", kMR, "Surface", {"base_color", "0.63754"}, {"metallic", "0"}, {"specular", "0"});
    CHECK_FIELDS("oren_nayar_diffuse_bsdf(N, color(0.5), 1)", kMR, "Surface", {"base_color", "0.35620"});
    CHECK_FIELDS("burley_diffuse_bsdf(N, color(0.8), 0.333333)", kMR, "Surface", {"base_color", "0.79166"});
    CHECK_FIELDS("diffuse_toon(N, 0.5, 0)", kMR, "Surface", {"base_color", "0.5"});
    CHECK_FIELDS("subsurface(1.4, 0, color(1), color(0.7, 0.5, 0.4))", kMR, "Surface", {"base_color", "color(0.7, 0.5, 0.4)"});
    CHECK_FIELDS("subsurface_bssrdf(Ng, color(0.6), color(1), 0)", kMR, "Surface", {"base_color", "0.6"}, {"N", "Ng"});
    CHECK_FIELDS("bssrdf(\"burley\", N, vector(1), color(0.3))", kMR, "Surface", {"base_color", "0.3"});
    CHECK_FIELDS("translucent(N)", kMR, "Surface", {"base_color", "0.5"});
    CHECK_FIELDS("translucent_bsdf(N, color(0.8))", kMR, "Surface", {"base_color", "0.4"});
    CHECK_FIELDS("thin_subsurface(N, vector(0), color(1), 0, 0.5)", kMR, "Surface", {"base_color", "0.75"});
    CHECK_FIELDS("sheen_bsdf(N, color(1), 1)", kMR, "Surface", {"base_color", "0.2408"});
    CHECK_FIELDS("sheen(N, 1)", kMR, "Surface", {"base_color", "0.2408"});
    CHECK_FIELDS("ashikhmin_velvet(N, 1)", kMR, "Surface", {"base_color", "0.2408"});
    CHECK_FIELDS("chiang_hair_bsdf(N, vector(1, 0, 0), color(1), color(1), color(1), 1.55, 0.3, 0.3, 0.3, 1, 1, 1, 0.05, color(0.25))",
                 kMR, "Surface", {"base_color", "0.18498"});
    CHECK_FIELDS("hair_chiang(N, color(0.25), 0.3, 1, 0, 0, 1.55)", kMR, "Surface", {"base_color", "0.18498"});
    CHECK_FIELDS("hair_huang(N, color(0.25), 1, 0, 1.55, 1, 1, 1, 1)", kMR, "Surface", {"base_color", "0.18498"});
    CHECK_FIELDS("hair_transmission(N, 0.1, 0.1, vector(1, 0, 0), 0)", kMR, "Surface", {"base_color", "0.5"});
}

TEST_CASE("metallic_roughness: conductors and Fresnel-free lobes are metals", "[rewrite][metallic_roughness]") {
    CHECK_FIELDS("conductor_bsdf(N, vector(0), 0.09, 0.09, color(0.2), color(3), \"ggx\")", kMR, "Surface",
                 {"base_color", "0.919914"}, {"metallic", "1"}, {"roughness", "0.3"});
    CHECK_FIELDS("phong(N, 0)", kMR, "Surface", {"base_color", "1"}, {"metallic", "1"}, {"roughness", "1"});
    CHECK_FIELDS("ward(N, vector(1, 0, 0), 0.04, 0.09)", kMR, "Surface", {"metallic", "1"}, {"roughness", "0.24495"});
    CHECK_FIELDS("glossy_toon(N, 0.25, 0)", kMR, "Surface", {"metallic", "1"}, {"roughness", "0.5"});
    CHECK_FIELDS("hair_reflection(N, 0.04, 0.1, vector(1, 0, 0), 0)", kMR, "Surface", {"metallic", "1"}, {"roughness", "0.2"});
    CHECK_FIELDS("generalized_schlick_bsdf(N, vector(0), color(1), color(0), 0.16, 0.16, color(0.9, 0.6, 0.3), color(1), 5, \"ggx\")",
                 kMR, "Surface", {"base_color", "color(0.9, 0.6, 0.3)"}, {"metallic", "1"}, {"roughness", "0.4"});
    CHECK_FIELDS("microfacet_f82_tint(\"ggx\", N, vector(0), 0.16, 0.16, color(0.5), color(1))", kMR, "Surface",
                 {"base_color", "0.5"}, {"metallic", "1"});
    CHECK_FIELDS("microfacet_multi_ggx_aniso(N, vector(0), 0.16, 0.16, color(0.9))", kMR, "Surface", {"base_color", "0.9"},
                 {"metallic", "1"}, {"roughness", "0.4"});
    CHECK_FIELDS("reflection(N)", kMR, "Surface", {"base_color", "1"}, {"metallic", "1"}, {"roughness", "0"});
}

TEST_CASE("metallic_roughness: dielectrics keep their IOR, refraction becomes transparency", "[rewrite][metallic_roughness]") {
    CHECK_FIELDS("microfacet(\"ggx\", N, vector(0), 0.25, 0.25, 1.33, 0)", kMR, "Surface", {"base_color", "0"},
                 {"roughness", "0.5"}, {"specular", "1"}, {"ior", "1.33"});
    CHECK_FIELDS("microfacet(\"ggx\", N, vector(0), 0.25, 0.25, 1.5, 1)", kMR, "Surface", {"specular", "0"},
                 {"transparency", "0.910503"});
    CHECK_FIELDS("microfacet(\"ggx\", N, vector(0), 0.25, 0.25, 1.5, 2)", kMR, "Surface", {"specular", "1"},
                 {"transparency", "0.910503"});
    CHECK_FIELDS("reflection(N, 1.5)", kMR, "Surface", {"metallic", "0"}, {"specular", "1"}, {"ior", "1.5"});
    CHECK_FIELDS("refraction(N, 1.5)", kMR, "Surface", {"transparency", "0.910503"});
    CHECK_FIELDS("dielectric_bsdf(N, vector(0), color(1), color(1), 0.04, 0.04, 1.5, \"ggx\")", kMR, "Surface",
                 {"roughness", "0.2"}, {"specular", "1"}, {"transparency", "0.910503"});
    CHECK_FIELDS("microfacet_multi_ggx_glass(N, 0.04, 1.5, color(1))", kMR, "Surface", {"roughness", "0.2"},
                 {"transparency", "0.910503"});
    CHECK_FIELDS("thin_glass(N, vector(0), color(1), color(1), 1.5, 0.3, 0, 1.5)", kMR, "Surface", {"roughness", "0.3"},
                 {"transparency", "0.910503"});
}

TEST_CASE("metallic_roughness: emission, cutout and non-surface closures", "[rewrite][metallic_roughness]") {
    CHECK_REWRITES("emission()", kMR, "emission()");
    CHECK_FIELDS("uniform_edf(color(2))", kMR, "Surface", {"emission", "2"});
    CHECK_REWRITES("transparent()", kMR, "transparent()");
    CHECK_FIELDS("transparent_bsdf()", kMR, "Surface", {"transparency", "1"});
    CHECK_REWRITES("holdout() + diffuse(N)", kMR, "diffuse(N)");
    CHECK_REWRITES("rayleigh() + diffuse(N)", kMR, "diffuse(N)");
}

TEST_CASE("metallic_roughness: sums, weights and layers", "[rewrite][metallic_roughness]") {
    // Half white diffuse, half metal: base colour 0.5 + 0.5 * 0.919914 (the metal's
    // energy-keeping Schlick f0 at alpha 0.09), metallic its metal share 0.459957 / 0.959957.
    CHECK_FIELDS("0.5*diffuse(N) + 0.5*conductor_bsdf(N, vector(0), 0.09, 0.09, color(0.2), color(3), \"ggx\")", kMR,
                 "Surface", {"base_color", "0.959957"}, {"metallic", "0.479143"}, {"roughness", "0.3"});
    CHECK_FIELDS("diffuse(N) + microfacet(\"ggx\", N, vector(0), 0.25, 0.25, 1.5, 0)", kMR, "Surface", {"base_color", "1"},
                 {"metallic", "0"}, {"specular", "1"}, {"roughness", "0.5"});
    CHECK_FIELDS("0.5*microfacet(\"ggx\", N, vector(0), 0.25, 0.25, 1.5, 0)", kMR, "Surface", {"specular", "0.5"});
    CHECK_REWRITES("0.5*holdout() + diffuse(N)", kMR, "diffuse(N)");
    CHECK_REWRITES("layer(holdout(), diffuse(N))", kMR, "diffuse(N)");
    CHECK_REWRITES("layer(diffuse(N), holdout())", kMR, "diffuse(N)");
    // A dielectric over a base is a clearcoat (roughness sqrt(0.01) = 0.1, its own normal).
    CHECK_FIELDS("layer(dielectric_bsdf(Ng, vector(0), color(1), color(0), 0.01, 0.01, 1.5, \"ggx\"), diffuse(N))", kMR,
                 "Surface", {"base_color", "1"}, {"clearcoat", "1"}, {"clearcoat_roughness", "0.1"}, {"clearcoat_N", "Ng"},
                 {"N", "N"});
    // A coloured top is not a coat: the base shows through 1 - albedo(top) = 0.5.
    CHECK_FIELDS("layer(0.5*diffuse(N), conductor_bsdf(N, vector(0), 0.09, 0.09, color(0.2), color(3), \"ggx\"))", kMR,
                 "Surface", {"base_color", "0.961685"}, {"metallic", "0.48008"}, {"clearcoat", "0"});
}
