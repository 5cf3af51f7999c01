#include <catch2/catch.hpp>

#include <limits>
#include <random>
#include <stdexcept>

#include "metrics/image_error.h"

using namespace cl::metrics;

namespace {
RgbImage noisy(int w, int h, float level, float sigma, unsigned seed) {
    RgbImage im;
    im.width = w;
    im.height = h;
    im.rgb.resize(3 * w * h);
    std::mt19937 rng(seed);
    std::normal_distribution<float> N(0, sigma);
    for (float& v : im.rgb) v = level + N(rng);
    return im;
}
}  // namespace

TEST_CASE("relMSE and RMSE of known differences", "[error]") {
    RgbImage a = noisy(8, 8, 0.5f, 0, 1), b = noisy(8, 8, 0.6f, 0, 1);
    ErrorStats s = compare_images(a, b);
    CHECK(s.rmse == Approx(0.1).epsilon(1e-5));
    CHECK(s.relmse == Approx(0.01 / (0.25 + 0.01)).epsilon(1e-5));
    CHECK(s.max_abs == Approx(0.1).epsilon(1e-5));
    CHECK(compare_images(a, a).relmse == 0.0);
}

TEST_CASE("bias is told apart from noise", "[error]") {
    // Same expected image, different noise: no significant bias.
    RgbImage r1 = noisy(64, 64, 0.5f, 0.05f, 1), r2 = noisy(64, 64, 0.5f, 0.05f, 2);
    RgbImage t1 = noisy(64, 64, 0.5f, 0.05f, 3), t2 = noisy(64, 64, 0.5f, 0.05f, 4);
    BiasNoise same = bias_and_noise(r1, r2, t1, t2);
    CHECK(same.of_means.relmse > 0.0);
    CHECK(same.relmse_bias < 0.2 * same.of_means.relmse);
    CHECK_FALSE(same.significant);
    // A 10% darker image: the bias survives the noise removal.
    RgbImage d1 = noisy(64, 64, 0.45f, 0.05f, 5), d2 = noisy(64, 64, 0.45f, 0.05f, 6);
    BiasNoise biased = bias_and_noise(r1, r2, d1, d2);
    CHECK(biased.significant);
    CHECK(biased.relmse_bias == Approx(0.0025 / (0.25 + 0.01)).epsilon(0.15));
    RgbImage fc = false_colour_error(r1, d1, 0.5);
    CHECK(fc.rgb.size() == r1.rgb.size());
}

TEST_CASE("mean_of, the position of the largest error, and the bias standard error", "[error]") {
    RgbImage a = noisy(4, 3, 0.5f, 0, 1), b = noisy(4, 3, 0.5f, 0, 1);
    b.px(3, 1)[2] = 0.9f;
    ErrorStats s = compare_images(a, b);
    CHECK(s.max_abs == Approx(0.4));
    CHECK(s.max_x == 3);
    CHECK(s.max_y == 1);
    RgbImage m = mean_of(a, b);
    CHECK(m.px(3, 1)[2] == Approx(0.7f));
    CHECK(m.px(0, 0)[0] == Approx(0.5f));
    b.px(0, 0)[0] = std::numeric_limits<float>::quiet_NaN();
    CHECK(mean_of(a, b).px(0, 0)[0] == Approx(0.25f));  // non-finite counts as 0
    RgbImage small = noisy(2, 2, 0.5f, 0, 1);
    CHECK_THROWS_AS(mean_of(a, small), std::invalid_argument);

    // A 10% darker test image: bias relMSE 0.0025 / 0.26 with a small standard error.
    RgbImage r1 = noisy(64, 64, 0.5f, 0.05f, 11), r2 = noisy(64, 64, 0.5f, 0.05f, 12);
    RgbImage d1 = noisy(64, 64, 0.45f, 0.05f, 13), d2 = noisy(64, 64, 0.45f, 0.05f, 14);
    BiasNoise bn = bias_and_noise(r1, r2, d1, d2);
    CHECK(bn.relmse_bias_se > 0);
    CHECK(bn.relmse_bias_se < 0.2 * bn.relmse_bias);
    CHECK(bn.exceeds(0.005));
    CHECK_FALSE(bn.exceeds(0.02));
    CHECK(bn.rmse_bias() == Approx(0.05).epsilon(0.1));
    // Each mean image has variance 0.05^2 / 2 per channel: the sum of both is 0.0025.
    CHECK(bn.mse_noise == Approx(0.0025).epsilon(0.1));
}
