// The rule sets' albedo formulas against the path tracer's own lobes: a lobe that a
// target turns into a Lambertian must keep its white-sky albedo (the cosine-weighted
// average of its directional albedo, what it reflects under uniform light), here read
// from the tracer's albedo tables (albedo_table.h, ~0.3 % accurate). The rules are
// plain text that a TD can edit; this holds their physics to the renderer's, so a
// refit against a different masking or lobe form fails here.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "../rewrite/rewrite_check.h"
#include "render/albedo_table.h"
#include "render/fresnel.h"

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
