#pragma once
// Warps from the unit square to directions, and the MIS weight.
#include <cmath>

#include "render/math.h"

namespace cl::render {

// sin x and cos x for |x| <= pi/4, by their Taylor polynomials to x^9 and x^10: the
// truncation error is below 2e-9, so the result is as accurate as libm's sincosf (about
// one float ulp) without its argument reduction and call (the warps below are hot).
inline void sincos_quarter(float x, float* s, float* c) {
    float x2 = x * x;
    *s = x + x * x2 * (-1.0f / 6 + x2 * (1.0f / 120 + x2 * (-1.0f / 5040 + x2 * (1.0f / 362880))));
    *c = 1.0f + x2 * (-0.5f + x2 * (1.0f / 24 + x2 * (-1.0f / 720 + x2 * (1.0f / 40320 + x2 * (-1.0f / 3628800)))));
}

// sin and cos of 2 pi t for t in [0, 1.25]: t is reduced to the nearest quarter turn
// exactly (4t - q is exact in float), the rest is within pi/4.
inline void sincos_turns(float t, float* s, float* c) {
    float q = floor_exact(4.0f * t + 0.5f);
    float sx, cx;
    sincos_quarter((4.0f * t - q) * (kPi / 2), &sx, &cx);
    // Rotate by q quarter turns with selects, not a switch: q is random, a branch on it
    // would be mispredicted most of the time.
    const int k = int(q);
    const bool odd = k & 1;
    *s = (odd ? cx : sx) * ((k & 2) ? -1.0f : 1.0f);
    *c = (odd ? sx : cx) * (((k + 1) & 2) ? -1.0f : 1.0f);
}

// Cosine-weighted hemisphere around +z (concentric mapping, Shirley-Chiu). In either
// half of the square the angle is within pi/4 of an axis, so one sincos_quarter does.
inline Vec3 sample_cosine_hemisphere(float u1, float u2) {
    float a = 2.0f * u1 - 1.0f, b = 2.0f * u2 - 1.0f;
    if (a == 0 && b == 0) return {0, 0, 1};
    // |a| > |b|: phi = (pi/4)(b/a); else phi = pi/2 - (pi/4)(a/b). Selects rather than
    // branches: which half of the square a sample falls in is random.
    const bool wide = a * a > b * b;
    const float r = wide ? a : b, other = wide ? b : a;
    float s, c;
    sincos_quarter((kPi / 4) * (other / r), &s, &c);
    float x = r * (wide ? c : s), y = r * (wide ? s : c);
    return {x, y, safe_sqrt(1.0f - x * x - y * y)};
}
inline float cosine_hemisphere_pdf(float cos_theta) { return cos_theta > 0 ? cos_theta * kInvPi : 0.0f; }

inline Vec3 sample_uniform_hemisphere(float u1, float u2) {
    float z = u1, r = safe_sqrt(1.0f - z * z), phi = kTwoPi * u2;
    return {r * std::cos(phi), r * std::sin(phi), z};
}
constexpr float kUniformHemispherePdf = 0.5f * kInvPi;

// Direction in a cone of cos^n around +z with pdf (n+1)/(2 pi) cos^n.
inline Vec3 sample_power_cosine(float n, float u1, float u2) {
    float z = std::pow(u1, 1.0f / (n + 1.0f)), r = safe_sqrt(1.0f - z * z), phi = kTwoPi * u2;
    return {r * std::cos(phi), r * std::sin(phi), z};
}

// Veach's power heuristic (beta = 2) for two strategies with one sample each.
inline float power_heuristic(float pdf_a, float pdf_b) {
    float a = pdf_a * pdf_a, b = pdf_b * pdf_b;
    if (!(a > 0)) return 0.0f;
    if (!std::isfinite(a)) return 1.0f;
    return a / (a + b);
}

}  // namespace cl::render
