// Bsdf::prepare_lobe + add(frame, Prepared) (a fixed plan's lobes, made once) must give
// the entry add(frame, model, weight) gives, bit for bit: the same weight clamping,
// the same delta/pass-through/side traits, the same frame, so the same prepare, eval,
// sample and transmittance; nothing where the weight is black; and the same overflow
// count past kMaxLobes.
#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "render/bsdf.h"
#include "render/rng.h"

using namespace cl::render;

namespace {

bool same(const void* a, const void* b, size_t n) { return std::memcmp(a, b, n) == 0; }

Vec3 random_direction(Rng& rng) {
    for (;;) {
        Vec3 d(2 * rng.next() - 1, 2 * rng.next() - 1, 2 * rng.next() - 1);
        float l2 = dot(d, d);
        if (l2 > 1e-4f && l2 <= 1) return normalize(d);
    }
}

std::vector<LobeModel> models() {
    MicrofacetLobe rough;
    rough.mf = Microfacet(MicrofacetKind::GGX, 0.3f, 0.2f);
    rough.fresnel.mode = FresnelMode::Conductor;
    rough.fresnel.cond_eta = Rgb(0.2f, 0.4f, 1.3f);
    rough.fresnel.cond_k = Rgb(3.4f, 2.3f, 1.7f);
    SpecularLobe glass;
    glass.fresnel.mode = FresnelMode::Dielectric;
    glass.transmit = true;
    return {DiffuseLobe{}, TranslucentLobe{}, rough, SpecularLobe{}, glass, TransparentLobe{}};
}

}  // namespace

TEST_CASE("bsdf: a prepared lobe gives add()'s entry bit for bit", "[bsdf]") {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    const std::vector<Rgb> weights = {Rgb(0.5f, 0.25f, 1.0f), Rgb(-1.0f, 0.5f, nan), Rgb(inf, 2.0f, 0.0f),
                                      Rgb(0.0f), Rgb(-0.0f, nan, -3.0f)};
    Rng rng(11, 2);
    int added = 0, declined = 0, sampled = 0;
    for (const LobeModel& model : models())
        for (const Rgb& w : weights)
            for (int k = 0; k < 50; ++k) {
                const Frame frame(random_direction(rng));
                Bsdf a, b;
                a.clear();
                b.clear();
                a.add(frame, model, w);
                const std::optional<Bsdf::Prepared> p = Bsdf::prepare_lobe(model, w);
                if (p) b.add(frame, *p);
                REQUIRE(a.size() == b.size());
                CHECK(p.has_value() == (a.size() == 1));
                if (a.size() == 0) {
                    ++declined;
                    continue;
                }
                ++added;
                const Rgb wa = a.weight(0), wb = b.weight(0);
                CHECK(same(&wa, &wb, sizeof wa));
                CHECK(same(&a.lobe(0).frame, &b.lobe(0).frame, sizeof(Frame)));
                CHECK(a.lobe(0).model.index() == b.lobe(0).model.index());
                const Vec3 wi = random_direction(rng), wo = random_direction(rng);
                a.prepare(wi);
                b.prepare(wi);
                CHECK(a.empty() == b.empty());
                CHECK(a.has_smooth() == b.has_smooth());
                float pa = -1, pb = -2;
                const Rgb fa = a.eval(wi, wo, &pa), fb = b.eval(wi, wo, &pb);
                CHECK(same(&fa, &fb, sizeof fa));
                CHECK(same(&pa, &pb, sizeof pa));
                const Rgb ta = a.transmittance(), tb = b.transmittance();
                CHECK(same(&ta, &tb, sizeof ta));
                const Vec3 u(rng.next(), rng.next(), rng.next());
                BsdfSample sa, sb;
                const bool oka = a.sample(wi, 0.5f, u, sa), okb = b.sample(wi, 0.5f, u, sb);
                REQUIRE(oka == okb);
                if (!oka) continue;
                ++sampled;
                CHECK(same(&sa.wo, &sb.wo, sizeof(Vec3)));
                CHECK(same(&sa.weight, &sb.weight, sizeof(Rgb)));
                CHECK(same(&sa.pdf, &sb.pdf, sizeof(float)));
                CHECK(sa.delta == sb.delta);
                CHECK(sa.pass_through == sb.pass_through);
            }
    INFO(added << " added, " << declined << " declined, " << sampled << " sampled");
    CHECK(added == 6 * 3 * 50);  // the two black weights are declined
    CHECK(declined == 6 * 2 * 50);
    CHECK(sampled > added / 4);
    // Saturated and clamped as add() does.
    const std::optional<Bsdf::Prepared> huge = Bsdf::prepare_lobe(DiffuseLobe{}, Rgb(inf, -1.0f, 2.0f));
    REQUIRE(huge);
    Bsdf c;
    c.clear();
    c.add(Frame(), *huge);
    CHECK(c.weight(0).x == FLT_MAX);
    CHECK(c.weight(0).y == 0.0f);
    CHECK(c.weight(0).z == 2.0f);
}

TEST_CASE("bsdf: prepared lobes past kMaxLobes are counted as dropped", "[bsdf]") {
    const std::optional<Bsdf::Prepared> p = Bsdf::prepare_lobe(DiffuseLobe{}, Rgb(0.1f));
    REQUIRE(p);
    Bsdf b;
    b.clear();
    for (size_t i = 0; i < Bsdf::kMaxLobes + 3; ++i) b.add(Frame(), *p);
    CHECK(b.size() == Bsdf::kMaxLobes);
    CHECK(b.dropped == 3);
}
