// Gabor noise: OSL's range, the spectrum its options ask for (checked through the
// autocorrelation that the Gabor kernel predicts, not against the implementation),
// periodicity, determinism, and the noise("gabor", ...) call with its options.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "eval/gabor.h"
#include "eval_test_util.h"
#include "frontend/frontend.h"

using namespace cl;
using namespace cl::eval;

namespace {

// The kernel envelope constant a for a bandwidth, from OSL's definition.
double envelope_a(double bandwidth) {
    const double t = std::exp2(bandwidth);
    return 2.0 * (t - 1.0) / (t + 1.0) * std::sqrt(std::numbers::pi / std::numbers::ln2);
}

// Sample correlation of g(x) and g(x + shift) over random points.
double correlation(const GaborOptions& o, const float shift[3], int samples, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(-40.0f, 40.0f);
    double sxy = 0, sxx = 0, syy = 0, sx = 0, sy = 0;
    for (int i = 0; i < samples; ++i) {
        float p[3] = {d(rng), d(rng), d(rng)}, q[3];
        for (int c = 0; c < 3; ++c) q[c] = p[c] + shift[c];
        const double x = gabor1(o, 3, p, nullptr, false, 0), y = gabor1(o, 3, q, nullptr, false, 0);
        sxy += x * y, sxx += x * x, syy += y * y, sx += x, sy += y;
    }
    const double n = samples;
    const double cov = sxy / n - sx / n * sy / n;
    return cov / std::sqrt((sxx / n - sx / n * sx / n) * (syy / n - sy / n * sy / n));
}

}  // namespace

TEST_CASE("gabor noise stays in [-1, 1] with zero mean and a used range", "[eval][noise][gabor]") {
    for (int dims = 1; dims <= 3; ++dims)
        for (int mode = 0; mode <= 2; ++mode) {
            INFO("dims " << dims << ", anisotropic " << mode);
            GaborOptions o;
            o.anisotropic = mode;
            o.direction[0] = 1.5f, o.direction[1] = 0.5f;
            const test::RangeStats r = test::sample_range(
                [&](const float* p) { return gabor1(o, dims, p, nullptr, false, 0); }, 3000, 50.0f, 5);
            CHECK(r.lo >= -1.0f);
            CHECK(r.hi <= 1.0f);
            CHECK(std::fabs(r.mean()) < 0.03);
            // OSL's scale puts about three standard deviations at +-0.5: sd near 1/6.
            CHECK(r.sd() > 0.08);
            CHECK(r.sd() < 0.4);
        }
}

TEST_CASE("gabor noise has the spectrum its options ask for", "[eval][noise][gabor]") {
    // The autocorrelation of Gabor noise is the kernel's: exp(-pi a^2 |d|^2 / 2) times
    // cos(2 pi w.d) for one frequency w (anisotropic), and times the average of that
    // cosine over the unit sphere, sin(2 pi |d|) / (2 pi |d|), when w is isotropic.
    const double a = envelope_a(1.0);
    auto envelope = [&](double dist) { return std::exp(-std::numbers::pi * a * a * dist * dist / 2.0); };
    GaborOptions aniso;
    aniso.anisotropic = 1;  // every kernel at 1 cycle per unit along x
    const float half_x[3] = {0.5f, 0, 0}, half_y[3] = {0, 0.5f, 0};
    CHECK(correlation(aniso, half_x, 6000, 1) == Approx(-envelope(0.5)).margin(0.08));
    CHECK(correlation(aniso, half_y, 6000, 2) == Approx(envelope(0.5)).margin(0.08));
    GaborOptions iso;  // the default: isotropic
    const double sinc = std::sin(2.0 * std::numbers::pi * 0.25) / (2.0 * std::numbers::pi * 0.25);
    for (int axis = 0; axis < 3; ++axis) {
        INFO("axis " << axis);
        float q[3] = {0, 0, 0}, h[3] = {0, 0, 0};
        q[axis] = 0.25f, h[axis] = 0.5f;
        CHECK(correlation(iso, q, 6000, 3 + axis) == Approx(envelope(0.25) * sinc).margin(0.08));
        CHECK(correlation(iso, h, 6000, 9 + axis) == Approx(0.0).margin(0.08));  // sin(pi) = 0
    }
    // A wider bandwidth shortens the envelope: the correlation at 0.25 drops.
    GaborOptions wide;
    wide.bandwidth = 3.0f;
    const double a3 = envelope_a(3.0);
    const float q[3] = {0.25f, 0, 0};
    CHECK(correlation(wide, q, 6000, 20) ==
          Approx(std::exp(-std::numbers::pi * a3 * a3 * 0.0625 / 2.0) * sinc).margin(0.08));
}

