// The one-lobe fast paths of Bsdf (bsdf.h) and what the integrator relies on to skip
// random numbers:
//  - Rng::skip<N>() leaves the stream where N draws would;
//  - Bsdf::sample_reads() names every random number a lone lobe's sample reads: the
//    others set to NaN change no sample, bit for bit;
//  - a lone lobe's inline sample and eval (model known statically) equal the lobe's
//    dispatched operations through the one-lobe arithmetic;
//  - the perfect mirror's inline sample (FresnelMode::One) equals the general path's
//    (a conductor with eta 0, k 1 has F = 1 exactly, test_conductor_unit.cpp).
#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>

#include "lobe_catalog.h"
#include "render/bsdf.h"
#include "render/rng.h"

using namespace cl::render;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

bool same_bits(Vec3 a, Vec3 b) { return std::memcmp(&a, &b, sizeof a) == 0; }

Vec3 random_direction(Rng& rng) {
    for (;;) {
        Vec3 d(2 * rng.next() - 1, 2 * rng.next() - 1, 2 * rng.next() - 1);
        float l2 = dot(d, d);
        if (l2 > 1e-4f && l2 <= 1) return normalize(d);
    }
}

// Two samples are the same: both fail, or the same direction, weight, pdf and flags.
void check_same(bool ok_a, const BsdfSample& a, bool ok_b, const BsdfSample& b) {
    REQUIRE(ok_a == ok_b);
    if (!ok_a) return;
    CHECK(same_bits(a.wo, b.wo));
    CHECK(same_bits(a.weight, b.weight));
    CHECK(std::memcmp(&a.pdf, &b.pdf, sizeof a.pdf) == 0);
    CHECK(a.eta == b.eta);
    CHECK(a.delta == b.delta);
    CHECK(a.pass_through == b.pass_through);
}

Bsdf lone(const Frame& frame, const LobeModel& model, Rgb weight) {
    Bsdf b;
    b.clear();
    b.add(frame, model, weight);
    return b;
}

SpecularLobe perfect_mirror(FresnelMode mode) {
    SpecularLobe m;
    m.fresnel.mode = mode;
    m.fresnel.cond_eta = Rgb(0.0f);
    m.fresnel.cond_k = Rgb(1.0f);
    m.refl_tint = Rgb(0.9f, 0.5f, 0.25f);
    return m;
}

}  // namespace

TEST_CASE("rng: skip<N> leaves the stream where N draws would", "[rng]") {
    for (uint64_t seed : {0ull, 1ull, 12345ull, 0xdeadbeefcafeull})
        for (uint64_t stream : {0ull, 7ull, 99ull}) {
            Rng a(seed, stream), b(seed, stream);
            a.next();
            b.next();
            a.skip<0>();
            CHECK(a.next() == b.next());
            a.skip<1>();
            b.next();
            CHECK(a.next() == b.next());
            a.skip<4>();
            for (int k = 0; k < 4; ++k) b.next();
            CHECK(a.next() == b.next());
            a.skip<6>();
            for (int k = 0; k < 6; ++k) b.next();
            for (int k = 0; k < 3; ++k) CHECK(a.next_u32() == b.next_u32());
        }
}

TEST_CASE("bsdf: sample_reads names what each lone model reads", "[bsdf]") {
    const Frame frame(Vec3(0, 0, 1));
    const Rgb w(0.5f);
    CHECK(lone(frame, DiffuseLobe{}, w).sample_reads() == (Bsdf::kReadsUx | Bsdf::kReadsUy));
    CHECK(lone(frame, perfect_mirror(FresnelMode::One), w).sample_reads() == 0);
    CHECK(lone(frame, perfect_mirror(FresnelMode::Conductor), w).sample_reads() == 0);
    CHECK(lone(frame, TransparentLobe{}, w).sample_reads() == 0);
    SpecularLobe glass;
    glass.fresnel.mode = FresnelMode::Dielectric;
    glass.transmit = true;
    CHECK(lone(frame, glass, w).sample_reads() == Bsdf::kReadsUz);
    CHECK(lone(frame, MicrofacetLobe{}, w).sample_reads() == Bsdf::kReadsU);
    CHECK(lone(frame, OrenNayarLobe{0.3f, false}, w).sample_reads() == Bsdf::kReadsU);
    Bsdf two = lone(frame, DiffuseLobe{}, w);
    two.add(frame, perfect_mirror(FresnelMode::One), w);
    CHECK(two.sample_reads() == Bsdf::kReadsAll);
    Bsdf none;
    none.clear();
    CHECK(none.sample_reads() == Bsdf::kReadsAll);
}

