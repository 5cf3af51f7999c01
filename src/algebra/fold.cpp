#include "algebra/fold.h"

#include <algorithm>
#include <cmath>

namespace cl {

namespace {

constexpr float kPi = 3.14159265358979323846f;

float smoothstep(float e0, float e1, float x) {
    if (x < e0) return 0;
    if (x >= e1) return 1;
    float t = (x - e0) / (e1 - e0);
    return t * t * (3 - 2 * t);
}

float linearstep(float e0, float e1, float x) {
    if (x < e0) return 0;
    if (x >= e1) return 1;
    return (x - e0) / (e1 - e0);
}

// Componentwise built-ins: lane i of the result from lane i of the arguments.
bool lanewise(Fn fn, const float* a, int n, float& r) {
    switch (fn) {
        case Fn::Neg: r = -a[0]; return true;
        case Fn::Add: r = a[0] + a[1]; return true;
        case Fn::Sub: r = a[0] - a[1]; return true;
        case Fn::Mul: r = a[0] * a[1]; return true;
        case Fn::Div: r = a[1] == 0 ? 0.0f : a[0] / a[1]; return true;  // OSL: x/0 = 0
        case Fn::Mod: r = a[1] == 0 ? 0.0f : a[0] - a[1] * std::floor(a[0] / a[1]); return true;
        case Fn::Fmod: r = a[1] == 0 ? 0.0f : std::fmod(a[0], a[1]); return true;
        case Fn::Sin: r = std::sin(a[0]); return true;
        case Fn::Cos: r = std::cos(a[0]); return true;
        case Fn::Tan: r = std::tan(a[0]); return true;
        case Fn::Asin: r = std::asin(std::clamp(a[0], -1.0f, 1.0f)); return true;
        case Fn::Acos: r = std::acos(std::clamp(a[0], -1.0f, 1.0f)); return true;
        case Fn::Atan: r = std::atan(a[0]); return true;
        case Fn::Atan2: r = std::atan2(a[0], a[1]); return true;
        case Fn::Sinh: r = std::sinh(a[0]); return true;
        case Fn::Cosh: r = std::cosh(a[0]); return true;
        case Fn::Tanh: r = std::tanh(a[0]); return true;
        case Fn::Exp: r = std::exp(a[0]); return true;
        case Fn::Exp2: r = std::exp2(a[0]); return true;
        case Fn::Expm1: r = std::expm1(a[0]); return true;
        case Fn::Log:
            if (n == 2) { r = std::log(a[0]) / std::log(a[1]); return true; }
            r = std::log(a[0]);
            return true;
        case Fn::Log2: r = std::log2(a[0]); return true;
        case Fn::Log10: r = std::log10(a[0]); return true;
        case Fn::Pow: r = std::pow(a[0], a[1]); return true;
        case Fn::Sqrt: r = a[0] < 0 ? 0.0f : std::sqrt(a[0]); return true;
        case Fn::InverseSqrt: r = a[0] > 0 ? 1.0f / std::sqrt(a[0]) : 0.0f; return true;
        case Fn::Cbrt: r = std::cbrt(a[0]); return true;
        case Fn::Abs: case Fn::Fabs: r = std::fabs(a[0]); return true;
        case Fn::Sign: r = a[0] > 0 ? 1.0f : a[0] < 0 ? -1.0f : 0.0f; return true;
        case Fn::Floor: r = std::floor(a[0]); return true;
        case Fn::Ceil: r = std::ceil(a[0]); return true;
        case Fn::Round: r = std::round(a[0]); return true;
        case Fn::Trunc: r = std::trunc(a[0]); return true;
        case Fn::Min: r = std::min(a[0], a[1]); return true;
        case Fn::Max: r = std::max(a[0], a[1]); return true;
        case Fn::Clamp: r = std::min(std::max(a[0], a[1]), a[2]); return true;
        case Fn::Mix: r = a[0] * (1 - a[2]) + a[1] * a[2]; return true;
        case Fn::Step: r = a[1] < a[0] ? 0.0f : 1.0f; return true;
        case Fn::Smoothstep: r = smoothstep(a[0], a[1], a[2]); return true;
        case Fn::Linearstep: r = linearstep(a[0], a[1], a[2]); return true;
        case Fn::Radians: r = a[0] * (kPi / 180.0f); return true;
        case Fn::Degrees: r = a[0] * (180.0f / kPi); return true;
        case Fn::Erf: r = std::erf(a[0]); return true;
        case Fn::Erfc: r = std::erfc(a[0]); return true;
        default: return false;
    }
}

float dot3(const float* a, const float* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

bool fold_builtin(Fn fn, Type result, std::span<const FoldValue> args, FoldValue& out) {
    if (!builtin_info(fn).foldable) return false;
    const int n = static_cast<int>(args.size());
    auto lane = [&](int i, int l) { return args[i].v[l]; };
    out.type = result;
    const int lanes = is_triple(result) ? 3 : 1;
    switch (fn) {
        case Fn::Eq: case Fn::Ne: case Fn::Lt: case Fn::Le: case Fn::Gt: case Fn::Ge: {
            bool eq = true, lt = true, le = true, gt = true, ge = true;
            int m = (is_triple(args[0].type) || is_triple(args[1].type)) ? 3 : 1;
            for (int l = 0; l < m; ++l) {
                float a = lane(0, l), b = lane(1, l);
                eq &= a == b; lt &= a < b; le &= a <= b; gt &= a > b; ge &= a >= b;
            }
            bool r = fn == Fn::Eq ? eq : fn == Fn::Ne ? !eq : fn == Fn::Lt ? lt : fn == Fn::Le ? le : fn == Fn::Gt ? gt : ge;
            out.v[0] = out.v[1] = out.v[2] = r ? 1.0f : 0.0f;
            return true;
        }
        case Fn::And: out.v[0] = out.v[1] = out.v[2] = (lane(0, 0) != 0 && lane(1, 0) != 0) ? 1.0f : 0.0f; return true;
        case Fn::Or: out.v[0] = out.v[1] = out.v[2] = (lane(0, 0) != 0 || lane(1, 0) != 0) ? 1.0f : 0.0f; return true;
        case Fn::Not: out.v[0] = out.v[1] = out.v[2] = lane(0, 0) == 0 ? 1.0f : 0.0f; return true;
        case Fn::Select:
            for (int l = 0; l < 3; ++l) out.v[l] = lane(0, 0) != 0 ? lane(1, l) : lane(2, l);
            break;
        case Fn::MakeTriple:
            for (int l = 0; l < 3; ++l) out.v[l] = lane(l, 0);
            break;
        case Fn::Cast:
            for (int l = 0; l < 3; ++l) out.v[l] = lanes == 3 ? lane(0, l) : lane(0, 0);
            if (result == Type::Int) out.v[0] = std::trunc(out.v[0]);
            break;
        case Fn::Comp: {
            int i = static_cast<int>(lane(1, 0));
            if (i < 0 || i > 2) return false;
            out.v[0] = out.v[1] = out.v[2] = lane(0, i);
            break;
        }
        case Fn::Dot: out.v[0] = out.v[1] = out.v[2] = dot3(args[0].v, args[1].v); break;
        case Fn::Cross:
            out.v[0] = lane(0, 1) * lane(1, 2) - lane(0, 2) * lane(1, 1);
            out.v[1] = lane(0, 2) * lane(1, 0) - lane(0, 0) * lane(1, 2);
            out.v[2] = lane(0, 0) * lane(1, 1) - lane(0, 1) * lane(1, 0);
            break;
        case Fn::Length: out.v[0] = out.v[1] = out.v[2] = std::sqrt(dot3(args[0].v, args[0].v)); break;
        case Fn::Distance: {
            float d[3] = {lane(0, 0) - lane(1, 0), lane(0, 1) - lane(1, 1), lane(0, 2) - lane(1, 2)};
            out.v[0] = out.v[1] = out.v[2] = std::sqrt(dot3(d, d));
            break;
        }
        case Fn::Normalize: {
            float l = std::sqrt(dot3(args[0].v, args[0].v));
            for (int i = 0; i < 3; ++i) out.v[i] = l > 0 ? args[0].v[i] / l : 0.0f;
            break;
        }
        case Fn::Luminance:
            // Rec. 709 / sRGB primaries, as OSL's default colour system.
            out.v[0] = out.v[1] = out.v[2] = 0.2126f * lane(0, 0) + 0.7152f * lane(0, 1) + 0.0722f * lane(0, 2);
            break;
        case Fn::Hypot: {
            float s = 0;
            for (int i = 0; i < n; ++i) s += lane(i, 0) * lane(i, 0);
            out.v[0] = out.v[1] = out.v[2] = std::sqrt(s);
            break;
        }
        case Fn::IsNan: out.v[0] = out.v[1] = out.v[2] = std::isnan(lane(0, 0)) ? 1.0f : 0.0f; return true;
        case Fn::IsInf: out.v[0] = out.v[1] = out.v[2] = std::isinf(lane(0, 0)) ? 1.0f : 0.0f; return true;
        case Fn::IsFinite: out.v[0] = out.v[1] = out.v[2] = std::isfinite(lane(0, 0)) ? 1.0f : 0.0f; return true;
        default: {
            float a[8];
            for (int l = 0; l < 3; ++l) {
                for (int i = 0; i < n; ++i) a[i] = lane(i, l);
                if (!lanewise(fn, a, n, out.v[l])) return false;
            }
            if (lanes == 1) out.v[1] = out.v[2] = out.v[0];
            if (result == Type::Int) {
                // Integer arithmetic truncates toward zero, like C (OSL int / and %).
                if (fn == Fn::Mod && lane(1, 0) != 0) out.v[0] = std::fmod(lane(0, 0), lane(1, 0));
                for (float& x : out.v) x = std::trunc(x);
                out.v[1] = out.v[2] = out.v[0];
            }
            break;
        }
    }
    for (float x : out.v)
        if (!std::isfinite(x)) return false;
    return true;
}

}  // namespace cl
