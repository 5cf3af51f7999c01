#pragma once
// The scalar maths of every foldable built-in, shared by the batched evaluator
// (src/eval/evaluator.cpp, which calls these per lane inside its loops) and the
// constant folder (src/algebra/fold.cpp), so that a folded constant and an
// evaluated value never differ (tests/eval/test_fold_agrees.cpp checks every
// foldable built-in). Header-only, so cl_algebra does not depend on cl_eval.
//
// Semantics follow OSL's "safe" maths (stdosl.h / opnoise / dual.h), not the C
// library, because a shader can legally feed any value:
//   a / 0 = 0, a % 0 = 0, fmod(a, 0) = 0, sqrt(x < 0) = 0, inversesqrt(x <= 0) = 0,
//   log(x <= 0) = log(FLT_MIN), asin/acos clamp their input to [-1, 1],
//   pow(x, 0) = 1, pow(0, y) = 0, pow(x < 0, non-integer y) = 0.
// Ints are evaluated as floats (exact up to 2^24); int division truncates like C.
// Comparisons and logic return 0 or 1.
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "algebra/builtins.h"

namespace cl::k {

constexpr float kPi = 3.14159265358979323846f;

// ---- arithmetic ------------------------------------------------------------
inline float neg(float a) { return -a; }
inline float add(float a, float b) { return a + b; }
inline float sub(float a, float b) { return a - b; }
inline float mul(float a, float b) { return a * b; }
inline float div(float a, float b) { return b != 0.0f ? a / b : 0.0f; }
// Integer division truncates toward zero (C, OSL int semantics).
inline float idiv(float a, float b) { return b != 0.0f ? std::trunc(a / b) : 0.0f; }
// Float modulo is floored (OSL mod()): the result has the sign of b.
inline float mod(float a, float b) { return b != 0.0f ? a - b * std::floor(a / b) : 0.0f; }
// Int modulo truncates (C, OSL int %): the result has the sign of a.
inline float imod(float a, float b) { return b != 0.0f ? std::fmod(a, b) : 0.0f; }
inline float fmod_(float a, float b) { return b != 0.0f ? std::fmod(a, b) : 0.0f; }

inline float eq(float a, float b) { return a == b ? 1.0f : 0.0f; }
inline float ne(float a, float b) { return a != b ? 1.0f : 0.0f; }
inline float lt(float a, float b) { return a < b ? 1.0f : 0.0f; }
inline float le(float a, float b) { return a <= b ? 1.0f : 0.0f; }
inline float gt(float a, float b) { return a > b ? 1.0f : 0.0f; }
inline float ge(float a, float b) { return a >= b ? 1.0f : 0.0f; }
inline float and_(float a, float b) { return (a != 0.0f && b != 0.0f) ? 1.0f : 0.0f; }
inline float or_(float a, float b) { return (a != 0.0f || b != 0.0f) ? 1.0f : 0.0f; }
inline float not_(float a) { return a == 0.0f ? 1.0f : 0.0f; }
inline float select(float c, float a, float b) { return c != 0.0f ? a : b; }
// Comparisons of triples: == and the orderings hold when they hold for every
// component; != is the negation of ==.
inline float all3(float x, float y, float z) { return and_(and_(x, y), z); }
// float -> int conversion truncates (OSL int(x)).
inline float to_int(float a) { return std::trunc(a); }

// Integer bit operators on ints carried as floats (exact up to 2^24).
inline int32_t to_i32(float a) { return a >= 2147483520.0f ? INT32_MAX : (a <= -2147483648.0f ? INT32_MIN : static_cast<int32_t>(a)); }
inline float bitand_(float a, float b) { return static_cast<float>(to_i32(a) & to_i32(b)); }
inline float bitor_(float a, float b) { return static_cast<float>(to_i32(a) | to_i32(b)); }
inline float bitxor_(float a, float b) { return static_cast<float>(to_i32(a) ^ to_i32(b)); }
inline float bitnot_(float a) { return static_cast<float>(~to_i32(a)); }
// Shifts by 0..31 (C leaves other counts undefined; they clamp here).
inline float shl(float a, float b) {
    int32_t n = to_i32(b);
    n = n < 0 ? 0 : (n > 31 ? 31 : n);
    return static_cast<float>(static_cast<int32_t>(static_cast<uint32_t>(to_i32(a)) << n));
}
inline float shr(float a, float b) {
    int32_t n = to_i32(b);
    n = n < 0 ? 0 : (n > 31 ? 31 : n);
    return static_cast<float>(to_i32(a) >> n);
}

// ---- math --------------------------------------------------------------------
inline float clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }
inline float sin_(float a) { return std::sin(a); }
inline float cos_(float a) { return std::cos(a); }
inline float tan_(float a) { return std::tan(a); }
inline float asin_(float a) { return std::asin(clampf(a, -1.0f, 1.0f)); }
inline float acos_(float a) { return std::acos(clampf(a, -1.0f, 1.0f)); }
inline float atan_(float a) { return std::atan(a); }
inline float atan2_(float y, float x) { return std::atan2(y, x); }
inline float sinh_(float a) { return std::sinh(a); }
inline float cosh_(float a) { return std::cosh(a); }
inline float tanh_(float a) { return std::tanh(a); }
inline float exp_(float a) { return std::exp(a); }
inline float exp2_(float a) { return std::exp2(a); }
inline float expm1_(float a) { return std::expm1(a); }
inline float log_(float a) { return std::log(a > FLT_MIN ? a : FLT_MIN); }
inline float log2_(float a) { return std::log2(a > FLT_MIN ? a : FLT_MIN); }
inline float log10_(float a) { return std::log10(a > FLT_MIN ? a : FLT_MIN); }
inline float logb_(float a, float base) { return div(log_(a), log_(base)); }  // log(x, base)
inline float pow_(float x, float y) {
    if (y == 0.0f) return 1.0f;
    if (x == 0.0f) return 0.0f;
    if (x < 0.0f && std::trunc(y) != y) return 0.0f;
    return std::pow(x, y);
}
inline float sqrt_(float a) { return a > 0.0f ? std::sqrt(a) : 0.0f; }
inline float inversesqrt(float a) { return a > 0.0f ? 1.0f / std::sqrt(a) : 0.0f; }
inline float cbrt_(float a) { return std::cbrt(a); }
inline float abs_(float a) { return std::fabs(a); }
inline float sign(float a) { return a > 0.0f ? 1.0f : (a < 0.0f ? -1.0f : 0.0f); }
inline float floor_(float a) { return std::floor(a); }
inline float ceil_(float a) { return std::ceil(a); }
inline float round_(float a) { return std::round(a); }  // halves away from zero, as OSL
inline float trunc_(float a) { return std::trunc(a); }
inline float min_(float a, float b) { return b < a ? b : a; }
inline float max_(float a, float b) { return a < b ? b : a; }
inline float clamp(float x, float lo, float hi) { return min_(max_(x, lo), hi); }
inline float mix(float a, float b, float t) { return a * (1.0f - t) + b * t; }
inline float step(float edge, float x) { return x < edge ? 0.0f : 1.0f; }
inline float smoothstep(float e0, float e1, float x) {
    if (x < e0) return 0.0f;
    if (x >= e1) return 1.0f;
    float t = (x - e0) / (e1 - e0);
    return t * t * (3.0f - 2.0f * t);
}
inline float linearstep(float e0, float e1, float x) {
    if (x < e0) return 0.0f;
    if (x >= e1) return 1.0f;
    return (x - e0) / (e1 - e0);
}
// OSL's smooth_linearstep: a linear ramp whose corners are rounded over +-eps.
inline float smooth_linearstep(float e0, float e1, float x_, float eps_) {
    if (eps_ <= 0.0f) return linearstep(e0, e1, x_);
    float width_inv = 1.0f / (e1 - e0);
    float x = (x_ - e0) * width_inv;
    float eps = eps_ * width_inv;
    auto rampup = [](float v, float r) { return 0.5f / r * v * v; };
    if (x <= -eps) return 0.0f;
    if (x >= eps && x <= 1.0f - eps) return x;
    if (x >= 1.0f + eps) return 1.0f;
    if (x < eps) return rampup(x + eps, 2.0f * eps);
    return 1.0f - rampup(1.0f + eps - x, 2.0f * eps);
}
inline float radians(float a) { return a * (kPi / 180.0f); }
inline float degrees(float a) { return a * (180.0f / kPi); }
inline float hypot2(float a, float b) { return std::hypot(a, b); }
inline float hypot3(float a, float b, float c) { return std::sqrt(a * a + b * b + c * c); }
inline float erf_(float a) { return std::erf(a); }
inline float erfc_(float a) { return std::erfc(a); }
// Bit tests, so that -ffast-math elsewhere cannot remove them.
inline uint32_t bits(float a) {
    uint32_t u;
    std::memcpy(&u, &a, 4);
    return u;
}
inline float isnan_(float a) { return (bits(a) & 0x7fffffffu) > 0x7f800000u ? 1.0f : 0.0f; }
inline float isinf_(float a) { return (bits(a) & 0x7fffffffu) == 0x7f800000u ? 1.0f : 0.0f; }
inline float isfinite_(float a) { return (bits(a) & 0x7f800000u) != 0x7f800000u ? 1.0f : 0.0f; }

