// The hair lobes of lobe_hair.h: Chiang et al. 2016 and Cycles' hair reflection and
// transmission.
#include <algorithm>
#include <cfloat>
#include <cmath>

#include "render/lobe.h"

namespace cl::render {
namespace {

constexpr double kPiD = 3.14159265358979323846;

// d'Eon et al. 2011's longitudinal lobe of variance v, normalised over cos(theta_i) d theta_i:
//   Mp = exp(-sin_i sin_o / v) I0(cos_i cos_o / v) / (2 v sinh(1 / v)).
// With x = cos_i cos_o / v and 2 v sinh(1/v) = v e^(1/v) (1 - e^(-2/v)) it is
//   Mp = [e^(-x) I0(x)] e^((cos(theta_i + theta_o) - 1) / v) / (v (1 - e^(-2/v))),
// where neither factor overflows or cancels for v down to 1e-7 and x up to 1e7 (the
// pbrt form switches between two expressions at v = 0.1 instead). e^(-x) I0(x) is
// from the polynomials of Abramowitz-Stegun 9.8.1 (x <= 3.75) and 9.8.2 (of
// x^(1/2) e^(-x) I0, above): relative error below 2e-7, finer than the float results
// and some 20x cheaper than std::cyl_bessel_i (about 1 us a call; an evaluation needs four).
double longitudinal(double cos_i, double cos_o, double sin_i, double sin_o, double v) {
    const double x = cos_i * cos_o / v, e = (cos_i * cos_o - sin_i * sin_o - 1.0) / v;
    double m;
    if (x <= 3.75) {
        double t = (x / 3.75) * (x / 3.75);
        double i0 = 1 + t * (3.5156229 + t * (3.0899424 + t * (1.2067492 +
                    t * (0.2659732 + t * (0.0360768 + t * 0.0045813)))));
        m = i0 * std::exp(e - x);
    } else {
        double r = 3.75 / x;
        double p = 0.39894228 + r * (0.01328592 + r * (0.00225319 + r * (-0.00157565 + r * (0.00916281 +
                   r * (-0.02057706 + r * (0.02635537 + r * (-0.01647633 + r * 0.00392377)))))));
        m = p / std::sqrt(x) * std::exp(e);
    }
    // 1 - e^(-2/v) is 1 in double once 2/v > 40.
    return m / (v < 0.05 ? v : v * -std::expm1(-2.0 / v));
}

// The logistic of scale s, trimmed to [-pi, pi] and renormalised (its mass there is
// tanh(pi / 2s)).
float trimmed_logistic(float x, float s) {
    float e = std::exp(-std::fabs(x) / s);
    float mass = s < 0.17f ? 1.0f : std::tanh(kPi / (2 * s));  // tanh(x > 9.2) is 1 in float
    return e / (s * (1 + e) * (1 + e) * mass);
}

// Inverts the logistic CDF 1 / (1 + e^(-x/s)) between its values at -pi and pi.
float sample_trimmed_logistic(float u, float s) {
    float lo = 1 / (1 + std::exp(kPi / s));
    float c = lo + u * (1 - 2 * lo);
    float x = -s * std::log(1 / c - 1);
    return std::clamp(x, -kPi, kPi);
}

inline float wrap_pi(float a) { return std::remainder(a, kTwoPi); }

// Everything the Chiang lobe derives from the viewer direction alone.
struct HairView {
    float phi_o = 0, gamma_o = 0, gamma_t = 0;
    float sin_o[4], cos_o[4];  // theta_o rotated by each lobe's scale tilt (p = 3: none)
    Rgb ap[4];                 // attenuation of p = 0, 1, 2 and of p >= 3
    float select[4];           // lobe sampling probabilities, from tint x ap
};

// The exit azimuth of path p relative to the viewer's.
inline float exit_azimuth(int p, const HairView& h) { return 2 * p * h.gamma_t - 2 * h.gamma_o + p * kPi; }

inline int tint_of(int p) { return std::min(p, 2); }

bool view(const ChiangHairLobe& l, Vec3 wi, HairView& h) {
    const float sin_o = std::clamp(wi.x, -1.0f, 1.0f), cos_o = safe_sqrt(1 - sin_o * sin_o);
    h.phi_o = std::atan2(wi.z, wi.y);
    // The offset across the fibre, the normal taken on the viewer's side (lobe_hair.h).
    const float r = std::sqrt(wi.y * wi.y + wi.z * wi.z);
    const float off = r > 1e-12f ? std::clamp((wi.z >= 0 ? -wi.y : wi.y) / r, -1.0f, 1.0f) : 0.0f;
    h.gamma_o = std::asin(off);
    const float eta = l.eta;
    // Refraction: theta by Snell's law, gamma in the cross-section with Bravais' index.
    const float sin_t = sin_o / eta, cos_t = safe_sqrt(1 - sin_t * sin_t);
    const float eta_p = safe_sqrt(eta * eta - sin_o * sin_o) / std::max(cos_o, 1e-7f);
    const float sin_gt = eta_p > 0 ? std::clamp(off / eta_p, -1.0f, 1.0f) : 0.0f;
    const float cos_gt = safe_sqrt(1 - sin_gt * sin_gt);
    h.gamma_t = std::asin(sin_gt);

    const float f = fresnel_dielectric(cos_o * safe_sqrt(1 - off * off), eta);
    const float chord = 2 * cos_gt / std::max(cos_t, 1e-7f);
    Rgb T;
    for (int c = 0; c < 3; ++c) T[c] = std::exp(-l.sigma_a[c] * chord);
    h.ap[0] = Rgb(f);
    h.ap[1] = T * ((1 - f) * (1 - f));
    h.ap[2] = h.ap[1] * T * f;
    for (int c = 0; c < 3; ++c) {
        float den = 1 - T[c] * f;  // the geometric series of the higher orders
        h.ap[3][c] = den > 0 ? h.ap[2][c] * T[c] * f / den : 0.0f;
    }

    // The cuticle scales' tilt: R turns by -2 alpha, TT by alpha, TRT by 4 alpha (as pbrt-v3).
    const float ss[3] = {-l.sin_tilt[1], l.sin_tilt[0], l.sin_tilt[2]};
    const float cc[3] = {l.cos_tilt[1], l.cos_tilt[0], l.cos_tilt[2]};
    for (int p = 0; p < 3; ++p) {
        h.sin_o[p] = sin_o * cc[p] + cos_o * ss[p];
        h.cos_o[p] = std::fabs(cos_o * cc[p] - sin_o * ss[p]);
    }
    h.sin_o[3] = sin_o;
    h.cos_o[3] = cos_o;

    float total = 0;
    for (int p = 0; p < 4; ++p) {
        float s = average(l.tint[tint_of(p)] * h.ap[p]);
        h.select[p] = std::isfinite(s) && s > 0 ? s : 0.0f;
        total += h.select[p];
    }
    if (!(total > 0) || !std::isfinite(total)) return false;
    for (float& s : h.select) s /= total;
    return true;
}

}  // namespace

// ---- Chiang ---------------------------------------------------------------------------
void ChiangHairLobe::set_tilt(float alpha) {
    if (!std::isfinite(alpha)) alpha = 0;
    for (int k = 0; k < 3; ++k) {
        sin_tilt[k] = std::sin(alpha * float(1 << k));
        cos_tilt[k] = std::cos(alpha * float(1 << k));
    }
}

namespace {

// f |cos| and the density towards wo, for the viewer quantities h.
Rgb eval_pdf_seen(const ChiangHairLobe& l, const HairView& h, Vec3 wo, float* pdf) {
    *pdf = 0;
    const double sin_i = std::clamp(double(wo.x), -1.0, 1.0), cos_i = std::sqrt(std::max(0.0, 1 - sin_i * sin_i));
    const float dphi = std::atan2(wo.z, wo.y) - h.phi_o;
    Rgb f(0.0f);
    double density = 0;
    for (int p = 0; p < 4; ++p) {
        if (h.select[p] == 0) continue;  // tint x ap is 0 in every channel
        double m = longitudinal(cos_i, h.cos_o[p], sin_i, h.sin_o[p], l.v[tint_of(p)]);
        double n = p < 3 ? trimmed_logistic(wrap_pi(dphi - exit_azimuth(p, h)), l.s[p]) : 0.5 / kPiD;
        float mn = float(m * n);
        f += l.tint[tint_of(p)] * h.ap[p] * mn;
        density += h.select[p] * double(mn);
    }
    if (!is_finite(f) || !(density <= double(FLT_MAX))) return Rgb(0.0f);  // NaN or beyond float
    *pdf = float(density);
    return f;
}

}  // namespace

Rgb ChiangHairLobe::eval_pdf(Vec3 wi, Vec3 wo, float* pdf) const {
    HairView h;
    if (!view(*this, wi, h)) {
        *pdf = 0;
        return Rgb(0.0f);
    }
    return eval_pdf_seen(*this, h, wo, pdf);
}

bool ChiangHairLobe::sample(Vec3 wi, Vec3 u, LobeSample& out) const {
    HairView h;
    if (!view(*this, wi, h)) return false;
    // The lobe from u.x; what is left of u.x, rescaled, drives the azimuth.
    // Rounding past the end keeps the last lobe that can be chosen.
    int p = 3;
    float rest = u.x;
    for (int k = 0; k < 4; ++k) {
        if (h.select[k] == 0) continue;
        p = k;
        if (rest < h.select[k]) break;
        rest -= h.select[k];
    }
    const float u_phi = std::clamp(rest / h.select[p], 0.0f, 0.99999994f);

    // Mp: cos of the angle to the (tilted) specular cone, then a uniform turn around it.
    const double var = v[tint_of(p)], u1 = std::max(double(u.y), 1e-12);
    const double cos_c = std::clamp(1 + var * std::log(u1 + (1 - u1) * std::exp(-2 / var)), -1.0, 1.0);
    const double sin_c = std::sqrt(std::max(0.0, 1 - cos_c * cos_c));
    const double turn = std::cos(2 * kPiD * double(u.z));
    const double sin_i = std::clamp(-cos_c * h.sin_o[p] + sin_c * turn * h.cos_o[p], -1.0, 1.0);
    const double cos_i = std::sqrt(std::max(0.0, 1 - sin_i * sin_i));

    const float dphi = p < 3 ? exit_azimuth(p, h) + sample_trimmed_logistic(u_phi, s[p]) : kTwoPi * u_phi;
    const float phi_i = h.phi_o + dphi;
    out.wo = Vec3(float(sin_i), float(cos_i) * std::cos(phi_i), float(cos_i) * std::sin(phi_i));
    Rgb f = eval_pdf_seen(*this, h, out.wo, &out.pdf);
    if (!(out.pdf > 0)) return false;
    out.weight = f * (1.0f / out.pdf);
    out.delta = false;
    out.eta = 1;
    return is_finite(out.weight);
}

Rgb ChiangHairLobe::albedo(Vec3 wi) const {
    HairView h;
    if (!view(*this, wi, h)) return Rgb(0.0f);
    Rgb a(0.0f);
    for (int p = 0; p < 4; ++p) a += tint[tint_of(p)] * h.ap[p];
    return a;
}

// ---- Cycles hair reflection / transmission ---------------------------------------------
namespace {

inline float cycles_roughness(float r) { return r > 1e-3f ? std::min(r, 1.0f) : 1e-3f; }

// The angles of the Cauchy lobe in t = theta_h - offset: its bounds over theta_i in
// [-pi/2, pi/2] (as atan(t / r1)), for the viewer's theta_r.
struct CauchyRange {
    float theta_r, lo, hi;
};
CauchyRange cauchy_range(float sin_r, float offset, float r1) {
    CauchyRange c;
    c.theta_r = std::asin(std::clamp(sin_r, -1.0f, 1.0f));
    c.hi = std::atan(((kPi / 2 + c.theta_r) * 0.5f - offset) / r1);
    c.lo = std::atan(((-kPi / 2 + c.theta_r) * 0.5f - offset) / r1);
    return c;
}

// Transmission's azimuthal normalisation: the Cauchy mass of pi -+ pi/2.
inline float cauchy_phi_mass(float r2) { return 2 * std::atan(kPi / (2 * r2)); }

}  // namespace

Rgb CyclesHairLobe::eval_pdf(Vec3 wi, Vec3 wo, float* pdf) const {
    *pdf = 0;
    const float ri = std::sqrt(wi.y * wi.y + wi.z * wi.z), ro = std::sqrt(wo.y * wo.y + wo.z * wo.z);
    if (!(ri > 1e-7f) || !(ro > 1e-7f)) return Rgb(0.0f);  // along the fibre: no azimuth
    const float r1 = cycles_roughness(roughness1), r2 = cycles_roughness(roughness2);
    const float off = std::isfinite(offset) ? offset : 0.0f;
    const float theta_i = std::asin(std::clamp(wo.x, -1.0f, 1.0f));
    if (kPi / 2 - std::fabs(theta_i) < 1e-3f) return Rgb(0.0f);
    const CauchyRange c = cauchy_range(wi.x, off, r1);
    const float t = 0.5f * (theta_i + c.theta_r) - off;
    const float theta_pdf = r1 / (2 * (t * t + r1 * r1) * (c.hi - c.lo) * std::cos(theta_i));
    const float cos_phi = std::clamp((wi.y * wo.y + wi.z * wo.z) / (ri * ro), -1.0f, 1.0f);
    float phi_pdf;
    if (!transmit) {
        if (cos_phi < 0) return Rgb(0.0f);
        float x = std::acos(cos_phi) / (2 * r2);  // the sampled |phi| reaches pi r2
        if (x > kPi / 2) return Rgb(0.0f);
        phi_pdf = std::cos(x) / (4 * r2);
    } else {
        if (cos_phi > 0) return Rgb(0.0f);
        float p = kPi - std::acos(cos_phi);
        phi_pdf = r2 / (cauchy_phi_mass(r2) * (p * p + r2 * r2));
    }
    const float d = phi_pdf * theta_pdf;
    if (!(d > 0) || !std::isfinite(d)) return Rgb(0.0f);
    *pdf = d;
    return Rgb(d);
}

bool CyclesHairLobe::sample(Vec3 wi, Vec3 u, LobeSample& out) const {
    const float ri = std::sqrt(wi.y * wi.y + wi.z * wi.z);
    if (!(ri > 1e-7f)) return false;
    const float r1 = cycles_roughness(roughness1), r2 = cycles_roughness(roughness2);
    const float off = std::isfinite(offset) ? offset : 0.0f;
    // Azimuths are measured from the viewer's direction across the fibre.
    const Vec3 locy(0, wi.y / ri, wi.z / ri), locx(0, locy.z, -locy.y);  // locx = locy x tangent
    const CauchyRange c = cauchy_range(wi.x, off, r1);
    const float t = r1 * std::tan(u.x * (c.hi - c.lo) + c.lo);
    const float theta_i = 2 * (t + off) - c.theta_r;
    const float phi = transmit ? kPi + r2 * std::tan(cauchy_phi_mass(r2) * (u.y - 0.5f))
                               : 2 * r2 * std::asin(std::clamp(1 - 2 * u.y, -1.0f, 1.0f));
    const float ct = std::cos(theta_i);
    out.wo = locy * (std::cos(phi) * ct) - locx * (std::sin(phi) * ct) + Vec3(std::sin(theta_i), 0, 0);
    Rgb f = eval_pdf(wi, out.wo, &out.pdf);
    if (!(out.pdf > 0)) return false;
    out.weight = f * (1.0f / out.pdf);
    out.delta = false;
    out.eta = 1;
    return is_finite(out.weight);
}

Rgb CyclesHairLobe::albedo(Vec3 wi) const {
    if (!(wi.y * wi.y + wi.z * wi.z > 1e-14f)) return Rgb(0.0f);
    if (transmit) return Rgb(1.0f);
    // Reflection keeps the viewer's side, |phi| <= pi/2: all of phi = 2 r2 asin(1 - 2u)
    // while r2 <= 1/2, else the mass of |asin| <= pi / (4 r2), which is sin(pi / (4 r2)).
    const float r2 = cycles_roughness(roughness2);
    return Rgb(r2 <= 0.5f ? 1.0f : std::sin(kPi / (4 * r2)));
}

}  // namespace cl::render
