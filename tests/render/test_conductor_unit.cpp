// A conductor of eta = 0, k = 1 (a perfect mirror, as in the env_mirror reference) has
// F = 1 at every angle: the plan gives its lobe FresnelMode::One, which skips the
// complex-IOR arithmetic per sample. Here: that the arithmetic really is exactly 1
// (all of [0.5, 1] and the extremes, FTZ/DAZ off and on, as the render threads set
// them), that the plan picks One only for that IOR, and that the mirror's sample
// weight and the rough lobe's albedo are those of the Conductor mode, bit for bit.
#include <catch2/catch.hpp>

#include <pmmintrin.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <variant>
#include <vector>

#include "render/fresnel.h"
#include "scene_util.h"

using namespace cl::render;

namespace {

// Sets FTZ and DAZ for the scope (the render threads' setting), restored after.
struct FlushToZero {
    unsigned saved = _mm_getcsr();
    explicit FlushToZero(bool on) {
        _MM_SET_FLUSH_ZERO_MODE(on ? _MM_FLUSH_ZERO_ON : _MM_FLUSH_ZERO_OFF);
        _MM_SET_DENORMALS_ZERO_MODE(on ? _MM_DENORMALS_ZERO_ON : _MM_DENORMALS_ZERO_OFF);
    }
    ~FlushToZero() { _mm_setcsr(saved); }
};

const FresnelParams& fresnel_of(const Lobe& l) {
    if (auto* s = std::get_if<SpecularLobe>(&l.model)) return s->fresnel;
    auto* m = std::get_if<MicrofacetLobe>(&l.model);
    REQUIRE(m);
    return m->fresnel;
}

}  // namespace

TEST_CASE("conductor Fresnel of eta 0, k 1 is exactly 1 at every cosine", "[fresnel]") {
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    std::vector<float> cosines = {0.0f, -0.0f, 1e-45f, 1e-38f, 1e-20f, 1e-7f, 1e-3f, 0.1f, 0.25f,
                                  0.49999997f, -0.5f, -1.0f, 1.0000001f, 2.0f, inf, -inf, nan};
    for (float c = 0.5f; c <= 1.0f; c = std::nextafter(c, 2.0f)) cosines.push_back(c);  // every float
    for (bool ftz : {false, true}) {
        FlushToZero mode(ftz);
        size_t not_one = 0;
        for (float c : cosines) {
            Rgb f = fresnel_conductor(c, Rgb(0.0f), Rgb(1.0f));
            if (!(f.x == 1.0f && f.y == 1.0f && f.z == 1.0f)) ++not_one;
            if (!(fresnel_conductor(c, 0.0f, 1.0f) == 1.0f)) ++not_one;
        }
        INFO("ftz " << ftz << ", " << cosines.size() << " cosines");
        CHECK(not_one == 0);
    }
    CHECK(conductor_is_unit(Rgb(0.0f), Rgb(1.0f)));
    CHECK(conductor_is_unit(Rgb(-0.0f), Rgb(1.0f)));
    CHECK_FALSE(conductor_is_unit(Rgb(0.0f, 0.0f, 1e-6f), Rgb(1.0f)));
    CHECK_FALSE(conductor_is_unit(Rgb(0.0f), Rgb(1.0f, 1.0f, 0.999f)));
    CHECK_FALSE(conductor_is_unit(Rgb(0.2f), Rgb(3.0f)));
    // Not 1 elsewhere, so the shortcut must not spread: eta = 0.5 already differs.
    CHECK(fresnel_conductor(0.5f, Rgb(0.5f), Rgb(1.0f)).x < 1.0f);
    CHECK(fresnel_conductor(0.5f, 0.5f, 1.0f) < 1.0f);
}

TEST_CASE("closure plan: a conductor of eta 0, k 1 gets FresnelMode::One, with the same values", "[plan]") {
    cl::test::PlanFixture f;
    auto lobe_of = [&](const std::string& expr) -> const Lobe& {
        f.plan(expr).shade(f.sp, f.scratch, f.bsdf);
        REQUIRE(f.bsdf.size() == 1);
        return f.bsdf.lobe(0);
    };
    const Lobe& mirror = lobe_of(R"(conductor_bsdf(N, vector(0), 0, 0, color(0), color(1), "ggx"))");
    REQUIRE(std::holds_alternative<SpecularLobe>(mirror.model));
    CHECK(fresnel_of(mirror).mode == FresnelMode::One);
    // Its sample: the reflected direction with weight exactly 1, as F = 1 gave before.
    const Vec3 wi = normalize(Vec3(0.3f, -0.2f, 0.9f));
    LobeSample s;
    REQUIRE(std::get<SpecularLobe>(mirror.model).sample(wi, Vec3(0.5f), s));
    CHECK(s.weight.x == 1.0f);
    CHECK(s.weight.y == 1.0f);
    CHECK(s.weight.z == 1.0f);
    CHECK(s.wo.z == wi.z);

    // Rough: the same mode, and the albedo bit for bit that of the Conductor mode.
    const Lobe& rough = lobe_of(R"(conductor_bsdf(N, vector(0), 0.3, 0.3, color(0), color(1), "ggx"))");
    REQUIRE(std::holds_alternative<MicrofacetLobe>(rough.model));
    CHECK(fresnel_of(rough).mode == FresnelMode::One);
    MicrofacetLobe as_conductor = std::get<MicrofacetLobe>(rough.model);
    as_conductor.fresnel.mode = FresnelMode::Conductor;
    for (float z : {1.0f, 0.7f, 0.2f, 1e-3f}) {
        const Vec3 v = normalize(Vec3(std::sqrt(1 - z * z), 0.0f, z));
        Rgb a = std::get<MicrofacetLobe>(rough.model).albedo(v), b = as_conductor.albedo(v);
        CHECK(std::memcmp(&a, &b, sizeof a) == 0);
        const Vec3 wo = normalize(Vec3(-0.4f, 0.1f, 0.8f));
        Rgb fa = std::get<MicrofacetLobe>(rough.model).eval(v, wo), fb = as_conductor.eval(v, wo);
        CHECK(fa.x > 0.0f);
        CHECK(std::memcmp(&fa, &fb, sizeof fa) == 0);
    }

    // Any other IOR keeps the complex-IOR Fresnel.
    const Lobe& gold = lobe_of(R"(conductor_bsdf(N, vector(0), 0, 0, color(0.2), color(3), "ggx"))");
    CHECK(fresnel_of(gold).mode == FresnelMode::Conductor);
    const Lobe& near = lobe_of(R"(conductor_bsdf(N, vector(0), 0, 0, color(0), color(1, 1, 0.5), "ggx"))");
    CHECK(fresnel_of(near).mode == FresnelMode::Conductor);
}
