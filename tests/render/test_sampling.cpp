// The sincos-free warps of sampling.h against libm: the polynomial sin/cos and the
// quarter-turn reduction are accurate to a few float ulps over their whole domain, and
// the cosine-hemisphere warp equals the libm form of the concentric mapping to that
// accuracy (so its distribution is the exact one up to float rounding).
#include <catch2/catch.hpp>

#include <cmath>

#include "render/sampling.h"

using namespace cl::render;

TEST_CASE("sincos_quarter and sincos_turns match libm to a few ulps", "[sampling]") {
    double worst = 0;
    for (int i = 0; i <= 100000; ++i) {
        float x = float(-kPi / 4 + (kPi / 2) * double(i) / 100000.0);
        float s, c;
        sincos_quarter(x, &s, &c);
        worst = std::max({worst, std::fabs(double(s) - std::sin(double(x))), std::fabs(double(c) - std::cos(double(x)))});
    }
    CHECK(worst < 2.5e-7);  // 2 ulps at 1
    worst = 0;
    for (int i = 0; i <= 200000; ++i) {
        float t = float(1.25 * double(i) / 200000.0);  // the whole documented range
        float s, c;
        sincos_turns(t, &s, &c);
        double phi = 2 * M_PI * double(t);
        worst = std::max({worst, std::fabs(double(s) - std::sin(phi)), std::fabs(double(c) - std::cos(phi))});
    }
    CHECK(worst < 5e-7);
    // The quadrants are placed right (a swapped sign or axis would be off by ~1).
    float s, c;
    sincos_turns(0.25f, &s, &c);
    CHECK(s == Approx(1.0f).margin(1e-7));
    CHECK(c == Approx(0.0f).margin(1e-7));
    sincos_turns(0.625f, &s, &c);
    CHECK(s == Approx(-std::sqrt(0.5f)).margin(1e-7));
    CHECK(c == Approx(-std::sqrt(0.5f)).margin(1e-7));
}

TEST_CASE("the cosine-hemisphere warp is the concentric mapping", "[sampling]") {
    double worst = 0;
    for (int i = 0; i < 257; ++i)
        for (int j = 0; j < 257; ++j) {
            float u1 = float(i) / 256.0f, u2 = float(j) / 256.0f;
            Vec3 w = sample_cosine_hemisphere(u1, u2);
            double a = 2.0 * u1 - 1.0, b = 2.0 * u2 - 1.0, r = 0, phi = 0;
            if (a != 0 || b != 0) {
                if (a * a > b * b) r = a, phi = M_PI / 4 * (b / a);
                else r = b, phi = M_PI / 2 - M_PI / 4 * (a / b);
            }
            double x = r * std::cos(phi), y = r * std::sin(phi), z = std::sqrt(std::max(0.0, 1 - x * x - y * y));
            worst = std::max({worst, std::fabs(w.x - x), std::fabs(w.y - y)});
            CHECK(w.z >= 0);
            if (z > 1e-2) CHECK(std::fabs(w.z - z) < 1e-5);
        }
    CHECK(worst < 5e-7);
}

// floor_exact replaces std::floor in the hot warps (sincos_turns, the environment's
// mapping): it must be the same function for every float, or images would move.
TEST_CASE("floor_exact is std::floor for every kind of float", "[sampling]") {
    const float specials[] = {0.0f,     -0.0f,     0.5f,       -0.5f,       1.0f,          -1.0f,
                              1.5f,     -1.5f,     0.99999994f, -0.99999994f, 1e-30f,      -1e-30f,
                              8388607.5f, -8388607.5f, 8388608.0f, -8388609.0f, 16777217.0f, 2147483648.0f,
                              -2147483904.0f, 1e30f, -1e30f, 3.4028235e38f, -3.4028235e38f};
    for (float x : specials) {
        INFO("x = " << x);
        CHECK(floor_exact(x) == std::floor(x));
    }
    CHECK(floor_exact(INFINITY) == INFINITY);
    CHECK(floor_exact(-INFINITY) == -INFINITY);
    CHECK(std::isnan(floor_exact(NAN)));
    // Every float in [-4, 4] with a step of 2^-12, and a spread of magnitudes.
    int off = 0;
    for (int i = -16384; i <= 16384; ++i) {
        float x = float(i) * 0x1p-12f;
        off += floor_exact(x) != std::floor(x);
    }
    for (float x = 1e-6f; x < 1e9f; x *= 1.0001f) {
        off += floor_exact(x) != std::floor(x);
        off += floor_exact(-x) != std::floor(-x);
        off += floor_exact(x + 0.5f) != std::floor(x + 0.5f);
    }
    CHECK(off == 0);
}
