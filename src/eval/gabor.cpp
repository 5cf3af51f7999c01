// Gabor noise (gabor.h): the sparse convolution of OSL's noise("gabor"), scalar per
// point. About 100 kernels contribute to each point at the default 16 impulses, so
// the cost is dominated by their exp and cos, not by the loop structure.
#include "eval/gabor.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "eval/noise_hash.h"

namespace cl::eval {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr float kTwoPi = 2.0f * kPi;
constexpr float kFrequency = 2.0f;   // OSL's Gabor_Frequency
constexpr float kTruncate = 0.02f;   // OSL's Gabor_Truncate: envelope cut-off, of its peak
constexpr uint32_t kGaborSeed = 0x6ab0u;  // a stream of its own, apart from cell noise

// Borosh & Niederreiter's multiplicative generator, the one OSL's gabor uses, seeded
// by the cell's hash: uniform in [0, 1).
struct CellRng {
    uint32_t state;
    float operator()() {
        state *= 3039177861u;
        return float(state >> 8) * (1.0f / 16777216.0f);
    }
    // Poisson-distributed count with the given mean (Knuth's product of uniforms).
    int poisson(float mean) {
        const float g = std::exp(-mean);
        int k = 0;
        float t = (*this)();
        while (t > g && k < 1024) ++k, t *= (*this)();
        return k;
    }
};

// What a call's options fix, computed once per batch.
struct Setup {
    float a = 0, radius = 0, radius2 = 0, lambda = 0, scale = 0;
    int mode = 0;
    float omega[3] = {1, 0, 0};
    float omega_len = 1;
};

Setup make_setup(const GaborOptions& o) {
    Setup s;
    const double b = std::clamp(double(o.bandwidth), 0.01, 100.0);
    const double two_b = std::exp2(b);
    const double a = kFrequency * ((two_b - 1.0) / (two_b + 1.0)) * std::sqrt(std::numbers::pi / std::numbers::ln2);
    const double r = std::sqrt(-std::log(double(kTruncate)) / std::numbers::pi) / a;
    const double impulses = std::clamp(double(o.impulses), 1.0, 32.0);
    const double lambda = impulses / (4.0 / 3.0 * std::numbers::pi * r * r * r);
    const double variance = 1.0 / (4.0 * std::sqrt(2.0) * a * a * a);
    s.a = float(a), s.radius = float(r), s.radius2 = float(r * r), s.lambda = float(lambda);
    s.scale = float(0.5 / (3.0 * std::sqrt(variance)) / std::sqrt(lambda));
    s.mode = std::clamp(o.anisotropic, 0, 2);
    std::copy(o.direction, o.direction + 3, s.omega);
    s.omega_len = std::sqrt(o.direction[0] * o.direction[0] + o.direction[1] * o.direction[1] +
                            o.direction[2] * o.direction[2]);
    return s;
}

// The grid along one axis: cells `cell` wide; a periodic axis has `count` cells per
// period (the cell index wraps), and `span` neighbour cells each side reach the
// kernel radius.
struct Axis {
    float cell;
    int count;  // 0: not periodic
    int span;
};

Axis make_axis(const Setup& s, bool periodic, float period) {
    if (!periodic || !(period > 0.0f) || !std::isfinite(period)) return {s.radius, 0, 1};
    const int count = std::max(1, static_cast<int>(std::floor(period / s.radius)));
    const float cell = period / float(count);
    return {cell, count, std::max(1, static_cast<int>(std::ceil(s.radius / cell)))};
}

inline int wrap_index(int i, int n) {
    if (n <= 0) return i;
    const int r = i % n;
    return r < 0 ? r + n : r;
}

// The kernels of cell (ix, iy, iz) at point x.
float cell_sum(const Setup& s, const Axis ax[3], const int idx[3], const float x[3], uint32_t seed) {
    uint32_t key[3];
    for (int d = 0; d < 3; ++d) key[d] = uint32_t(wrap_index(idx[d], ax[d].count));
    CellRng rng{nh::hash4(key[0], key[1], key[2], seed, kGaborSeed) | 1u};
    const float volume = ax[0].cell * ax[1].cell * ax[2].cell;
    const int count = rng.poisson(s.lambda * volume);
    float sum = 0.0f;
    for (int k = 0; k < count; ++k) {
        float d[3], len2 = 0.0f;
        for (int c = 0; c < 3; ++c) {
            d[c] = x[c] - (float(idx[c]) + rng()) * ax[c].cell;
            len2 += d[c] * d[c];
        }
        float w[3];
        if (s.mode == 1) {
            std::copy(s.omega, s.omega + 3, w);
        } else if (s.mode == 0) {
            const float t = kTwoPi * rng();
            const float cp = 2.0f * rng() - 1.0f, sp = std::sqrt(std::max(0.0f, 1.0f - cp * cp));
            w[0] = std::cos(t) * sp, w[1] = std::sin(t) * sp, w[2] = cp;
        } else {
            const float t = kTwoPi * rng();
            w[0] = s.omega_len * std::cos(t), w[1] = s.omega_len * std::sin(t), w[2] = 0.0f;
        }
        const float phi = kTwoPi * rng();
        if (len2 >= s.radius2) continue;  // drawn all the same: the stream stays in step
        const float envelope = std::exp(-kPi * s.a * s.a * len2);
        sum += envelope * std::cos(kTwoPi * (w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) + phi);
    }
    return sum;
}

float gabor_point(const Setup& s, const Axis ax[3], const float x[3], uint32_t seed) {
    int base[3];
    for (int d = 0; d < 3; ++d) {
        const float g = std::floor(x[d] / ax[d].cell);
        base[d] = static_cast<int>(std::clamp(g, -1.0e9f, 1.0e9f));
    }
    float sum = 0.0f;
    int idx[3];
    for (int k = -ax[2].span; k <= ax[2].span; ++k)
        for (int j = -ax[1].span; j <= ax[1].span; ++j)
            for (int i = -ax[0].span; i <= ax[0].span; ++i) {
                idx[0] = base[0] + i, idx[1] = base[1] + j, idx[2] = base[2] + k;
                sum += cell_sum(s, ax, idx, x, seed);
            }
    return std::clamp(sum * s.scale, -1.0f, 1.0f);
}

// One point under a setup; the axes follow the point's periods (they may vary per lane).
float gabor_at(const Setup& s, int dims, const float* p, const float* period, bool periodic, uint32_t seed) {
    float x[3] = {0, 0, 0};
    Axis ax[3];
    for (int d = 0; d < 3; ++d) {
        const bool on = d < dims;
        if (on) x[d] = p[d];
        ax[d] = make_axis(s, on && periodic, on && period ? period[d] : 0.0f);
    }
    // A point too far out to place in its cell (or NaN) has no defined value: 0.
    for (float v : x)
        if (!(std::fabs(v) < 1.0e6f)) return 0.0f;
    return gabor_point(s, ax, x, seed);
}

}  // namespace

float gabor1(const GaborOptions& opt, int dims, const float* p, const float* period, bool periodic, uint32_t seed) {
    return gabor_at(make_setup(opt), std::clamp(dims, 1, 3), p, period, periodic, seed);
}

void gabor_batch(const GaborOptions& opt, int dims, bool periodic, int channels, size_t n, const float* const p[4],
                 const float* const period[4], float* const out[3]) {
    dims = std::clamp(dims, 1, 3);
    const Setup s = make_setup(opt);
    for (int c = 0; c < channels; ++c)
        for (size_t i = 0; i < n; ++i) {
            float q[3] = {0, 0, 0}, per[3] = {0, 0, 0};
            for (int d = 0; d < dims; ++d) {
                q[d] = p[d][i];
                if (periodic) per[d] = period[d][i];
            }
            out[c][i] = gabor_at(s, dims, q, per, periodic, static_cast<uint32_t>(c));
        }
}

}  // namespace cl::eval