TEST_CASE("bsdf: unread random numbers change no lone-lobe sample, and the inline paths equal the dispatched ones",
          "[bsdf]") {
    std::vector<cl::test::NamedLobe> lobes = cl::test::lobe_catalog(0.3f, 1.5f);
    lobes.push_back({"perfect_mirror", perfect_mirror(FresnelMode::One)});
    SpecularLobe mirror_low_ior = perfect_mirror(FresnelMode::One);
    mirror_low_ior.fresnel.eta = 0.5f;  // the general path's total-internal-reflection test runs
    lobes.push_back({"perfect_mirror_eta_0.5", mirror_low_ior});
    SpecularLobe no_reflect = perfect_mirror(FresnelMode::One);
    no_reflect.reflect = false;
    lobes.push_back({"mirror_without_reflection", no_reflect});
    Rng rng(21, 4);
    for (const cl::test::NamedLobe& nl : lobes) {
        INFO(nl.name);
        int sampled = 0;
        for (int k = 0; k < 400; ++k) {
            const Frame frame(random_direction(rng));
            const Rgb weight(0.25f + rng.next(), rng.next() + 1e-3f, 2.0f * rng.next() + 1e-3f);
            Bsdf prepared = lone(frame, nl.model, weight);
            REQUIRE(prepared.size() == 1);
            const Vec3 wi = random_direction(rng), wo = random_direction(rng);
            prepared.prepare(wi);
            const uint8_t reads = prepared.sample_reads();
            CHECK((reads & Bsdf::kReadsSelect) == 0);  // one lobe: no selection number

            const float us = rng.next();
            const Vec3 u(rng.next(), rng.next(), rng.next());
            const Vec3 u_nan((reads & Bsdf::kReadsUx) ? u.x : kNaN, (reads & Bsdf::kReadsUy) ? u.y : kNaN,
                             (reads & Bsdf::kReadsUz) ? u.z : kNaN);
            BsdfSample s, s_nan;
            const bool ok = prepared.sample(wi, us, u, s);
            const bool ok_nan = prepared.sample(wi, kNaN, u_nan, s_nan);
            check_same(ok, s, ok_nan, s_nan);
            sampled += ok;

            // The dispatched lobe through the one-lobe arithmetic (Bsdf::sample_one).
            const Lobe& lobe = prepared.lobe(0);
            LobeSample ls;
            bool ok_ref = !prepared.empty() && lobe.sample(wi, u, ls);
            BsdfSample ref;
            if (ok_ref) {
                ref.wo = ls.wo;
                ref.eta = ls.eta;
                ref.delta = ls.delta;
                ref.pass_through = ls.pass_through;
                ref.pdf = ls.delta ? 0.0f : ls.pdf;
                if (!ls.delta && !(ref.pdf > 0)) ok_ref = false;
                ref.weight = weight * ls.weight;
                for (int c = 0; c < 3; ++c)
                    if (!(ref.weight[c] <= FLT_MAX)) ref.weight[c] = std::isnan(ref.weight[c]) ? 0.0f : FLT_MAX;
                ok_ref = ok_ref && is_finite(ref.weight);
            }
            check_same(ok, s, ok_ref, ref);

            // eval: 0 + weight x value; the pdf where the lobe can be chosen.
            float pdf = -1, lobe_pdf = -1;
            const Rgb f = prepared.eval(wi, wo, &pdf);
            if (lobe.is_delta()) {
                CHECK(same_bits(f, Rgb(0.0f)));
                CHECK(pdf == 0.0f);
            } else {
                const Rgb value = lobe.eval_pdf(wi, wo, &lobe_pdf);
                CHECK(same_bits(f, Rgb(0.0f) + weight * value));
                CHECK(pdf == (prepared.has_smooth() ? 0.0f + 1.0f * lobe_pdf : 0.0f));
            }
        }
        if (nl.name != "mirror_without_reflection") CHECK(sampled > 50);
    }
}

TEST_CASE("specular: the perfect mirror's inline sample equals the general path's", "[bsdf][specular]") {
    // FresnelMode::One takes the inline path; Conductor with eta 0, k 1 (F = 1 exactly)
    // the general one. Edge viewers: grazing (z = 0 and -0), below, straight on.
    for (float eta : {1.5f, 0.5f, 1.0f}) {
        SpecularLobe a = perfect_mirror(FresnelMode::One), b = perfect_mirror(FresnelMode::Conductor);
        a.fresnel.eta = b.fresnel.eta = eta;
        Rng rng(8, 1);
        std::vector<Vec3> views = {Vec3(1, 0, 0), Vec3(0.6f, 0.8f, -0.0f), Vec3(0, 0, 1), Vec3(0, 0.6f, -0.8f),
                                   Vec3(kNaN, 0, 0.5f)};
        for (int k = 0; k < 2000; ++k) views.push_back(random_direction(rng));
        int reflected = 0;
        for (const Vec3& wi : views) {
            LobeSample sa, sb;
            const Vec3 u(rng.next(), rng.next(), rng.next());
            const bool oka = a.sample(wi, u, sa), okb = b.sample(wi, u, sb);
            REQUIRE(oka == okb);
            if (!oka) continue;
            ++reflected;
            CHECK(same_bits(sa.wo, sb.wo));
            CHECK(same_bits(sa.weight, sb.weight));
            CHECK(sa.pdf == sb.pdf);
            CHECK(sa.eta == sb.eta);
            CHECK(sa.delta == sb.delta);
        }
        CHECK(reflected > 900);
    }
}