// ---- triples -------------------------------------------------------------------
struct V3 {
    float x, y, z;
};
inline float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline float length(V3 a) { return std::sqrt(dot(a, a)); }
inline float distance(V3 a, V3 b) { return length({a.x - b.x, a.y - b.y, a.z - b.z}); }
// normalize(0) = 0 (OSL).
inline V3 normalize(V3 a) {
    float l = length(a);
    if (l == 0.0f) return {0.0f, 0.0f, 0.0f};
    float s = 1.0f / l;
    return {a.x * s, a.y * s, a.z * s};
}
// faceforward(N, I, Nref): N flipped to face against I.
inline V3 faceforward(V3 n, V3 i, V3 nref) { return dot(i, nref) > 0.0f ? V3{-n.x, -n.y, -n.z} : n; }
inline V3 reflect(V3 i, V3 n) {
    float d = 2.0f * dot(n, i);
    return {i.x - d * n.x, i.y - d * n.y, i.z - d * n.z};
}
// OSL's refract; total internal reflection gives 0.
inline V3 refract(V3 i, V3 n, float eta) {
    float idn = dot(i, n);
    float kk = 1.0f - eta * eta * (1.0f - idn * idn);
    if (kk < 0.0f) return {0.0f, 0.0f, 0.0f};
    float s = eta * idn + std::sqrt(kk);
    return {eta * i.x - s * n.x, eta * i.y - s * n.y, eta * i.z - s * n.z};
}
// rotate(p, angle, a, b): rotation by `angle` radians about the axis through a and b
// (OSL stdosl.h; the 3-argument form passes a = 0 and b = axis).
inline V3 rotate(V3 p, float angle, V3 a, V3 b) {
    V3 ax = normalize({b.x - a.x, b.y - a.y, b.z - a.z});
    float s = std::sin(angle), c = std::cos(angle), c1 = 1.0f - c;
    float x = ax.x, y = ax.y, z = ax.z;
    V3 q{p.x - a.x, p.y - a.y, p.z - a.z};
    // Row vector times OSL's matrix M (p * M), i.e. Rodrigues' formula.
    V3 r{q.x * (x * x + (1.0f - x * x) * c) + q.y * (x * y * c1 - z * s) + q.z * (x * z * c1 + y * s),
         q.x * (x * y * c1 + z * s) + q.y * (y * y + (1.0f - y * y) * c) + q.z * (y * z * c1 - x * s),
         q.x * (x * z * c1 - y * s) + q.y * (y * z * c1 + x * s) + q.z * (z * z + (1.0f - z * z) * c)};
    return {r.x + a.x, r.y + a.y, r.z + a.z};
}
// Rec. 709 luminance, OSL's default colour system.
inline float luminance(V3 c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }

