#include "render/phase.h"

#include <algorithm>
#include <cmath>

#include "render/sampling.h"

namespace cl::render {
namespace {

constexpr double kInv4Pi = 0.25 / 3.14159265358979323846;
constexpr double kTwoPiD = 2.0 * 3.14159265358979323846;
constexpr float kMaxG = 1.0f - 1e-6f;
constexpr double kIsotropicG = 1e-4;  // below: the g = 0 forms (their difference is O(g))

float clamp_g(float g) { return std::isfinite(g) ? std::clamp(g, -kMaxG, kMaxG) : 0.0f; }

// The root of cdf(mu) = u on [-1, 1] for an increasing cdf with derivative dens: Newton
// steps from x0, replaced by bisection whenever they leave the bracket of the root.
template <class Cdf, class Dens>
double invert_cdf(const Cdf& cdf, const Dens& dens, double u, double x0) {
    double lo = -1, hi = 1, x = std::clamp(x0, lo, hi);
    for (int i = 0; i < 80; ++i) {
        double f = cdf(x) - u;
        if (f > 0)
            hi = x;
        else
            lo = x;
        if (std::fabs(f) < 1e-13 || hi - lo < 1e-15) break;
        double d = dens(x), next = x - f / d;
        if (!(d > 0) || !(next > lo && next < hi)) next = 0.5 * (lo + hi);
        x = next;
    }
    return x;
}

double hg_density(double mu, double g) {  // per steradian
    if (std::fabs(g) < kIsotropicG) return kInv4Pi;
    double x = 1 + g * g - 2 * g * mu;
    return (1 - g * g) * kInv4Pi / (x * std::sqrt(x));
}

double hg_sample(double u, double g) {
    if (std::fabs(g) < kIsotropicG) return 1 - 2 * u;
    double k = (1 - g * g) / (1 - g + 2 * g * u);
    return std::clamp((1 + g * g - k * k) / (2 * g), -1.0, 1.0);
}

// Draine: the HG density times (1 + alpha mu^2) / norm.
double draine_norm(double g, double alpha) { return 1 + alpha * (1 + 2 * g * g) / 3; }

double draine_density(double mu, double g, double alpha) {
    return hg_density(mu, g) * (1 + alpha * mu * mu) / draine_norm(g, alpha);
}

// Probability of a cosine below mu: the HG CDF plus alpha times the CDF's mu^2 moment,
// both closed-form in x = 1 + g^2 - 2 g mu.
double draine_cdf(double mu, double g, double alpha) {
    double norm = draine_norm(g, alpha);
    if (std::fabs(g) < kIsotropicG) return (0.5 * (mu + 1) + alpha * (mu * mu * mu + 1) / 6) / norm;
    double a = 1 + g * g, b = 2 * g, x = a - b * mu, x0 = (1 + g) * (1 + g);
    double hg = (1 - g * g) / (2 * g) * (1 / std::sqrt(x) - 1 / (1 + g));
    auto f2 = [&](double v) {
        double s = std::sqrt(v);
        return (2 * a * a / s + 4 * a * s - (2.0 / 3.0) * v * s) / (b * b * b);
    };
    double m2 = 0.5 * (1 - g * g) * (f2(x) - f2(x0));
    return (hg + alpha * m2) / norm;
}

// Fournier-Forand in s2 = sin^2(theta / 2) = (1 - mu) / 2; delta = s2 * inv_d.
struct FournierForand {
    double nu, inv_d;
    double delta(double s2) const {
        double d = s2 * inv_d;
        // (1 - delta)^2 divides both terms: step off the removable singularity at 1.
        if (std::fabs(1 - d) < 1e-6) d = d < 1 ? 1 - 1e-6 : 1 + 1e-6;
        return d;
    }
    double back_term() const {  // the coefficient of the (3 mu^2 - 1) correction
        double d180 = inv_d, p = std::pow(d180, nu);
        return (1 - p) / ((d180 - 1) * p);
    }
    double density(double mu) const {
        double s2 = std::max(0.5 * (1 - mu), 1e-15), d = delta(s2), p = std::pow(d, nu);
        double main = (nu * (1 - d) - (1 - p) + (d * (1 - p) - nu * (1 - d)) / s2) / ((1 - d) * (1 - d) * p);
        return std::max(0.0, kInv4Pi * main + kInv4Pi * 0.25 * back_term() * (3 * mu * mu - 1));
    }
    // Probability of a cosine below mu (the published CDF runs from theta = 0).
    double cdf(double mu) const {
        if (mu >= 1) return 1;
        if (mu <= -1) return 0;
        double s2 = 0.5 * (1 - mu), d = delta(s2), p = std::pow(d, nu);
        double from_zero = ((1 - p * d) - (1 - p) * s2) / ((1 - d) * p) + 0.125 * back_term() * mu * (1 - mu * mu);
        return std::clamp(1 - from_zero, 0.0, 1.0);
    }
};

}  // namespace

Phase Phase::henyey_greenstein(float g) {
    Phase p;
    p.kind = PhaseKind::HenyeyGreenstein;
    p.g = clamp_g(g);
    return p;
}

Phase Phase::rayleigh() {
    Phase p;
    p.kind = PhaseKind::Rayleigh;
    return p;
}

Phase Phase::draine(float g, float alpha) {
    Phase p;
    p.kind = PhaseKind::Draine;
    p.g = clamp_g(g);
    p.alpha = std::isfinite(alpha) ? std::clamp(alpha, 0.0f, 1e6f) : 0.0f;
    return p;
}

Phase Phase::fournier_forand(float backscatter, float ior) {
    Phase p;
    p.kind = PhaseKind::FournierForand;
    double B = std::isfinite(backscatter) ? std::clamp(double(std::fabs(backscatter)), 1e-3, 0.499) : 0.1;
    double n = std::isfinite(ior) ? std::clamp(double(ior), 1.001, 1.5) : 1.1;
    double inv_d = 4.0 / (3.0 * (n - 1) * (n - 1)), d90 = 0.5 * inv_d;
    p.ff_inv_d = float(inv_d);
    p.ff_nu = float(-std::log(2 * B * (d90 - 1) + 1) / std::log(d90));
    return p;
}

double Phase::density(double cos_theta) const {
    double mu = std::isfinite(cos_theta) ? std::clamp(cos_theta, -1.0, 1.0) : 1.0;
    switch (kind) {
        case PhaseKind::HenyeyGreenstein: return hg_density(mu, g);
        case PhaseKind::Rayleigh: return 3.0 / 4.0 * kInv4Pi * (1 + mu * mu);
        case PhaseKind::Draine: return draine_density(mu, g, alpha);
        case PhaseKind::FournierForand: return FournierForand{ff_nu, ff_inv_d}.density(mu);
    }
    return 0.0;
}

float Phase::sample_cos(float u) const {
    double uu = std::clamp(double(u), 0.0, 1.0);
    switch (kind) {
        case PhaseKind::HenyeyGreenstein: return float(hg_sample(uu, g));
        case PhaseKind::Rayleigh: {
            // mu^3 + 3 mu = 8u - 4 has the one real root A - 1/A, A = cbrt(z + sqrt(z^2 + 1)),
            // z = 4u - 2; taken for |z| and mirrored, which avoids the cancellation at z < 0.
            double z = 4 * uu - 2, az = std::fabs(z), A = std::cbrt(az + std::sqrt(az * az + 1));
            return float(std::clamp(std::copysign(A - 1 / A, z), -1.0, 1.0));
        }
        case PhaseKind::Draine: {
            double gg = g, aa = alpha;
            auto cdf = [&](double m) { return draine_cdf(m, gg, aa); };
            auto dens = [&](double m) { return kTwoPiD * draine_density(m, gg, aa); };
            return float(invert_cdf(cdf, dens, uu, hg_sample(uu, gg)));
        }
        case PhaseKind::FournierForand: {
            FournierForand ff{ff_nu, ff_inv_d};
            auto cdf = [&](double m) { return ff.cdf(m); };
            auto dens = [&](double m) { return kTwoPiD * ff.density(m); };
            return float(invert_cdf(cdf, dens, uu, 1 - 2 * uu));
        }
    }
    return 1.0f;
}

Vec3 phase_direction(Vec3 travel, float cos_theta, float u) {
    float c = std::clamp(cos_theta, -1.0f, 1.0f), s = safe_sqrt(1.0f - c * c), sp, cp;
    sincos_turns(u, &sp, &cp);
    return normalize(Frame(travel).to_world(Vec3(s * cp, s * sp, c)));
}

}  // namespace cl::render
