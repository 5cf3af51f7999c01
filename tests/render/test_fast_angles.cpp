// The environment mapping's atan2 and acos (render/fast_angles.h) against libm in
// double, over the whole domain and near the edges where the polynomials switch.
#include <catch2/catch.hpp>

#include <cmath>

#include "render/fast_angles.h"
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