// ---- colour spectra ------------------------------------------------------------
// CIE 1931 2-degree colour matching functions, the multi-lobe Gaussian fit of
// Wyman, Sloan and Shirley (JCGT 2013). OSL tabulates the CIE data instead, so
// blackbody() and wavelength_color() differ from OSL by up to ~1% (documented).
inline V3 cie_xyz(float lambda_nm) {
    auto g = [](float x, float mu, float s1, float s2) {
        float t = (x - mu) / (x < mu ? s1 : s2);
        return std::exp(-0.5f * t * t);
    };
    float x = 1.056f * g(lambda_nm, 599.8f, 37.9f, 31.0f) + 0.362f * g(lambda_nm, 442.0f, 16.0f, 26.7f) -
              0.065f * g(lambda_nm, 501.1f, 20.4f, 26.2f);
    float y = 0.821f * g(lambda_nm, 568.8f, 46.9f, 40.5f) + 0.286f * g(lambda_nm, 530.9f, 16.3f, 31.1f);
    float z = 1.217f * g(lambda_nm, 437.0f, 11.8f, 36.0f) + 0.681f * g(lambda_nm, 459.0f, 26.0f, 13.8f);
    return {x, y, z};
}
// XYZ -> linear Rec. 709 RGB (D65).
inline V3 xyz_to_rgb(V3 c) {
    return {3.2404542f * c.x - 1.5371385f * c.y - 0.4985314f * c.z,
            -0.9692660f * c.x + 1.8760108f * c.y + 0.0415560f * c.z,
            0.0556434f * c.x - 0.2040259f * c.y + 1.0572252f * c.z};
}
// wavelength_color(nm): the colour of a monochromatic light, scaled like OSL
// (1/2.52 so that the sum over the visible range is about white), negatives clamped.
inline V3 wavelength_color(float lambda_nm) {
    V3 rgb = xyz_to_rgb(cie_xyz(lambda_nm));
    const float s = 1.0f / 2.52f;
    return {max_(rgb.x * s, 0.0f), max_(rgb.y * s, 0.0f), max_(rgb.z * s, 0.0f)};
}
// blackbody(T): the colour of a black body at T kelvin, normalised to luminance 1
// (OSL returns the chromaticity at unit luminance as well), negatives clamped.
inline V3 blackbody(float kelvin) {
    if (!(kelvin > 1.0f)) return {0.0f, 0.0f, 0.0f};
    // Planck's law integrated against the CMFs over 380..780 nm in 5 nm steps.
    const double c1 = 3.74183e-16, c2 = 1.4388e-2;
    double X = 0, Y = 0, Z = 0;
    for (int l = 380; l <= 780; l += 5) {
        double lm = l * 1e-9;
        double b = c1 / (lm * lm * lm * lm * lm * (std::exp(c2 / (lm * kelvin)) - 1.0));
        V3 m = cie_xyz(static_cast<float>(l));
        X += b * m.x, Y += b * m.y, Z += b * m.z;
    }
    if (!(Y > 0.0)) return {0.0f, 0.0f, 0.0f};
    V3 rgb = xyz_to_rgb({float(X / Y), 1.0f, float(Z / Y)});
    return {max_(rgb.x, 0.0f), max_(rgb.y, 0.0f), max_(rgb.z, 0.0f)};
}


