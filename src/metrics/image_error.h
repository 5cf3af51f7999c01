#pragma once
// Error statistics between renders, with Monte Carlo noise told apart from bias.
//
// relMSE = mean over pixels and channels of (t - r)^2 / (r^2 + eps), eps = 1e-2 by
// default (the usual guard for dark pixels). With two independent renders of each
// image (different seeds), R1, R2 and T1, T2, the product (T1 - R1)(T2 - R2) has
// expectation bias^2 exactly (its factors are independent), so its weighted mean is
// an unbiased estimate of the noise-free relMSE. The noise of each image's mean is
// var = (X1 - X2)^2 / 4 per pixel, reported with the same weights.
#include <cstddef>

#include "metrics/image.h"

namespace cl::metrics {

struct ErrorStats {
    double relmse = 0;   // of the two images as given
    double rmse = 0;     // absolute, over channels
    double max_abs = 0;  // largest per-pixel error (max over channels)
    int max_x = 0, max_y = 0;  // where it is
    double mean_ref = 0, mean_test = 0;  // mean radiance (over channels)
    size_t pixels = 0;
};

// Throws std::invalid_argument if the sizes differ. Non-finite values count as 0.
ErrorStats compare_images(const RgbImage& reference, const RgbImage& test, double eps = 1e-2);

// The per-pixel mean of two renders of equal size (non-finite values count as 0).
RgbImage mean_of(const RgbImage& a, const RgbImage& b);

// A bias estimate is significant beyond this many of its standard errors.
constexpr double kSignificanceZ = 3.0;

struct BiasNoise {
    ErrorStats of_means;     // compare_images(mean(ref1, ref2), mean(test1, test2))
    double relmse_bias = 0;  // noise removed, clamped at 0
    double relmse_bias_se = 0;  // standard error of that estimate (over pixels and channels)
    double relmse_noise_ref = 0, relmse_noise_test = 0;  // relative variance of each mean image
    double mse_bias = 0;     // the same cross-product estimate, unweighted (clamped at 0)
    double mse_noise = 0;    // variance of the two mean images, summed, unweighted
    // Bias is significant when it exceeds kSignificanceZ standard errors of its
    // estimate of the noise-free relMSE (a z-test over pixels).
    bool significant = false;
    double rmse_bias() const;
    // The bias is significantly above `max_relmse` (not just noise around it).
    bool exceeds(double max_relmse) const { return relmse_bias - kSignificanceZ * relmse_bias_se > max_relmse; }
};

BiasNoise bias_and_noise(const RgbImage& ref1, const RgbImage& ref2, const RgbImage& test1, const RgbImage& test2,
                         double eps = 1e-2);

// A false-colour map of per-pixel relative error |t-r|/(r+0.01), mapped with a
// perceptually ordered ramp (black, blue, magenta, orange, yellow) over [0, scale].
RgbImage false_colour_error(const RgbImage& reference, const RgbImage& test, double scale = 1.0);

}  // namespace cl::metrics
