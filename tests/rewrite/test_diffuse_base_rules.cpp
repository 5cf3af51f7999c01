// Rule behaviours that diffuse.rules and glossy_diffuse.rules share: both targets
// turn diffuse-like, sheen, hair and translucent lobes into the same diffuse base, and
// keep emission and cutouts alike. One table, checked against each target, so that
// the two rule sets cannot drift apart unnoticed.
// Hair: sigma_a = 0.25, beta = 1: exp(-0.5 * 3.375) = 0.18498. A 0.3 diffuse top
// passes 0.7 to a white base: albedo 0.3 + 0.7 = 1.
#include "rewrite_check.h"

namespace {

struct Behaviour {
    const char* input;
    const char* expected;
};

const Behaviour kShared[] = {
    {"diffuse(N)", "diffuse(N)"},
    {"oren_nayar(N, 1)", "color(0.63754) * diffuse(N)"},
    {"oren_nayar_diffuse_bsdf(N, color(0.5), 1, energy_compensation = 1)", "color(0.5) * diffuse(N)"},
    {"burley_diffuse_bsdf(N, color(0.8), 0.333333)", "color(0.79166) * diffuse(N)"},
    {"diffuse_toon(N, 0.5, 0)", "color(0.5) * diffuse(N)"},
    {"bssrdf(\"burley\", N, vector(1), color(0.3))", "color(0.3) * diffuse(N)"},
    {"refraction(N, 1.5)", "color(0.910503) * transparent()"},
    {"translucent(N)", "color(0.5) * diffuse(N)"},
    {"translucent_bsdf(N, color(0.8))", "color(0.4) * diffuse(N)"},
    {"thin_subsurface(N, vector(0), color(1), 0, 0.5)", "color(0.75) * diffuse(N)"},
    {"sheen_bsdf(N, color(1), 1)", "color(0.2408) * diffuse(N)"},
    {"sheen(N, 1)", "color(0.2408) * diffuse(N)"},
    {"ashikhmin_velvet(N, 1)", "color(0.2408) * diffuse(N)"},
    {"chiang_hair_bsdf(N, vector(1, 0, 0), color(1), color(1), color(1), 1.55, 0.3, 0.3, 0.3, 1, 1, 1, 0.05, color(0.25))", "color(0.18498) * diffuse(N)"},
    {"hair_chiang(N, color(0.25), 0.3, 1, 0, 0, 1.55)", "color(0.18498) * diffuse(N)"},
    {"hair_huang(N, color(0.25), 1, 0, 1.55, 1, 1, 1, 1)", "color(0.18498) * diffuse(N)"},
    {"hair_transmission(N, 0.1, 0.1, vector(1, 0, 0), 0)", "color(0.5) * diffuse(N)"},
    {"emission()", "emission()"},
    {"uniform_edf(color(2))", "color(2) * emission()"},
    {"transparent()", "transparent()"},
    {"holdout() + diffuse(N)", "diffuse(N)"},
    {"0.5*diffuse(N) + 0.5*oren_nayar(N, 0)", "diffuse(N)"},
    {"0.5*diffuse(N) + 0.5*diffuse(Ng)", "diffuse(normalize(0.5 * N + 0.5 * Ng))"},
    {"0.5*holdout() + diffuse(N)", "diffuse(N)"},
    {"layer(holdout(), diffuse(N))", "diffuse(N)"},
    {"layer(diffuse(N), holdout())", "diffuse(N)"},
    {"layer(0.3*diffuse(N), diffuse(N))", "diffuse(N)"},
};

}  // namespace

TEST_CASE("diffuse and glossy_diffuse: shared diffuse-base behaviours", "[rewrite][diffuse][glossy_diffuse]") {
    for (const char* target : {"diffuse", "glossy_diffuse"})
        for (const Behaviour& b : kShared) {
            INFO(target << ": " << b.input);
            CHECK(cl::rw::test::check_rewrites(b.input, target, b.expected) == "");
        }
}
