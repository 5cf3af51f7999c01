// The rule sets' albedo formulas against the path tracer's own lobes: a lobe that a
// target turns into a Lambertian must keep its white-sky albedo (the cosine-weighted
// average of its directional albedo, what it reflects under uniform light), here read
// from the tracer's albedo tables (albedo_table.h, ~0.3 % accurate). The rules are
// plain text that a TD can edit; this holds their physics to the renderer's, so a
// refit against a different masking or lobe form fails here.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <utility>

#include "../rewrite/rewrite_check.h"
#include "render/albedo_table.h"
#include "render/fresnel.h"
#include "render/lobe.h"
#include "render/rng.h"

using namespace cl;
using render::AlbedoTableId;

namespace {

// The cosine-weighted average of the table's directional albedo at `param`.
double white_sky(AlbedoTableId id, float param) {
    constexpr int kSteps = 4000;
    double sum = 0;
    for (int i = 0; i < kSteps; ++i) {
        const double mu = (i + 0.5) / kSteps;
        sum += render::tabulated_albedo(id, float(mu), param) * 2 * mu / kSteps;
    }
    return sum;
}

// The constant albedo (base colour) `target` gives `closure`: its form's first field.
float diffuse_albedo(const std::string& closure, const char* target) {
    auto o = rw::test::rewrite_text(closure, target);
    INFO(closure << " to " << target << ": " << o.error);
    REQUIRE(o.error.empty());
    REQUIRE((o.form.name == "Diffuse" || o.form.name == "Surface"));
    float v[3] = {0, 0, 0};
    REQUIRE(o.material->const_value(o.form.fields[0].term, v));
    return v[0];
}

struct Fit {
    const char* lobe;
    AlbedoTableId table;
    // The closure at parameter p and the table's parameter for it.
    std::string (*closure)(float p);
    float (*table_param)(float p);
    std::initializer_list<float> params;
    double rel_tol;
    bool diffuse_only;  // the other targets keep the lobe glossy
};

std::string str(float p) { return std::to_string(p); }

const Fit kFits[] = {
    {"oren_nayar (Fujii)", AlbedoTableId::OrenNayar, [](float s) { return "oren_nayar(N, " + str(s) + ")"; },
     [](float s) { return s / (1 + s); }, {0.1f, 0.25f, 0.5f, 1, 2, 4, 10}, 0.01, false},
    {"oren_nayar_diffuse_bsdf", AlbedoTableId::MxOrenNayar,
     [](float r) { return "oren_nayar_diffuse_bsdf(N, color(1), " + str(r) + ")"; }, [](float r) { return r; },
     {0.1f, 0.25f, 0.5f, 0.75f, 1}, 0.01, false},
    {"burley_diffuse_bsdf", AlbedoTableId::Burley,
     [](float r) { return "burley_diffuse_bsdf(N, color(1), " + str(r) + ")"; }, [](float r) { return r; },
     {0, 0.25f, 0.5f, 0.75f, 1}, 0.01, false},
    {"sheen_bsdf", AlbedoTableId::Sheen, [](float r) { return "sheen_bsdf(N, color(1), " + str(r) + ")"; },
     [](float r) { return r; }, {0.05f, 0.1f, 0.2f, 0.3f, 0.5f, 0.7f, 1}, 0.025, false},
    // F = 1 exactly (f0 = f90 = 1): the albedo is the GGX average alone.
    {"GGX, F = 1", AlbedoTableId::GGX,
     [](float a) {
         return "generalized_schlick_bsdf(N, vector(0), color(1), color(0), " + str(a) + ", " + str(a) +
                ", color(1), color(1), 5, \"ggx\")";
     },
     [](float a) { return std::sqrt(a); }, {0.05f, 0.1f, 0.2f, 0.3f, 0.5f, 0.7f, 1}, 0.01, true},
};

}  // namespace

TEST_CASE("rule albedo fits: white-sky albedo of the path tracer's lobes", "[render][rules]") {
    // Each rule file carries its own copy of the formulas: all three are held to them.
    for (const char* target : {"diffuse", "glossy_diffuse", "metallic_roughness"})
        for (const Fit& f : kFits) {
            if (f.diffuse_only && std::string(target) != "diffuse") continue;
            for (float p : f.params) {
                const double want = white_sky(f.table, f.table_param(p));
                const double got = diffuse_albedo(f.closure(p), target);
                INFO(target << ": " << f.lobe << " at " << p << ": rule " << got << ", tracer " << want);
                CHECK(std::abs(got - want) <= f.rel_tol * want);
            }
        }
}

