// A lone diffuse lobe takes Bsdf's inline one-lobe path (bsdf.h): it must give, bit
// for bit, what the lobe's own dispatched operations give through the one-lobe
// arithmetic of the mixture (sums from 0, selection 1 where the viewer is above, 0
// below), for viewers on both sides.
#include <catch2/catch.hpp>

#include <array>
#include <cfloat>

#include "render/bsdf.h"
#include "render/rng.h"

using namespace cl::render;

namespace {

std::array<float, 3> bits(Vec3 v) { return {v.x, v.y, v.z}; }

Vec3 random_direction(Rng& rng) {
    for (;;) {
        Vec3 d(2 * rng.next() - 1, 2 * rng.next() - 1, 2 * rng.next() - 1);
        float l2 = dot(d, d);
        if (l2 > 1e-4f && l2 <= 1) return normalize(d);
    }
}

}  // namespace

TEST_CASE("bsdf: a lone diffuse lobe's inline eval and sample equal the lobe's own", "[bsdf][diffuse]") {
    Rng rng(5, 3);
    int above = 0, below = 0;
    for (int k = 0; k < 2000; ++k) {
        const Frame frame(random_direction(rng));
        const Rgb weight(0.25f + rng.next(), rng.next(), 2.0f * rng.next());
        const Lobe lobe{frame, DiffuseLobe{}};
        Bsdf bsdf;
        bsdf.clear();
        bsdf.add(lobe, weight);
        REQUIRE(bsdf.size() == 1);
        const Vec3 wi = random_direction(rng), wo = random_direction(rng);
        bsdf.prepare(wi);
        const bool viewer_above = dot(wi, frame.n) > 0;
        (viewer_above ? above : below)++;
        CHECK(bsdf.has_smooth() == viewer_above);

        // eval: weight x the lobe's value; the pdf only where the lobe can be chosen.
        float pdf = -1, lobe_pdf = -1;
        const Rgb f = bsdf.eval(wi, wo, &pdf);
        const Rgb value = lobe.eval_pdf(wi, wo, &lobe_pdf);
        CHECK(bits(f) == bits(Rgb(0.0f) + weight * value));
        CHECK(pdf == (viewer_above ? 0.0f + lobe_pdf : 0.0f));
        if (viewer_above && dot(wo, frame.n) > 0) {
            CHECK(f.x > 0);
            CHECK(pdf > 0);
        }

        // sample: the lobe's direction, its pdf, weight x the lobe's weight.
        const Vec3 u(rng.next(), rng.next(), rng.next());
        BsdfSample s;
        LobeSample ls;
        const bool ok = bsdf.sample(wi, rng.next(), u, s);
        const bool lobe_ok = lobe.sample(wi, u, ls);
        REQUIRE(ok == (viewer_above && lobe_ok));
        if (!ok) continue;
        CHECK(bits(s.wo) == bits(ls.wo));
        CHECK(s.pdf == ls.pdf);
        CHECK(bits(s.weight) == bits(weight * ls.weight));
        CHECK_FALSE(s.delta);
        CHECK_FALSE(s.pass_through);
        CHECK(s.eta == 1.0f);
        CHECK(dot(s.wo, frame.n) > 0);
    }
    CHECK(above > 500);
    CHECK(below > 500);
}

TEST_CASE("bsdf: a lone diffuse lobe saturates huge weights as the mixture does", "[bsdf][diffuse]") {
    const Frame frame(Vec3(0, 0, 1));
    Bsdf bsdf;
    bsdf.clear();
    bsdf.add(Lobe{frame, DiffuseLobe{}}, Rgb(FLT_MAX, 1.0f, 0.0f));
    const Vec3 wi = normalize(Vec3(0.2f, 0.1f, 1.0f)), wo = normalize(Vec3(-0.3f, 0.2f, 1.0f));
    bsdf.prepare(wi);
    float pdf = 0;
    const Rgb f = bsdf.eval(wi, wo, &pdf);
    CHECK(f.x <= FLT_MAX);  // FLT_MAX x cos/pi stays finite; never Inf
    CHECK(f.y == wo.z * kInvPi);
    CHECK(f.z == 0.0f);
    CHECK(pdf == wo.z * kInvPi);
    BsdfSample s;
    REQUIRE(bsdf.sample(wi, 0.5f, Vec3(0.3f, 0.7f, 0.1f), s));
    CHECK(s.weight.x == FLT_MAX);
    CHECK(s.weight.y == 1.0f);
    CHECK(s.weight.z == 0.0f);
}
