// The noise family: OSL ranges, determinism, continuity, periodicity and the
// lattice properties of cell noise.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <iterator>
#include <random>
#include <string>

#include "eval/noise.h"
#include "eval_test_util.h"

using namespace cl;
using namespace cl::eval;

namespace {

using Range = test::RangeStats;

// Cell noise over +-50 has only 100 cells in 1D, so its mean needs a wider domain.
Range sample(NoiseKind k, int dims, uint32_t seed = 0, size_t n = 40000) {
    const float w = k == NoiseKind::Cell ? 50000.0f : 50.0f;
    return test::sample_range([&](const float* p) { return noise1(k, dims, p, nullptr, false, seed); }, n, w,
                              uint32_t(1234 + dims));
}

}  // namespace

TEST_CASE("noise kinds have OSL's ranges and means", "[eval][noise]") {
    for (int dims = 1; dims <= 4; ++dims) {
        INFO("dims " << dims);
        Range sp = sample(NoiseKind::Perlin, dims);
        CHECK(sp.lo >= -1.0f);
        CHECK(sp.hi <= 1.0f);
        CHECK(sp.hi - sp.lo > 1.0f);  // the range is actually used
        CHECK(std::fabs(sp.mean()) < 0.03);
        Range up = sample(NoiseKind::UPerlin, dims);
        CHECK(up.lo >= 0.0f);
        CHECK(up.hi <= 1.0f);
        CHECK(std::fabs(up.mean() - 0.5) < 0.02);
        Range ss = sample(NoiseKind::Simplex, dims);
        CHECK(ss.lo >= -1.0f);
        CHECK(ss.hi <= 1.0f);
        CHECK(ss.hi - ss.lo > 1.0f);
        CHECK(std::fabs(ss.mean()) < 0.03);
        Range us = sample(NoiseKind::USimplex, dims);
        CHECK(us.lo >= 0.0f);
        CHECK(us.hi <= 1.0f);
        Range c = sample(NoiseKind::Cell, dims);
        CHECK(c.lo >= 0.0f);
        CHECK(c.hi < 1.0f);
        CHECK(std::fabs(c.mean() - 0.5) < 0.02);
        Range h = sample(NoiseKind::Hash, dims);
        CHECK(h.lo >= 0.0f);
        CHECK(h.hi < 1.0f);
        CHECK(std::fabs(h.mean() - 0.5) < 0.02);
    }
}

TEST_CASE("gradient noise is zero on the lattice and continuous", "[eval][noise]") {
    for (int dims = 1; dims <= 4; ++dims) {
        float p[4] = {3, -7, 11, 2};
        CHECK(noise1(NoiseKind::Perlin, dims, p, nullptr, false, 0) == 0.0f);
        CHECK(noise1(NoiseKind::UPerlin, dims, p, nullptr, false, 0) == 0.5f);
        // Small steps give small changes (Lipschitz bound well under 10 per unit).
        std::mt19937 rng(dims);
        std::uniform_real_distribution<float> d(-20.0f, 20.0f);
        for (int i = 0; i < 2000; ++i) {
            float a[4] = {d(rng), d(rng), d(rng), d(rng)}, b[4];
            for (int j = 0; j < 4; ++j) b[j] = a[j] + 1e-3f;
            for (NoiseKind k : {NoiseKind::Perlin, NoiseKind::Simplex}) {
                float x = noise1(k, dims, a, nullptr, false, 0), y = noise1(k, dims, b, nullptr, false, 0);
                REQUIRE(std::fabs(x - y) < 0.02f);
            }
        }
    }
}

TEST_CASE("cell noise is constant on each lattice cell and differs between cells", "[eval][noise]") {
    float a[3] = {2.1f, 5.5f, -0.3f}, b[3] = {2.9f, 5.01f, -0.99f}, c[3] = {3.1f, 5.5f, -0.3f};
    CHECK(noise1(NoiseKind::Cell, 3, a, nullptr, false, 0) == noise1(NoiseKind::Cell, 3, b, nullptr, false, 0));
    CHECK(noise1(NoiseKind::Cell, 3, a, nullptr, false, 0) != noise1(NoiseKind::Cell, 3, c, nullptr, false, 0));
    // hash noise changes with any bit of the input
    float d[3] = {2.1f, 5.5f, std::nextafter(-0.3f, 0.0f)};
    CHECK(noise1(NoiseKind::Hash, 3, a, nullptr, false, 0) != noise1(NoiseKind::Hash, 3, d, nullptr, false, 0));
    // triple channels use different seeds
    CHECK(noise1(NoiseKind::Cell, 3, a, nullptr, false, 0) != noise1(NoiseKind::Cell, 3, a, nullptr, false, 1));
}

