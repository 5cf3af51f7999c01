// The packed interior lookups (render/bilerp4.h) give, lane by lane, the bits of the
// scalar four-texel bilinear lookup of PlanTextures (README 1.3, OIIO's bilerp order),
// and decline a group, writing nothing, when any lane is not finite, beyond the
// shortcut's range, or needs a wrap mode (a texel outside the image).
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "render/bilerp4.h"
#include "render/rng.h"

using namespace cl::render;

namespace {

constexpr int kW = 7, kH = 5;

// The scalar lookup, written out in PlanTextures::lookup's order.
float scalar_bilerp(const float* plane, float u, float v) {
    const float x = u * float(kW) - 0.5f, y = v * float(kH) - 0.5f;
    const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    const float fx = x - float(x0), fy = y - float(y0);
    const float* t = plane + y0 * kW + x0;
    return (1.0f - fy) * ((1.0f - fx) * t[0] + fx * t[1]) + fy * ((1.0f - fx) * t[kW] + fx * t[kW + 1]);
}

uint32_t bits(float f) {
    uint32_t b;
    std::memcpy(&b, &f, 4);
    return b;
}

}  // namespace

TEST_CASE("bilerp4: four interior RGB lookups equal the scalar ones bit for bit", "[plan][texture]") {
    REQUIRE(kHaveBilerp4);  // x86-64: SSE2 is baseline
    Rng rng(3, 7);
    std::array<std::vector<float>, 3> planes;
    for (auto& p : planes)
        for (int i = 0; i < kW * kH; ++i) p.push_back(8.0f * rng.next() - 2.0f);
    const float* chan[3] = {planes[0].data(), planes[1].data(), planes[2].data()};
    // Interior: texel centres from 0.5 / W to (W - 0.5) / W, exclusive of the last one.
    int groups = 0;
    for (int g = 0; g < 500; ++g) {
        float u[4], v[4];
        for (int k = 0; k < 4; ++k) {
            u[k] = (0.5f + float(kW - 1) * 0.999f * rng.next()) / float(kW);
            v[k] = (0.5f + float(kH - 1) * 0.999f * rng.next()) / float(kH);
        }
        if (g == 0) u[1] = 0.5f / float(kW), v[2] = 1.5f / float(kH);  // exactly on texel centres
        constexpr size_t kStride = 5;  // a root row wider than the three values
        std::vector<float> out(4 * kStride, -9.0f);
        REQUIRE(bilerp_rgb4_interior(chan, kW, kH, u, v, out.data(), kStride));
        for (int k = 0; k < 4; ++k) {
            for (int c = 0; c < 3; ++c) CHECK(bits(out[k * kStride + c]) == bits(scalar_bilerp(chan[c], u[k], v[k])));
            CHECK(out[k * kStride + 3] == -9.0f);  // past the three values: untouched
            CHECK(out[k * kStride + 4] == -9.0f);
        }
        ++groups;
    }
    CHECK(groups == 500);
}

TEST_CASE("bilerp4: a group with any non-interior lane is declined untouched", "[plan][texture]") {
    std::array<std::vector<float>, 3> planes;
    for (auto& p : planes) p.assign(kW * kH, 0.25f);
    const float* chan[3] = {planes[0].data(), planes[1].data(), planes[2].data()};
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    // Each replaces lane 2's (u, v) of an otherwise interior group.
    const std::array<std::pair<float, float>, 8> bad = {{
        {nan, 0.5f},
        {0.5f, inf},
        {2e6f, 0.5f},               // beyond in_range
        {1.0f, 0.5f},               // x0 = W - 1: the right neighbour wraps
        {0.5f / kW - 1e-4f, 0.5f},  // x0 = -1
        {0.5f, 0.5f / kH - 1e-4f},  // y0 = -1
        {0.5f, 0.95f},              // y0 = H - 1
        {-3.0f, 0.5f},
    }};
    for (const auto& [bu, bv] : bad) {
        INFO("u " << bu << " v " << bv);
        float u[4] = {0.3f, 0.4f, bu, 0.6f}, v[4] = {0.3f, 0.5f, bv, 0.7f};
        std::vector<float> out(12, -9.0f);
        CHECK_FALSE(bilerp_rgb4_interior(chan, kW, kH, u, v, out.data(), 3));
        for (float o : out) CHECK(o == -9.0f);
    }
    // The same group with lane 2 interior is taken: the declines above are lane 2's.
    float u[4] = {0.3f, 0.4f, 0.5f, 0.6f}, v[4] = {0.3f, 0.5f, 0.5f, 0.7f};
    std::vector<float> out(12, -9.0f);
    CHECK(bilerp_rgb4_interior(chan, kW, kH, u, v, out.data(), 3));
    for (float o : out) CHECK(o == 0.25f);
}
