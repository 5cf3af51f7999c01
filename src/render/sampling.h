#pragma once
// Warps from the unit square to directions, and the MIS weight.
#include <cmath>

#include "render/math.h"

namespace cl::render {

// Cosine-weighted hemisphere around +z (concentric mapping, Shirley-Chiu).
inline Vec3 sample_cosine_hemisphere(float u1, float u2) {
    float a = 2.0f * u1 - 1.0f, b = 2.0f * u2 - 1.0f;
    float r, phi;
    if (a == 0 && b == 0) return {0, 0, 1};
    if (a * a > b * b) {
        r = a;
        phi = (kPi / 4) * (b / a);
    } else {
        r = b;
        phi = (kPi / 2) - (kPi / 4) * (a / b);
    }
    float x = r * std::cos(phi), y = r * std::sin(phi);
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
