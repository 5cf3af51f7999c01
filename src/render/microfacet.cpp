#include "render/microfacet.h"

#include <cmath>

#include "render/sampling.h"

namespace cl::render {
namespace {

// Inverse error function, single-precision approximation of Giles (2010).
float erfinv(float x) {
    float w = -std::log(std::max(1e-30f, (1.0f - x) * (1.0f + x))), p;
    if (w < 5.0f) {
        w = w - 2.5f;
        p = 2.81022636e-08f;
        p = 3.43273939e-07f + p * w;
        p = -3.5233877e-06f + p * w;
        p = -4.39150654e-06f + p * w;
        p = 0.00021858087f + p * w;
        p = -0.00125372503f + p * w;
        p = -0.00417768164f + p * w;
        p = 0.246640727f + p * w;
        p = 1.50140941f + p * w;
    } else {
        w = std::sqrt(w) - 3.0f;
        p = -0.000200214257f;
        p = 0.000100950558f + p * w;
        p = 0.00134934322f + p * w;
        p = -0.00367342844f + p * w;
        p = 0.00573950773f + p * w;
        p = -0.0076224613f + p * w;
        p = 0.00943887047f + p * w;
        p = 1.00167406f + p * w;
        p = 2.83297682f + p * w;
    }
    return p * x;
}

// Beckmann slopes of the visible normals for a stretched direction of cos_theta
// (Jakob's improved inversion of Heitz and d'Eon 2014, as in Mitsuba).
void beckmann_visible_slopes(float cos_theta, float u1, float u2, float* sx, float* sy) {
    constexpr float kInvSqrtPi = 0.56418958354775628695f;
    if (cos_theta > 0.9999f) {  // normal incidence: plain Beckmann slopes
        float r = std::sqrt(-std::log(std::max(1.0f - u1, 1e-30f)));
        float sp, cp;
        sincos_turns(u2, &sp, &cp);
        *sx = r * cp;
        *sy = r * sp;
        return;
    }
    float sin_theta = safe_sqrt(1.0f - cos_theta * cos_theta);
    float tan_theta = sin_theta / cos_theta, cot_theta = 1.0f / tan_theta;
    float maxval = std::erf(cot_theta);
    u1 = std::max(u1, 1e-6f);
    float x = maxval - (maxval + 1.0f) * std::erf(std::sqrt(-std::log(u1)));
    u1 *= 1.0f + maxval + kInvSqrtPi * tan_theta * std::exp(-cot_theta * cot_theta);
    for (int i = 0; i < 3; ++i) {  // Newton steps on the CDF of the slope
        float slope = erfinv(x);
        float value = 1.0f + x + kInvSqrtPi * tan_theta * std::exp(-slope * slope) - u1;
        float derivative = 1.0f - slope * tan_theta;
        x -= value / derivative;
        x = std::min(std::max(x, -0.9999999f), 0.9999999f);
    }
    *sx = erfinv(x);
    *sy = erfinv(2.0f * std::min(u2, 0.9999999f) - 1.0f);
}

}  // namespace

Microfacet::Microfacet(MicrofacetKind k, float alpha_x, float alpha_y)
    : kind(k), ax(std::max(alpha_x, 1e-7f)), ay(std::max(alpha_y, 1e-7f)) {
    ax2_ = ax * ax;
    ay2_ = ay * ay;
    inv_ax2_ = 1.0f / ax2_;
    inv_ay2_ = 1.0f / ay2_;
    inv_pi_axay_ = 1.0f / (kPi * ax * ay);
}

// As before the GGX rewrite, operation for operation: the exponential's tail is denormal
// where the divisions' order matters.
float Microfacet::D_beckmann(Vec3 m) const {
    float c2 = m.z * m.z;
    float ex = m.x * m.x / (ax * ax);
    float ey = m.y * m.y / (ay * ay);
    float d = std::exp(-(ex + ey) / c2) / (kPi * ax * ay * c2 * c2);
    return std::isfinite(d) ? d : 0.0f;
}

float Microfacet::lambda(Vec3 v) const {
    float c2 = v.z * v.z;
    float s2 = std::max(0.0f, 1.0f - c2);
    if (s2 <= 0) return 0.0f;
    if (c2 <= 0) return 1e30f;
    // Alpha in the direction of v's azimuth (projected roughness).
    float a2 = (v.x * v.x * ax2_ + v.y * v.y * ay2_) / s2;
    float tan2 = s2 / c2;
    if (kind == MicrofacetKind::GGX) return 0.5f * (std::sqrt(1.0f + a2 * tan2) - 1.0f);
    float a = 1.0f / std::sqrt(a2 * tan2);  // Beckmann: rational approximation (Walter 2007)
    if (a >= 1.6f) return 0.0f;
    return (1.0f - 1.259f * a + 0.396f * a * a) / (3.535f * a + 2.181f * a * a);
}

// Jakob's Beckmann slopes for the stretched view v, rotated to its azimuth and unstretched.
Vec3 Microfacet::sample_visible_beckmann(Vec3 v, float u1, float u2) const {
    float sx, sy;
    beckmann_visible_slopes(v.z, u1, u2, &sx, &sy);
    // Rotate the slopes to the azimuth of v, then unstretch.
    float sin_t = safe_sqrt(1.0f - v.z * v.z);
    float cphi = sin_t > 1e-7f ? v.x / sin_t : 1.0f, sphi = sin_t > 1e-7f ? v.y / sin_t : 0.0f;
    float rx = cphi * sx - sphi * sy, ry = sphi * sx + cphi * sy;
    return normalize(Vec3(-rx * ax, -ry * ay, 1.0f));
}

float Microfacet::pdf_visible(Vec3 wi, Vec3 m) const {
    if (wi.z <= 0) return 0.0f;
    float dm = dot(wi, m);
    if (dm <= 0) return 0.0f;
    return G1(wi, m) * dm * D(m) / wi.z;
}

}  // namespace cl::render