// ---- colour models of transformc (OSL: "rgb", "hsv", "hsl", "YIQ", "XYZ", "xyY") ----
enum class ColorModel : uint8_t { RGB, HSV, HSL, YIQ, XYZ, xyY };
inline bool color_model_from_name(const char* n, ColorModel& m) {
    auto is = [&](const char* a) { return std::strcmp(n, a) == 0; };
    if (is("rgb") || is("RGB") || is("linear") || is("scene_linear")) m = ColorModel::RGB;
    else if (is("hsv")) m = ColorModel::HSV;
    else if (is("hsl")) m = ColorModel::HSL;
    else if (is("YIQ")) m = ColorModel::YIQ;
    else if (is("XYZ")) m = ColorModel::XYZ;
    else if (is("xyY")) m = ColorModel::xyY;
    else return false;
    return true;
}
inline V3 hsv_to_rgb(V3 c) {
    float h = c.x, s = c.y, v = c.z;
    if (s <= 0.0f) return {v, v, v};
    h = 6.0f * (h - std::floor(h));
    int i = static_cast<int>(h);
    float f = h - float(i), p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
    switch (i) {
        case 0: return {v, t, p};
        case 1: return {q, v, p};
        case 2: return {p, v, t};
        case 3: return {p, q, v};
        case 4: return {t, p, v};
        default: return {v, p, q};
    }
}
inline V3 rgb_to_hsv(V3 c) {
    float mx = max_(c.x, max_(c.y, c.z)), mn = min_(c.x, min_(c.y, c.z)), d = mx - mn;
    float v = mx, s = mx > 0.0f ? d / mx : 0.0f, h = 0.0f;
    if (s > 0.0f) {
        if (c.x == mx) h = (c.y - c.z) / d;
        else if (c.y == mx) h = 2.0f + (c.z - c.x) / d;
        else h = 4.0f + (c.x - c.y) / d;
        h /= 6.0f;
        if (h < 0.0f) h += 1.0f;
    }
    return {h, s, v};
}
inline V3 hsl_to_rgb(V3 c) {
    float h = c.x, s = c.y, l = c.z;
    float v = l <= 0.5f ? l * (1 + s) : l * (1 - s) + s;
    if (v <= 0.0f) return {0, 0, 0};
    float mn = 2 * l - v, sv = (v - mn) / v;
    return hsv_to_rgb({h, sv, v});
}
inline V3 rgb_to_hsl(V3 c) {
    float mx = max_(c.x, max_(c.y, c.z)), mn = min_(c.x, min_(c.y, c.z)), d = mx - mn;
    float l = 0.5f * (mn + mx), h = 0.0f, s = 0.0f;
    if (d > 0.0f) {
        s = l < 0.5f ? d / (mx + mn) : d / (2.0f - mx - mn);
        h = rgb_to_hsv(c).x;
    }
    return {h, s, l};
}
inline V3 rgb_to_xyz(V3 c) {
    return {0.4124564f * c.x + 0.3575761f * c.y + 0.1804375f * c.z,
            0.2126729f * c.x + 0.7151522f * c.y + 0.0721750f * c.z,
            0.0193339f * c.x + 0.1191920f * c.y + 0.9503041f * c.z};
}
inline V3 to_rgb(ColorModel m, V3 c) {
    switch (m) {
        case ColorModel::RGB: return c;
        case ColorModel::HSV: return hsv_to_rgb(c);
        case ColorModel::HSL: return hsl_to_rgb(c);
        case ColorModel::YIQ:
            return {c.x + 0.9557f * c.y + 0.6199f * c.z, c.x - 0.2716f * c.y - 0.6469f * c.z,
                    c.x - 1.1082f * c.y + 1.7051f * c.z};
        case ColorModel::XYZ: return xyz_to_rgb(c);
        case ColorModel::xyY: {
            if (c.y == 0.0f) return {0, 0, 0};
            float Y = c.z;
            return xyz_to_rgb({Y * c.x / c.y, Y, Y * (1 - c.x - c.y) / c.y});
        }
    }
    return c;
}
inline V3 from_rgb(ColorModel m, V3 c) {
    switch (m) {
        case ColorModel::RGB: return c;
        case ColorModel::HSV: return rgb_to_hsv(c);
        case ColorModel::HSL: return rgb_to_hsl(c);
        case ColorModel::YIQ:
            return {0.299f * c.x + 0.587f * c.y + 0.114f * c.z, 0.596f * c.x - 0.275f * c.y - 0.321f * c.z,
                    0.212f * c.x - 0.523f * c.y + 0.311f * c.z};
        case ColorModel::XYZ: return rgb_to_xyz(c);
        case ColorModel::xyY: {
            V3 x = rgb_to_xyz(c);
            float sum = x.x + x.y + x.z;
            if (sum == 0.0f) return {0, 0, 0};
            return {x.x / sum, x.y / sum, x.y};
        }
    }
    return c;
}

