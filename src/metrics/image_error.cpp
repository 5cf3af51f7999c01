#include "metrics/image_error.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace cl::metrics {

namespace {

inline float finite(float v) { return std::isfinite(v) ? v : 0.0f; }

void check(const RgbImage& a, const RgbImage& b) {
    if (a.width != b.width || a.height != b.height || a.rgb.size() != b.rgb.size() ||
        a.rgb.size() != size_t(3) * a.width * a.height)
        throw std::invalid_argument("image sizes differ");
}

}  // namespace

RgbImage mean_of(const RgbImage& a, const RgbImage& b) {
    check(a, b);
    RgbImage m = a;
    for (size_t i = 0; i < m.rgb.size(); ++i) m.rgb[i] = 0.5f * (finite(a.rgb[i]) + finite(b.rgb[i]));
    return m;
}

double BiasNoise::rmse_bias() const { return std::sqrt(mse_bias); }

ErrorStats compare_images(const RgbImage& r, const RgbImage& t, double eps) {
    check(r, t);
    ErrorStats s;
    s.pixels = size_t(r.width) * r.height;
    if (s.pixels == 0) return s;
    double rel = 0, sq = 0, sr = 0, st = 0;
    for (size_t p = 0; p < s.pixels; ++p) {
        double pmax = 0;
        for (int c = 0; c < 3; ++c) {
            double a = finite(r.rgb[3 * p + c]), b = finite(t.rgb[3 * p + c]);
            double d = b - a;
            rel += d * d / (a * a + eps);
            sq += d * d;
            sr += a;
            st += b;
            pmax = std::max(pmax, std::fabs(d));
        }
        if (pmax > s.max_abs) {
            s.max_abs = pmax;
            s.max_x = int(p % size_t(r.width));
            s.max_y = int(p / size_t(r.width));
        }
    }
    double n = 3.0 * s.pixels;
    s.relmse = rel / n;
    s.rmse = std::sqrt(sq / n);
    s.mean_ref = sr / n;
    s.mean_test = st / n;
    return s;
}

// The relative weights 1/(r^2 + eps) come from a 5x5 box-filtered mean reference, so
// that a pixel's own noise barely enters its weight (a noisy weight correlates with the
// noisy difference and biases the estimate).
std::vector<double> smooth_weights(const RgbImage& rm, double eps) {
    const int w = rm.width, h = rm.height, r = 2;
    std::vector<double> out(rm.rgb.size());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) {
                double s = 0;
                int n = 0;
                for (int dy = -r; dy <= r; ++dy)
                    for (int dx = -r; dx <= r; ++dx) {
                        int xx = x + dx, yy = y + dy;
                        if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
                        s += rm.px(xx, yy)[c];
                        ++n;
                    }
                double a = s / n;
                out[3 * (size_t(y) * w + x) + c] = 1.0 / (a * a + eps);
            }
    return out;
}

BiasNoise bias_and_noise(const RgbImage& r1, const RgbImage& r2, const RgbImage& t1, const RgbImage& t2, double eps) {
    check(r1, r2);
    check(r1, t1);
    check(r1, t2);
    BiasNoise out;
    RgbImage rm = mean_of(r1, r2), tm = mean_of(t1, t2);
    out.of_means = compare_images(rm, tm, eps);
    const size_t n = r1.rgb.size();
    if (n == 0) return out;
    std::vector<double> w = smooth_weights(rm, eps);
    // (T1 - R1)(T2 - R2) has expectation bias^2 exactly: the two factors are independent.
    double bias = 0, bias_sq = 0, nr = 0, nt = 0, bias_abs = 0, noise_abs = 0;
    for (size_t i = 0; i < n; ++i) {
        double a1 = finite(r1.rgb[i]), a2 = finite(r2.rgb[i]), b1 = finite(t1.rgb[i]), b2 = finite(t2.rgb[i]);
        double cross = (b1 - a1) * (b2 - a2);
        double b = cross * w[i];
        bias += b;
        bias_sq += b * b;
        bias_abs += cross;
        double va = 0.25 * (a1 - a2) * (a1 - a2), vb = 0.25 * (b1 - b2) * (b1 - b2);
        nr += va * w[i];
        nt += vb * w[i];
        noise_abs += va + vb;
    }
    double mean = bias / n;
    out.relmse_bias = std::max(0.0, mean);
    out.relmse_noise_ref = nr / n;
    out.relmse_noise_test = nt / n;
    out.mse_bias = std::max(0.0, bias_abs / n);
    out.mse_noise = noise_abs / n;
    double var = std::max(0.0, bias_sq / n - mean * mean);
    out.relmse_bias_se = n > 1 ? std::sqrt(var / double(n - 1)) : 0.0;
    out.significant = mean > kSignificanceZ * out.relmse_bias_se;
    return out;
}

RgbImage false_colour_error(const RgbImage& r, const RgbImage& t, double scale) {
    check(r, t);
    RgbImage out = r;
    static const float ramp[5][3] = {{0, 0, 0}, {0.1f, 0.2f, 0.9f}, {0.85f, 0.2f, 0.75f}, {1.0f, 0.55f, 0.1f}, {1, 1, 0.3f}};
    for (size_t p = 0; p < size_t(r.width) * r.height; ++p) {
        double e = 0;
        for (int c = 0; c < 3; ++c) {
            double a = finite(r.rgb[3 * p + c]), b = finite(t.rgb[3 * p + c]);
            e = std::max(e, std::fabs(b - a) / (std::fabs(a) + 0.01));
        }
        double x = std::clamp(e / std::max(scale, 1e-12), 0.0, 1.0) * 4.0;
        int i = std::min(3, static_cast<int>(x));
        float f = static_cast<float>(x - i);
        for (int c = 0; c < 3; ++c) out.rgb[3 * p + c] = ramp[i][c] * (1 - f) + ramp[i + 1][c] * f;
    }
    return out;
}

}  // namespace cl::metrics
