// The environment sampler's table-and-polynomial sin and cos (angle_steps.h) equal the
// direct formula, sin and cos of start + step (i + f) in double, to below 2e-7 over
// the steps where the environment uses them (its cell rows and columns).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "render/angle_steps.h"

using namespace cl::render;

TEST_CASE("angle steps: table sin/cos equal the direct formula", "[environment][sampling]") {
    std::mt19937 gen(7);
    auto uni = [&] { return float(gen() >> 8) * 0x1p-24f; };
    // Rows and columns of the reference maps (512 x 256), the unit tests' (64 x 32)
    // and the largest steps allowed.
    struct Case {
        double start, step;
        size_t n;
    };
    const Case cases[] = {{0.0, M_PI / 255, 255},
                          {M_PI / 512, 2 * M_PI / 512, 512},
                          {0.0, M_PI / 31, 31},
                          {M_PI / 64, 2 * M_PI / 64, 64},
                          {0.0, AngleSteps::kMaxStep, 13},
                          {0.5 * AngleSteps::kMaxStep, AngleSteps::kMaxStep, 26}};
    for (const Case& c : cases) {
        const AngleSteps steps(c.start, c.step, c.n);
        double worst = 0;
        for (int k = 0; k < 20000; ++k) {
            const size_t i = std::min(c.n - 1, size_t(uni() * float(c.n)));
            const float f = k == 0 ? 0.0f : (k == 1 ? 0x1.fffffep-1f : uni());
            float s, co;
            steps.at(i, f, &s, &co);
            const double a = c.start + c.step * (double(i) + double(f));
            worst = std::max({worst, std::fabs(s - std::sin(a)), std::fabs(co - std::cos(a))});
        }
        INFO("step " << c.step << " n " << c.n);
        CHECK(worst < 2e-7);
    }
}