TEST_CASE("periodic noise repeats with its period, for every kind", "[eval][noise]") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> d(-10.0f, 10.0f);
    for (int dims = 1; dims <= 4; ++dims)
        for (NoiseKind k : {NoiseKind::Perlin, NoiseKind::UPerlin, NoiseKind::Simplex, NoiseKind::USimplex,
                            NoiseKind::Cell, NoiseKind::Hash, NoiseKind::Gabor}) {
            if (k == NoiseKind::Gabor && dims == 4) continue;  // gabor has at most 3 dimensions
            INFO("kind " << noise_kind_name(k) << ", dims " << dims);
            float per[4] = {4, 3, 5, 2};
            const int count = k == NoiseKind::Gabor ? 60 : 500;
            for (int i = 0; i < count; ++i) {
                float a[4] = {d(rng), d(rng), d(rng), d(rng)}, b[4];
                // Hash noise hashes the wrapped float bits: exactly representable points.
                if (k == NoiseKind::Hash)
                    for (float& x : a) x = std::round(x * 8.0f) / 8.0f;
                for (int j = 0; j < 4; ++j) b[j] = a[j] + per[j] * float(1 + i % 3);
                float x = noise1(k, dims, a, per, true, 0), y = noise1(k, dims, b, per, true, 0);
                REQUIRE(x == Approx(y).margin(k == NoiseKind::Gabor ? 1e-4 : 2e-5));
            }
        }
}

TEST_CASE("periodic simplex noise keeps the range and is continuous across the wrap", "[eval][noise]") {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> d(-6.0f, 6.0f);
    float per[4] = {3, 3, 3, 3};
    for (int dims = 1; dims <= 4; ++dims) {
        Range r;
        for (int i = 0; i < 4000; ++i) {
            float a[4] = {d(rng), d(rng), d(rng), d(rng)}, b[4];
            r.add(noise1(NoiseKind::Simplex, dims, a, per, true, 0));
            // Across the wrap point (x = 3): small steps, small changes.
            for (int j = 0; j < 4; ++j) a[j] = 3.0f - 5e-4f, b[j] = 3.0f + 5e-4f;
            a[0] += float(i % 7) * 0.1f, b[0] += float(i % 7) * 0.1f;
            REQUIRE(std::fabs(noise1(NoiseKind::Simplex, dims, a, per, true, 0) -
                              noise1(NoiseKind::Simplex, dims, b, per, true, 0)) < 0.02f);
        }
        CHECK(r.lo >= -1.0f);
        CHECK(r.hi <= 1.0f);
        CHECK(r.hi - r.lo > 0.8f);  // the blend keeps the contrast
        CHECK(std::fabs(r.mean()) < 0.05);
    }
}

TEST_CASE("noise() calls in a material evaluate like the scalar functions", "[eval][noise]") {
    Material m;
    TermId P = m.global(GlobalId::P), u = m.global(GlobalId::u), v = m.global(GlobalId::v);
    std::vector<TermId> roots = {
        m.call(Fn::Noise, Type::Float, {P}),                                     // uperlin 3D
        m.call(Fn::Noise, Type::Float, {m.const_string("perlin"), P, u}),        // signed 4D
        m.call(Fn::Snoise, Type::Float, {u, v}),                                 // signed 2D
        m.call(Fn::Noise, Type::Color, {m.const_string("simplex"), P}),          // triple result
        m.call(Fn::Cellnoise, Type::Float, {u}),                                 // 1D cell
        m.call(Fn::Pnoise, Type::Float, {P, m.const_triple(Type::Vector, 2, 3, 4)}),
        m.call(Fn::Hashnoise, Type::Float, {P, u}),
        m.call(Fn::Noise, Type::Float, {m.const_string("usimplex"), u}),
    };
    const size_t n = 300;
    const test::RandomLanes lanes(n, 3, -8.0f, 8.0f);
    const std::vector<float>& us = lanes.u;
    const std::vector<float>& vs = lanes.v;
    const std::vector<float>(&P3)[3] = lanes.P;
    const Inputs& in = lanes.in;
    auto out = test::run_roots(m, roots, in);
    for (size_t i = 0; i < n; ++i) {
        float p[4] = {P3[0][i], P3[1][i], P3[2][i], us[i]}, uv[2] = {us[i], vs[i]}, per[3] = {2, 3, 4};
        REQUIRE(out[0][0][i] == noise1(NoiseKind::UPerlin, 3, p, nullptr, false, 0));
        REQUIRE(out[1][0][i] == noise1(NoiseKind::Perlin, 4, p, nullptr, false, 0));
        REQUIRE(out[2][0][i] == noise1(NoiseKind::Perlin, 2, uv, nullptr, false, 0));
        for (uint32_t c = 0; c < 3; ++c) REQUIRE(out[3][c][i] == noise1(NoiseKind::Simplex, 3, p, nullptr, false, c));
        REQUIRE(out[4][0][i] == noise1(NoiseKind::Cell, 1, uv, nullptr, false, 0));
        REQUIRE(out[5][0][i] == noise1(NoiseKind::UPerlin, 3, p, per, true, 0));
        REQUIRE(out[6][0][i] == noise1(NoiseKind::Hash, 4, p, nullptr, false, 0));
        REQUIRE(out[7][0][i] == noise1(NoiseKind::USimplex, 1, uv, nullptr, false, 0));
    }
    // Determinism: the same inputs give the same bits on a second run.
    auto again = test::run_roots(m, roots, in);
    CHECK(again == out);
}