// ---- the folder's entry point ------------------------------------------------------
// Componentwise scalar built-ins: out = f(a[0..nargs)). Returns false for a built-in
// that is not componentwise (triple geometry, noise, texture: see the evaluator),
// or an arity it does not have. `int_result`: Div/Mod on ints truncate.
inline bool scalar(Fn fn, const float* a, int nargs, bool int_result, float& out) {
    switch (nargs) {
        case 1:
            switch (fn) {
                case Fn::Neg: out = neg(a[0]); return true;
                case Fn::Not: out = not_(a[0]); return true;
                case Fn::Sin: out = sin_(a[0]); return true;
                case Fn::Cos: out = cos_(a[0]); return true;
                case Fn::Tan: out = tan_(a[0]); return true;
                case Fn::Asin: out = asin_(a[0]); return true;
                case Fn::Acos: out = acos_(a[0]); return true;
                case Fn::Atan: out = atan_(a[0]); return true;
                case Fn::Sinh: out = sinh_(a[0]); return true;
                case Fn::Cosh: out = cosh_(a[0]); return true;
                case Fn::Tanh: out = tanh_(a[0]); return true;
                case Fn::Exp: out = exp_(a[0]); return true;
                case Fn::Exp2: out = exp2_(a[0]); return true;
                case Fn::Expm1: out = expm1_(a[0]); return true;
                case Fn::Log: out = log_(a[0]); return true;
                case Fn::Log2: out = log2_(a[0]); return true;
                case Fn::Log10: out = log10_(a[0]); return true;
                case Fn::Sqrt: out = sqrt_(a[0]); return true;
                case Fn::InverseSqrt: out = inversesqrt(a[0]); return true;
                case Fn::Cbrt: out = cbrt_(a[0]); return true;
                case Fn::Abs:
                case Fn::Fabs: out = abs_(a[0]); return true;
                case Fn::Sign: out = sign(a[0]); return true;
                case Fn::Floor: out = floor_(a[0]); return true;
                case Fn::Ceil: out = ceil_(a[0]); return true;
                case Fn::Round: out = round_(a[0]); return true;
                case Fn::Trunc: out = trunc_(a[0]); return true;
                case Fn::Radians: out = radians(a[0]); return true;
                case Fn::Degrees: out = degrees(a[0]); return true;
                case Fn::Erf: out = erf_(a[0]); return true;
                case Fn::Erfc: out = erfc_(a[0]); return true;
                case Fn::IsNan: out = isnan_(a[0]); return true;
                case Fn::IsInf: out = isinf_(a[0]); return true;
                case Fn::IsFinite: out = isfinite_(a[0]); return true;
                case Fn::BitNot: out = bitnot_(a[0]); return true;
                default: return false;
            }
        case 2:
            switch (fn) {
                case Fn::Add: out = add(a[0], a[1]); return true;
                case Fn::Sub: out = sub(a[0], a[1]); return true;
                case Fn::Mul: out = mul(a[0], a[1]); return true;
                case Fn::Div: out = int_result ? idiv(a[0], a[1]) : div(a[0], a[1]); return true;
                case Fn::Mod: out = int_result ? imod(a[0], a[1]) : mod(a[0], a[1]); return true;
                case Fn::Eq: out = eq(a[0], a[1]); return true;
                case Fn::Ne: out = ne(a[0], a[1]); return true;
                case Fn::Lt: out = lt(a[0], a[1]); return true;
                case Fn::Le: out = le(a[0], a[1]); return true;
                case Fn::Gt: out = gt(a[0], a[1]); return true;
                case Fn::Ge: out = ge(a[0], a[1]); return true;
                case Fn::And: out = and_(a[0], a[1]); return true;
                case Fn::Or: out = or_(a[0], a[1]); return true;
                case Fn::Atan2: out = atan2_(a[0], a[1]); return true;
                case Fn::Log: out = logb_(a[0], a[1]); return true;
                case Fn::Pow: out = pow_(a[0], a[1]); return true;
                case Fn::Fmod: out = fmod_(a[0], a[1]); return true;
                case Fn::Min: out = min_(a[0], a[1]); return true;
                case Fn::Max: out = max_(a[0], a[1]); return true;
                case Fn::Step: out = step(a[0], a[1]); return true;
                case Fn::Hypot: out = hypot2(a[0], a[1]); return true;
                case Fn::BitAnd: out = bitand_(a[0], a[1]); return true;
                case Fn::BitOr: out = bitor_(a[0], a[1]); return true;
                case Fn::BitXor: out = bitxor_(a[0], a[1]); return true;
                case Fn::Shl: out = shl(a[0], a[1]); return true;
                case Fn::Shr: out = shr(a[0], a[1]); return true;
                default: return false;
            }
        case 3:
            switch (fn) {
                case Fn::Select: out = select(a[0], a[1], a[2]); return true;
                case Fn::Clamp: out = clamp(a[0], a[1], a[2]); return true;
                case Fn::Mix: out = mix(a[0], a[1], a[2]); return true;
                case Fn::Smoothstep: out = smoothstep(a[0], a[1], a[2]); return true;
                case Fn::Linearstep: out = linearstep(a[0], a[1], a[2]); return true;
                case Fn::Hypot: out = hypot3(a[0], a[1], a[2]); return true;
                default: return false;
            }
        case 4:
            if (fn == Fn::SmoothLinearstep) {
                out = smooth_linearstep(a[0], a[1], a[2], a[3]);
                return true;
            }
            return false;
        default: return false;
    }
}

}  // namespace cl::k
