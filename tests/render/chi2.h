#pragma once
// One chi-square driver for every lobe's sampling against its pdf (the pbrt / Mitsuba
// test): sampled directions are binned over the whole sphere in (cos theta, phi); the
// expected count of each bin is N x the integral of pdf() over it (midpoint rule on a
// finer grid); bins expected below kMinExpected are pooled; the statistic is turned
// into a p-value with the regularised upper incomplete gamma function.
#include <cmath>
#include <string>
#include <vector>

#include "render/lobe.h"
#include "render/rng.h"

namespace cl::test {

// Upper regularised incomplete gamma Q(a, x) (Numerical Recipes: series / continued fraction).
inline double gamma_q(double a, double x) {
    if (x <= 0) return 1.0;
    double gln = std::lgamma(a);
    if (x < a + 1) {
        double ap = a, sum = 1.0 / a, del = sum;
        for (int n = 0; n < 1000; ++n) {
            ap += 1;
            del *= x / ap;
            sum += del;
            if (std::fabs(del) < std::fabs(sum) * 1e-15) break;
        }
        return 1.0 - sum * std::exp(-x + a * std::log(x) - gln);
    }
    double b = x + 1 - a, c = 1.0 / 1e-300, d = 1.0 / b, h = d;
    for (int i = 1; i < 1000; ++i) {
        double an = -i * (i - a);
        b += 2;
        d = an * d + b;
        if (std::fabs(d) < 1e-300) d = 1e-300;
        c = b + an / c;
        if (std::fabs(c) < 1e-300) c = 1e-300;
        d = 1.0 / d;
        double del = d * c;
        h *= del;
        if (std::fabs(del - 1.0) < 1e-15) break;
    }
    return std::exp(-x + a * std::log(x) - gln) * h;
}

struct Chi2Result {
    double p_value = 1, statistic = 0;
    int dof = 0;
    double pdf_integral = 0;  // integral of pdf() over the sphere
    double sample_fraction = 0;  // successful samples / attempts
    std::string message;
};

inline Chi2Result chi2_test(const render::LobeModel& lobe, render::Vec3 wi, int samples = 200000, int n_theta = 16,
                            int n_phi = 32, uint64_t seed = 1) {
    using namespace cl::render;
    constexpr double kMinExpected = 5.0;
    Chi2Result r;
    std::vector<double> observed(size_t(n_theta * n_phi), 0.0), expected(size_t(n_theta * n_phi), 0.0);
    Rng rng(seed, 3);
    int ok = 0;
    auto bin_of = [&](Vec3 w) {
        int t = std::min(n_theta - 1, int((std::min(1.0f, std::max(-1.0f, w.z)) + 1.0f) * 0.5f * n_theta));
        float phi = std::atan2(w.y, w.x);
        if (phi < 0) phi += kTwoPi;
        int p = std::min(n_phi - 1, int(phi / kTwoPi * n_phi));
        return size_t(t * n_phi + p);
    };
    for (int i = 0; i < samples; ++i) {
        LobeSample s;
        Vec3 u(rng.next(), rng.next(), rng.next());
        bool good = std::visit([&](const auto& m) { return m.sample(wi, u, s); }, lobe);
        if (!good || !(s.pdf > 0)) continue;
        ++ok;
        observed[bin_of(normalize(s.wo))] += 1;
    }
    r.sample_fraction = double(ok) / samples;
    // Expected counts: midpoint rule with 24 x 24 sub-cells per bin (uniform in cos and phi,
    // so each sub-cell has solid angle dcos x dphi).
    constexpr int kSub = 24;
    double dcos = 2.0 / (n_theta * kSub), dphi = kTwoPi / (n_phi * kSub);
    for (int t = 0; t < n_theta * kSub; ++t)
        for (int p = 0; p < n_phi * kSub; ++p) {
            float c = float(-1.0 + (t + 0.5) * dcos), phi = float((p + 0.5) * dphi);
            float st = safe_sqrt(1.0f - c * c);
            Vec3 wo(st * std::cos(phi), st * std::sin(phi), c);
            double pdf = std::visit([&](const auto& m) { return double(m.pdf(wi, wo)); }, lobe);
            double mass = pdf * dcos * dphi;
            r.pdf_integral += mass;
            expected[size_t((t / kSub) * n_phi + p / kSub)] += mass * samples;
        }
    // Pool small bins, then the statistic.
    double pool_obs = 0, pool_exp = 0;
    for (size_t i = 0; i < observed.size(); ++i) {
        if (expected[i] < kMinExpected) {
            pool_obs += observed[i];
            pool_exp += expected[i];
            continue;
        }
        double d = observed[i] - expected[i];
        r.statistic += d * d / expected[i];
        ++r.dof;
    }
    if (pool_exp > kMinExpected) {
        double d = pool_obs - pool_exp;
        r.statistic += d * d / pool_exp;
        ++r.dof;
    } else if (pool_obs > 20) {
        r.message = "samples fall where the pdf is ~0: " + std::to_string(int(pool_obs));
        r.p_value = 0;
        return r;
    }
    r.dof -= 1;
    r.p_value = r.dof > 0 ? gamma_q(0.5 * r.dof, 0.5 * r.statistic) : 1.0;
    return r;
}

}  // namespace cl::test