TEST_CASE("unknown noise names and misplaced noise options are errors with the location", "[eval][noise]") {
    Material m;
    m.source_path = "n.osl";
    SourceLoc at{1, 4, 9};
    TermId P = m.global(GlobalId::P);
    auto refused = [&](TermId t, const char* what) {
        std::vector<TermId> roots = {t};
        REQUIRE_THROWS_WITH(Program::compile(m, roots), Catch::Contains("n.osl:4:9: error: ") && Catch::Contains(what));
    };
    refused(m.call(Fn::Noise, Type::Float, {m.const_string("worley", at), P}, at), "unknown noise type 'worley'");
    refused(m.call(Fn::Noise, Type::Float, {m.const_string("perlin", at), P, m.const_string("bandwidth", at),
                                            m.const_float(2)}, at),
            "'perlin' noise takes no options");
    refused(m.call(Fn::Noise, Type::Float, {m.const_string("gabor", at), P, m.const_string("impulses", at),
                                            m.global(GlobalId::u)}, at),
            "noise option 'impulses' needs a constant number");
    refused(m.call(Fn::Noise, Type::Float, {m.const_string("gabor", at), P, m.const_string("octaves", at),
                                            m.const_float(2)}, at),
            "unknown noise option 'octaves'");
    refused(m.call(Fn::Noise, Type::Float, {m.const_string("gabor", at), P, m.global(GlobalId::u)}, at),
            "gabor noise has 1 to 3 dimensions");
    // Every kind has a periodic form now.
    TermId s = m.call(Fn::Pnoise, Type::Float, {m.const_string("simplex"), m.global(GlobalId::u), m.const_float(2)}, at);
    std::vector<TermId> roots = {s};
    CHECK_NOTHROW(Program::compile(m, roots));
}

TEST_CASE("batched cell and perlin noise give noise1's bits (NaN for NaN), also for huge and non-finite points", "[eval][noise]") {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> d(-50.0f, 50.0f);
    const size_t n = 517;  // not a multiple of the vector width
    std::vector<float> pts[4];
    for (auto& x : pts) {
        x.resize(n);
        for (float& f : x) f = d(rng);
    }
    const float special[] = {0.0f, -0.0f, 1e20f, -1e20f, NAN, INFINITY, -INFINITY, 2147483648.0f, -0.5f, 0.999999f};
    for (size_t i = 0; i < std::size(special); ++i) pts[i % 4][i] = special[i];
    const float* p[4] = {pts[0].data(), pts[1].data(), pts[2].data(), pts[3].data()};
    const float* per[4] = {p[0], p[0], p[0], p[0]};  // unused: not periodic
    for (NoiseKind k : {NoiseKind::Cell, NoiseKind::Perlin, NoiseKind::UPerlin})
        for (int dims = 1; dims <= 4; ++dims) {  // 4: perlin's (point, float) lane loop
            std::vector<float> o[3];
            for (auto& x : o) x.assign(n, -7.0f);
            float* out[3] = {o[0].data(), o[1].data(), o[2].data()};
            noise_batch(k, dims, false, 3, n, p, per, out);
            INFO("kind " << int(k) << ", dims " << dims);
            size_t bad = 0;
            std::string first_bad;  // the first mismatch, so a failure says where
            for (size_t i = 0; i < n; ++i) {
                const float q[4] = {pts[0][i], pts[1][i], pts[2][i], pts[3][i]};
                for (uint32_t c = 0; c < 3; ++c) {
                    const float want = noise1(k, dims, q, nullptr, false, c);
                    // A NaN's sign is not a value: at -O1 (the sanitizer build) the batch
                    // gives -nan where noise1 gives nan. Every other result must match bits.
                    const bool same = std::memcmp(&want, &o[c][i], 4) == 0 ||
                                      (std::isnan(want) && std::isnan(o[c][i]));
                    if (!same && bad++ == 0)
                        first_bad = "point " + std::to_string(i) + " (" + std::to_string(q[0]) + ", " +
                                    std::to_string(q[1]) + ", " + std::to_string(q[2]) + ") channel " +
                                    std::to_string(c) + ": noise1 " + std::to_string(want) + ", batch " +
                                    std::to_string(o[c][i]);
                }
            }
            INFO(first_bad);
            CHECK(bad == 0);
        }
}
