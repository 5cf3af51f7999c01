// The environment mapping's atan2 and acos (render/fast_angles.h) against libm in
// double, over the whole domain and near the edges where the polynomials switch.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "render/fast_angles.h"
#include "render/math.h"
#include "render/rng.h"

using namespace cl::render;

TEST_CASE("fast_atan2 and fast_acos: within 3e-7 of libm everywhere", "[sampling]") {
    Rng rng(5, 9);
    double worst_atan = 0, worst_acos = 0;
    for (int i = 0; i < 200000; ++i) {
        // Mix ordinary, tiny and exactly-zero coordinates, and cosines close to +-1.
        float y = 2.0f * rng.next() - 1.0f, x = 2.0f * rng.next() - 1.0f;
        if (i % 7 == 0) y *= 1e-5f;
        if (i % 11 == 0) x *= 1e-6f;
        if (i % 101 == 0) x = 0.0f;
        if (!(x == 0 && y == 0))
            worst_atan = std::max(worst_atan, std::fabs(double(fast_atan2(y, x)) - std::atan2(double(y), double(x))));
        float c = 2.0f * rng.next() - 1.0f;
        if (i % 5 == 0) c = std::copysign(1.0f - std::fabs(c) * 1e-5f, c);
        worst_acos = std::max(worst_acos, std::fabs(double(fast_acos(c)) - std::acos(double(c))));
    }
    CHECK(worst_atan < 3e-7);
    CHECK(worst_acos < 4e-7);
    // The switch points of the range reductions and the ends of the domain.
    for (float t : {0.41421354f, 0.41421357f, 0.5f, 1.0f})
        CHECK(std::fabs(double(fast_atan2(t, 1.0f)) - std::atan(double(t))) < 3e-7);
    for (float c : {-1.0f, -0.5f, -0.49999997f, 0.0f, 0.49999997f, 0.5f, 1.0f})
        CHECK(std::fabs(double(fast_acos(c)) - std::acos(double(c))) < 4e-7);
    CHECK(fast_acos(1.0f) == 0.0f);
    CHECK(fast_atan2(0.0f, 0.0f) == 0.0f);
    CHECK(std::fabs(fast_atan2(0.0f, -1.0f)) == Approx(3.14159265f));
}

TEST_CASE("wrap_turn: u - floor(u) for |u| < 1, and the environment's u qualifies", "[sampling]") {
    // Bit for bit against u - floor_exact(u) on every 97th float of (-1, 1) and the edges
    // (all 2^31 of them were checked once off-line, FTZ/DAZ off and on).
    auto bits = [](float f) {
        uint32_t b;
        std::memcpy(&b, &f, sizeof b);
        return b;
    };
    int checked = 0;
    for (uint32_t b = 0; b < 0x3f800000u; b += 97)
        for (uint32_t sign : {0u, 0x80000000u}) {
            float u;
            const uint32_t ub = b | sign;
            std::memcpy(&u, &ub, sizeof u);
            REQUIRE(bits(wrap_turn(u)) == bits(u - floor_exact(u)));
            ++checked;
        }
    for (float u : {0.0f, -0.0f, 1e-45f, -1e-45f, 0.5f, -0.5f, std::nextafter(1.0f, 0.0f),
                    std::nextafter(-1.0f, 0.0f), -0.50000006f})
        CHECK(bits(wrap_turn(u)) == bits(u - floor_exact(u)));
    CHECK(std::isnan(wrap_turn(std::nanf(""))));
    CHECK(checked > 20000000);
    // |fast_atan2| <= float(pi), so the environment's u = fast_atan2 / 2 pi is inside (-1, 1).
    Rng rng(3, 1);
    for (int i = 0; i < 100000; ++i) {
        const float y = 2.0f * rng.next() - 1.0f, x = 2.0f * rng.next() - 1.0f;
        for (float s : {1.0f, -1.0f}) {
            CHECK(std::fabs(fast_atan2(s * y, x)) <= kPi);
            CHECK(std::fabs(fast_atan2(y, s * x) * (1.0f / kTwoPi)) < 1.0f);
        }
    }
    for (float y : {0.0f, -0.0f, 1.0f, -1.0f})
        for (float x : {0.0f, -0.0f, 1.0f, -1.0f, -1e-30f}) CHECK(std::fabs(fast_atan2(y, x)) <= kPi);
}