TEST_CASE("gabor noise is deterministic, batched like the scalar form, with seeds per channel", "[eval][noise][gabor]") {
    GaborOptions o;
    o.impulses = 8;
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> d(-9.0f, 9.0f);
    const size_t n = 200;
    std::vector<float> x(n), y(n), z(n), per(n, 3.0f), c0(n), c1(n), c2(n);
    for (size_t i = 0; i < n; ++i) x[i] = d(rng), y[i] = d(rng), z[i] = d(rng);
    const float* p[4] = {x.data(), y.data(), z.data(), nullptr};
    const float* pp[4] = {per.data(), per.data(), per.data(), nullptr};
    float* out[3] = {c0.data(), c1.data(), c2.data()};
    for (bool periodic : {false, true}) {
        gabor_batch(o, 3, periodic, 3, n, p, pp, out);
        size_t differ = 0;
        for (size_t i = 0; i < n; ++i) {
            const float q[3] = {x[i], y[i], z[i]}, qp[3] = {3, 3, 3};
            REQUIRE(c0[i] == gabor1(o, 3, q, qp, periodic, 0));
            REQUIRE(c2[i] == gabor1(o, 3, q, qp, periodic, 2));
            differ += c0[i] != c1[i];
        }
        CHECK(differ > n * 9 / 10);
    }
    // Non-finite and huge points give 0, not NaN.
    const float bad[3] = {NAN, 1, 2}, huge[3] = {3e9f, 0, 0};
    CHECK(gabor1(o, 3, bad, nullptr, false, 0) == 0.0f);
    CHECK(gabor1(o, 3, huge, nullptr, false, 0) == 0.0f);
}

TEST_CASE("noise(\"gabor\", ...) in a shader passes its options, parameters included", "[eval][noise][gabor]") {
    const char* src = R"(shader g(float bw = 2.0, output float f = 0, output color c = 0, output float pf = 0) {
    f = noise("gabor", P, "anisotropic", 1, "direction", vector(2, 0, 0), "bandwidth", bw, "impulses", 8,
              "do_filter", 1);
    c = noise("gabor", u, v);
    pf = pnoise("gabor", P, vector(4, 4, 4));
})";
    SourceManager sm;
    Diagnostics diag(sm);
    auto m = load_shader_source("g.osl", src, sm, diag);
    INFO(diag.format_all());
    REQUIRE(m);
    std::vector<TermId> roots = {m->outputs[0].value, m->outputs[1].value, m->outputs[2].value};
    const size_t n = 64;
    const test::RandomLanes lanes(n, 4, -5.0f, 5.0f);
    const std::vector<float>& us = lanes.u;
    const std::vector<float>& vs = lanes.v;
    const std::vector<float>(&P3)[3] = lanes.P;
    const Inputs& in = lanes.in;
    auto out = test::run_roots(*m, roots, in);
    GaborOptions o;
    o.anisotropic = 1, o.direction[0] = 2, o.bandwidth = 2, o.impulses = 8;
    const float per[3] = {4, 4, 4};
    for (size_t i = 0; i < n; ++i) {
        const float p[3] = {P3[0][i], P3[1][i], P3[2][i]}, uv[2] = {us[i], vs[i]};
        REQUIRE(out[0][0][i] == gabor1(o, 3, p, nullptr, false, 0));
        // Signed under noise() too: OSL has no unsigned gabor.
        for (uint32_t c = 0; c < 3; ++c) REQUIRE(out[1][c][i] == gabor1(GaborOptions{}, 2, uv, nullptr, false, c));
        REQUIRE(out[2][0][i] == gabor1(GaborOptions{}, 3, p, per, true, 0));
    }
}

TEST_CASE("a gabor option that varies over the surface is an error at the option", "[eval][noise][gabor]") {
    // The kernel set-up (bandwidth, impulse count, frequency) is per call, not per point.
    const char* src = R"(shader g(output float f = 0) {
    f = noise("gabor", P, "bandwidth", 1 + u);
})";
    SourceManager sm;
    Diagnostics diag(sm);
    auto m = load_shader_source("g.osl", src, sm, diag);
    INFO(diag.format_all());
    REQUIRE(m);
    std::vector<TermId> roots = {m->outputs[0].value};
    REQUIRE_THROWS_WITH(Program::compile(*m, roots, {}),
                        Catch::Contains("g.osl:2:") && Catch::Contains("error: noise option 'bandwidth' needs a "
                                                                       "constant number (a value the same at every"));
}
