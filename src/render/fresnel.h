#pragma once
// Unpolarised Fresnel reflectance: exact dielectric and conductor (complex IOR)
// formulas as in Mitsuba 3, and the generalised Schlick form of MaterialX.
#include <xmmintrin.h>

#include <cmath>

#include "render/math.h"

namespace cl::render {

// Dielectric reflectance for |cos| = c on the incident side and relative IOR eta
// (transmitted / incident). eta == 1 gives 0; total internal reflection gives 1.
// If `cos_t` is given it receives the cosine of the refracted direction (>= 0).
inline float fresnel_dielectric(float c, float eta, float* cos_t = nullptr) {
    c = std::min(1.0f, std::fabs(c));
    if (!(eta > 0) || eta == 1.0f) {
        if (cos_t) *cos_t = c;
        return eta == 1.0f ? 0.0f : 1.0f;
    }
    float ct2 = 1.0f - (1.0f - c * c) / (eta * eta);
    if (ct2 <= 0) {
        if (cos_t) *cos_t = 0;
        return 1.0f;
    }
    float ct = std::sqrt(ct2);
    if (cos_t) *cos_t = ct;
    float rs = (c - eta * ct) / (c + eta * ct);
    float rp = (eta * c - ct) / (eta * c + ct);
    return clamp01(0.5f * (rs * rs + rp * rp));
}

// Conductor reflectance, complex IOR eta + i k, cosine c to the microfacet normal.
inline float fresnel_conductor(float c, float eta, float k) {
    c = std::min(1.0f, std::fabs(c));
    float c2 = c * c, s2 = 1.0f - c2;
    float t1 = eta * eta - k * k - s2;
    float a2b2 = std::sqrt(std::max(0.0f, t1 * t1 + 4.0f * eta * eta * k * k));
    float a = safe_sqrt(0.5f * (a2b2 + t1));
    float rs_num = a2b2 + c2 - 2.0f * c * a, rs_den = a2b2 + c2 + 2.0f * c * a;
    float rs = rs_den > 0 ? rs_num / rs_den : 1.0f;
    float rp_num = a2b2 * c2 + s2 * s2 - 2.0f * c * a * s2, rp_den = a2b2 * c2 + s2 * s2 + 2.0f * c * a * s2;
    float rp = rp_den > 0 ? rs * rp_num / rp_den : rs;
    return clamp01(0.5f * (rs + rp));
}
// The three channels at once, in the lanes of one SSE register: the scalar formula
// above with its two divisions folded into one, 0.5 (rs + rp) = 0.5 rs_num (rp_den +
// rp_num) / (rs_den rp_den), and rp_den + rp_num = 2 (a2b2 c^2 + s2^2). It agrees with
// the scalar form to float rounding (tests/render/test_fresnel.cpp); where the product
// of the denominators is not a positive finite float (IORs beyond 1e9, Inf, NaN or
// zero) the lanes take the scalar form's two divisions instead. It is the hottest
// function of rough conductors.
inline Rgb fresnel_conductor(float c, Rgb eta, Rgb k) {
    using F4 = float __attribute__((vector_size(16)));
    c = std::min(1.0f, std::fabs(c));
    const float c2 = c * c, s2 = 1.0f - c2, two_c = 2.0f * c, s2s2 = s2 * s2;
    const F4 e = {eta.x, eta.y, eta.z, eta.x}, kk = {k.x, k.y, k.z, k.x};  // lane 3 repeats lane 0
    const F4 zero = {0, 0, 0, 0}, one = zero + 1.0f, fmax = zero + 3.40282347e38f;
    F4 t1 = e * e - kk * kk - s2;
    F4 q = t1 * t1 + 4.0f * e * e * kk * kk;
    F4 a2b2 = F4(_mm_sqrt_ps(__m128(zero < q ? q : zero)));  // std::max(0, q): NaN -> 0
    F4 h = 0.5f * (a2b2 + t1);
    F4 a = F4(_mm_sqrt_ps(__m128(zero < h ? h : zero)));
    F4 rs_num = a2b2 + c2 - two_c * a, rs_den = a2b2 + c2 + two_c * a;
    F4 rp_half = a2b2 * c2 + s2s2, rp_cross = two_c * a * s2;
    F4 rp_den = rp_half + rp_cross;
    F4 den = rs_den * rp_den;
    F4 r;
    if (_mm_movemask_ps(__m128((den > zero) & (den <= fmax))) == 0xF) {
        r = rs_num * rp_half / den;  // 0.5 rs_num (2 rp_half) / den
    } else {
        F4 rs = rs_den > zero ? rs_num / rs_den : one;
        F4 rp = rp_den > zero ? rs * (rp_half - rp_cross) / rp_den : rs;
        r = 0.5f * (rs + rp);
    }
    r = zero < r ? r : zero;  // clamp01, as std::min(1, std::max(0, r))
    r = r < one ? r : one;
    return {r[0], r[1], r[2]};
}

// Whether fresnel_conductor(c, eta, k) is exactly 1 for every c: eta = 0 and k = 1 in
// each channel. Then t1 = -(1 + s2), sqrt(t1 t1) = |t1| exactly (binary floating
// point), so a = 0, rs_num = rs_den and rp_half = rp_den, with den near 2 (no FTZ
// effect): the quotient is den / den = 1. Checked for all 2^32 cosines, FTZ/DAZ on and
// off (tests/render/test_conductor_unit.cpp checks [0.5, 1] and the extremes).
inline bool conductor_is_unit(Rgb eta, Rgb k) {
    return eta.x == 0 && eta.y == 0 && eta.z == 0 && k.x == 1 && k.y == 1 && k.z == 1;
}

// MaterialX generalized_schlick: F = f0 + (f90 - f0) (1 - c)^exponent.
inline Rgb fresnel_schlick(float c, Rgb f0, Rgb f90, float exponent) {
    float m = std::pow(clamp01(1.0f - std::fabs(c)), std::max(exponent, 0.0f));
    return f0 + (f90 - f0) * m;
}

}  // namespace cl::render