TEST_CASE("rule albedo fits: a smooth conductor keeps the tracer's Fresnel average", "[render][rules]") {
    // At alpha 0 the GGX factor is 1, so the diffuse albedo is the rule's Fresnel average
    // alone; the tracer's exact complex-IOR Fresnel, cosine-weighted over the hemisphere.
    const float nk[][2] = {{0.143f, 3.983f}, {0.374f, 2.385f}, {1.442f, 1.603f}, {0.155f, 3.6f}, {1.5f, 7.6f},
                           {2.9f, 3.0f},     {3.2f, 3.3f},     {1.5f, 0},       {3, 0.5f},     {0.05f, 1}};
    for (const auto& c : nk) {
        double want = 0;
        constexpr int kSteps = 20000;
        for (int i = 0; i < kSteps; ++i) {
            const double mu = (i + 0.5) / kSteps;
            want += render::fresnel_conductor(float(mu), c[0], c[1]) * 2 * mu / kSteps;
        }
        const std::string closure = "conductor_bsdf(N, vector(0), 0, 0, color(" + str(c[0]) + "), color(" + str(c[1]) +
                                    "), \"ggx\")";
        const double got = diffuse_albedo(closure, "diffuse");
        INFO("n " << c[0] << " k " << c[1] << ": rule " << got << ", tracer " << want);
        CHECK(std::abs(got - want) <= 0.002 * want);
    }
}

namespace {

// White-sky albedo of a GGX lobe of the tracer, by stratified Monte Carlo over the
// cosine-weighted hemisphere of incident directions (~0.2 % noise).
double lobe_white_sky(const render::MicrofacetLobe& m) {
    constexpr int kMu = 48, kStrata = 32;
    render::Rng rng(2017, 3);
    double sum = 0;
    for (int i = 0; i < kMu; ++i) {
        const double mu = (i + 0.5) / kMu;
        const render::Vec3 wi(float(std::sqrt(1 - mu * mu)), 0.0f, float(mu));
        double e = 0;
        for (int a = 0; a < kStrata; ++a)
            for (int b = 0; b < kStrata; ++b) {
                const render::Vec3 u((a + rng.next()) / kStrata, (b + rng.next()) / kStrata, rng.next());
                render::LobeSample s;
                if (m.sample(wi, u, s) && render::is_finite(s.weight)) e += s.weight.x;
            }
        sum += e / (kStrata * kStrata) * 2 * mu / kMu;
    }
    return sum;
}

render::MicrofacetLobe ggx_lobe(float alpha) {
    render::MicrofacetLobe m;
    m.mf = render::Microfacet(render::MicrofacetKind::GGX, alpha, alpha);
    return m;
}

// The first field of the normal form `target` gives `closure`, a constant.
float first_field(const std::string& closure, const char* target, const char* form) {
    auto o = rw::test::rewrite_text(closure, target);
    INFO(closure << " to " << target << ": " << o.error);
    REQUIRE(o.error.empty());
    REQUIRE(o.form.name == form);
    float v[3] = {0, 0, 0};
    REQUIRE(o.material->const_value(o.form.fields[0].term, v));
    return v[0];
}

}  // namespace

TEST_CASE("rule albedo fits: a rough conductor keeps the tracer's rough conductor albedo", "[render][rules]") {
    // Metals, a channel each (n, k): gold's red, green and blue, silver, aluminium, iron,
    // chrome. The product Favg Eavg used before was 6-10 % high for gold's blue at alpha
    // 0.3-1, and the conductor's own F0 as a Schlick f0 up to 5 % high in energy for iron
    // and chrome: both fail the 2.5 % below.
    const float nk[][2] = {{0.143f, 3.983f}, {0.374f, 2.385f}, {1.442f, 1.603f}, {0.155f, 3.6f},
                           {1.5f, 7.6f},     {2.9f, 3.0f},     {3.2f, 3.3f}};
    for (const auto& c : nk)
        for (float alpha : {0.1f, 0.3f, 0.6f, 1.0f}) {
            render::MicrofacetLobe cond = ggx_lobe(alpha);
            cond.fresnel.mode = render::FresnelMode::Conductor;
            cond.fresnel.cond_eta = render::Rgb(c[0]);
            cond.fresnel.cond_k = render::Rgb(c[1]);
            const double want = lobe_white_sky(cond);
            const std::string closure = "conductor_bsdf(N, vector(0), " + str(alpha) + ", " + str(alpha) + ", color(" +
                                        str(c[0]) + "), color(" + str(c[1]) + "), \"ggx\")";
            INFO("n " << c[0] << " k " << c[1] << " alpha " << alpha << ": tracer " << want);
            // The diffuse target: its albedo.
            const double diffuse = diffuse_albedo(closure, "diffuse");
            CHECK(std::abs(diffuse - want) <= 0.025 * want);
            // The glossy targets: the white-sky albedo of the Schlick lobe they realise.
            for (auto [target, form] : {std::pair{"glossy_diffuse", "GlossyDiffuse"}, std::pair{"metallic_roughness", "Surface"}}) {
                render::MicrofacetLobe schlick = ggx_lobe(alpha);
                schlick.fresnel.mode = render::FresnelMode::Schlick;
                schlick.fresnel.f0 = render::Rgb(first_field(closure, target, form));
                schlick.fresnel.f90 = render::Rgb(1.0f);
                const double got = lobe_white_sky(schlick);
                INFO(target << ": Schlick f0 " << schlick.fresnel.f0.x << " reflects " << got);
                CHECK(std::abs(got - want) <= 0.025 * want);
            }
        }
}
