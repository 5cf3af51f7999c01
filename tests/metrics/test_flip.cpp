#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "metrics/flip.h"

using namespace cl::metrics;

namespace {
RgbImage flat(int w, int h, float r, float g, float b) {
    RgbImage im;
    im.width = w;
    im.height = h;
    im.rgb.resize(3 * w * h);
    for (int i = 0; i < w * h; ++i) {
        im.rgb[3 * i] = r;
        im.rgb[3 * i + 1] = g;
        im.rgb[3 * i + 2] = b;
    }
    return im;
}
}  // namespace

TEST_CASE("FLIP of identical images is zero", "[flip]") {
    RgbImage a = flat(48, 32, 0.3f, 0.5f, 0.7f);
    a.px(10, 10)[0] = 4.0f;  // an HDR highlight
    FlipResult r = hdr_flip(a, a);
    CHECK(r.max == 0.0f);
    CHECK(r.mean == 0.0f);
    CHECK(ldr_flip(a, a).max == 0.0f);
}

TEST_CASE("FLIP grows with the difference and stays in [0,1]", "[flip]") {
    RgbImage ref = flat(64, 64, 0.5f, 0.5f, 0.5f);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> U(-1, 1);
    float prev = 0;
    for (float amp : {0.01f, 0.05f, 0.2f}) {
        RgbImage t = ref;
        std::mt19937 r2(7);
        for (float& v : t.rgb) v = std::max(0.0f, v + amp * U(r2));
        FlipResult f = hdr_flip(ref, t);
        CHECK(f.mean > prev);
        CHECK(f.max <= 1.0f);
        prev = f.mean;
    }
    // Black against white (LDR) is close to the largest error.
    FlipResult bw = ldr_flip(flat(32, 32, 0, 0, 0), flat(32, 32, 1, 1, 1));
    CHECK(bw.mean > 0.8f);
    CHECK(bw.mean <= 1.0f);
}

TEST_CASE("FLIP sees an edge that the mean does not", "[flip]") {
    // Two images with the same mean: a flat grey and a half-black/half-white split.
    RgbImage grey = flat(64, 64, 0.5f, 0.5f, 0.5f);
    RgbImage split = grey;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            float v = x < 32 ? 0.0f : 1.0f;
            for (int c = 0; c < 3; ++c) split.px(x, y)[c] = v;
        }
    FlipResult f = ldr_flip(grey, split);
    CHECK(f.mean > 0.3f);
    // Non-finite inputs never produce non-finite errors.
    RgbImage bad = grey;
    bad.rgb[0] = NAN;
    bad.rgb[3] = INFINITY;
    FlipResult g = hdr_flip(grey, bad);
    for (float e : g.error) REQUIRE(std::isfinite(e));
}
