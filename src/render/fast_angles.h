#pragma once
// atan2 and acos for the environment's direction mapping, without libm: Cephes' single-
// precision polynomials (S. Moshier, atanf.c and asinf.c), whose relative error is about
// 2e-7 (1-2 ulp), with their branches written as selects. Every escaping ray maps its
// direction through these two; libm's calls (through the PLT, with full argument
// reduction and errno paths) were a quarter of the work of a sample that sees only the
// environment.
#include <cmath>

namespace cl::render {

// atan(t) for t in [0, 1].
inline float atan_unit(float t) {
    // Above tan(pi/8): atan t = pi/4 + atan((t - 1) / (t + 1)), the argument within tan(pi/8).
    const bool high = t > 0.41421356237309504880f;
    const float x = high ? (t - 1.0f) / (t + 1.0f) : t;
    const float z = x * x;
    const float p = (((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z - 3.33329491539e-1f) *
                        z * x +
                    x;
    return high ? 0.78539816339744830962f + p : p;
}

// atan2(y, x) in [-pi, pi]; 0 for y = x = 0.
inline float fast_atan2(float y, float x) {
    const float ax = std::fabs(x), ay = std::fabs(y);
    const float hi = ax > ay ? ax : ay, lo = ax > ay ? ay : ax;
    float r = atan_unit(hi > 0 ? lo / hi : 0.0f);
    r = ay > ax ? 1.57079632679489661923f - r : r;
    r = x < 0 ? 3.14159265358979323846f - r : r;
    return y < 0 ? -r : r;
}

// u - floor(u) for |u| < 1, the same value as u - floor_exact(u) there (-0 and NaN
// included): floor is -1 below 0 and 0 from -0 on, and u - (-1) is u + 1. One compare
// instead of floor_exact's range test, two conversions and a select. The environment's
// u = fast_atan2 * (1 / 2 pi) has |u| <= 0.5000001 (|fast_atan2| <= float(pi)); u minus
// half a texel does not qualify (a one-column map's half texel is 1/2).
inline float wrap_turn(float u) { return u < 0 ? u + 1.0f : u; }

// acos(c) for c in [-1, 1] (clamp first).
inline float fast_acos(float c) {
    // asin on [0, 1/2] by its polynomial; above, acos |c| = 2 asin(sqrt((1 - |c|) / 2)).
    const float a = std::fabs(c);
    const bool high = a > 0.5f;
    const float z = high ? 0.5f * (1.0f - a) : a * a;
    const float x = high ? std::sqrt(z) : a;
    const float s =
        ((((4.2163199048e-2f * z + 2.4181311049e-2f) * z + 4.5470025998e-2f) * z + 7.4953002686e-2f) * z +
         1.6666752422e-1f) *
            z * x +
        x;
    // high: acos|c| = 2 s; else acos|c| = pi/2 - s. acos(-|c|) = pi - acos|c|.
    const float r = high ? 2.0f * s : 1.57079632679489661923f - s;
    return c < 0 ? 3.14159265358979323846f - r : r;
}

}  // namespace cl::render
