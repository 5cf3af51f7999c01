#pragma once
// The lane kernels of Evaluator::run: one plain loop over the lanes of an
// instruction's registers per operation, specialised on constant operands. Internal to
// evaluator.cpp, and included only there: the loops must be compiled with that file's
// options (no-trapping-math, -fno-math-errno, the AVX2 clones of run_batch, which
// inline them), which a separate translation unit would not share. See the
// comment at the top of evaluator.cpp.
#include <algorithm>
#include <bit>
#include <cfloat>
#include <cstdint>

#include "algebra/scalar_kernels.h"
#include "eval/program.h"

namespace cl::eval {
namespace {  // internal linkage, as when these lived in evaluator.cpp
using Ptr = float* __restrict;
using CPtr = const float* __restrict;

template <class F>
inline void map1(Ptr d, CPtr a, size_t n, F f) {
    for (size_t i = 0; i < n; ++i) d[i] = f(a[i]);
}
template <class F>
inline void map2(Ptr d, CPtr a, CPtr b, size_t n, F f) {
    for (size_t i = 0; i < n; ++i) d[i] = f(a[i], b[i]);
}
template <class F>
inline void map3(Ptr d, CPtr a, CPtr b, CPtr c, size_t n, F f) {
    for (size_t i = 0; i < n; ++i) d[i] = f(a[i], b[i], c[i]);
}

// Which sources of an instruction hold one value in every lane (constants and the
// uniform inputs): bit j for source j. A constant operand is then read once into a
// register instead of once per lane, which saves a load stream per instruction.
using ConstMask = uint32_t;

// Binary and ternary maps that specialise on constant operands. The operations and
// their order are the same in every variant, so the values are too.
template <class F>
inline void bin(Ptr d, CPtr a, CPtr b, ConstMask cm, size_t n, F f) {
    if (cm & 2u) {
        const float y = b[0];
        for (size_t i = 0; i < n; ++i) d[i] = f(a[i], y);
    } else if (cm & 1u) {
        const float x = a[0];
        for (size_t i = 0; i < n; ++i) d[i] = f(x, b[i]);
    } else {
        map2(d, a, b, n, f);
    }
}
template <class F>
inline void tern(Ptr d, CPtr a, CPtr b, CPtr c, ConstMask cm, size_t n, F f) {
    if ((cm & 6u) == 6u) {  // clamp(x, lo, hi), smoothstep-like with constant edges last
        const float y = b[0], z = c[0];
        for (size_t i = 0; i < n; ++i) d[i] = f(a[i], y, z);
    } else if ((cm & 3u) == 3u) {  // mix(A, B, t), smoothstep(e0, e1, x)
        const float x = a[0], y = b[0];
        for (size_t i = 0; i < n; ++i) d[i] = f(x, y, c[i]);
    } else if (cm & 2u) {  // a * k + c
        const float y = b[0];
        for (size_t i = 0; i < n; ++i) d[i] = f(a[i], y, c[i]);
    } else {
        map3(d, a, b, c, n, f);
    }
}

// Scalar built-ins (opcode < kFnEnd).
// dst: the destination (a register, or the output a Store would copy it to); cm: the
// constant sources.
void run_scalar(Fn fn, uint16_t nargs, float* const* R, const Instr& in, size_t n, float* dst, ConstMask cm) {
    Ptr d = dst;
    CPtr a = R[in.s[0]];
    CPtr b = R[in.s[1]];
    CPtr c = R[in.s[2]];
#define CL_U(F, K) \
    case Fn::F: map1(d, a, n, [](float x) { return k::K(x); }); return;
#define CL_B(F, K) \
    case Fn::F: bin(d, a, b, cm, n, [](float x, float y) { return k::K(x, y); }); return;
#define CL_T(F, K) \
    case Fn::F: tern(d, a, b, c, cm, n, [](float x, float y, float z) { return k::K(x, y, z); }); return;
    switch (fn) {
        CL_U(Neg, neg)
        CL_B(Add, add)
        CL_B(Sub, sub)
        CL_B(Mul, mul)
        CL_B(Div, div)
        CL_B(Mod, mod)
        CL_B(Eq, eq)
        CL_B(Ne, ne)
        CL_B(Lt, lt)
        CL_B(Le, le)
        CL_B(Gt, gt)
        CL_B(Ge, ge)
        CL_B(And, and_)
        CL_B(Or, or_)
        CL_U(Not, not_)
        CL_T(Select, select)
        CL_U(Sin, sin_)
        CL_U(Cos, cos_)
        CL_U(Tan, tan_)
        CL_U(Asin, asin_)
        CL_U(Acos, acos_)
        CL_U(Atan, atan_)
        CL_B(Atan2, atan2_)
        CL_U(Sinh, sinh_)
        CL_U(Cosh, cosh_)
        CL_U(Tanh, tanh_)
        CL_U(Exp, exp_)
        CL_U(Exp2, exp2_)
        CL_U(Expm1, expm1_)
        case Fn::Log:
            if (nargs == 2) bin(d, a, b, cm, n, [](float x, float y) { return k::logb_(x, y); });
            else map1(d, a, n, [](float x) { return k::log_(x); });
            return;
        CL_U(Log2, log2_)
        CL_U(Log10, log10_)
        CL_B(Pow, pow_)
        CL_U(Sqrt, sqrt_)
        CL_U(InverseSqrt, inversesqrt)
        CL_U(Cbrt, cbrt_)
        CL_U(Abs, abs_)
        CL_U(Fabs, abs_)
        CL_U(Sign, sign)
        CL_U(Floor, floor_)
        CL_U(Ceil, ceil_)
        CL_U(Round, round_)
        CL_U(Trunc, trunc_)
        CL_B(Fmod, fmod_)
        CL_B(Min, min_)
        CL_B(Max, max_)
        CL_T(Clamp, clamp)
        CL_T(Mix, mix)
        CL_B(Step, step)
        CL_T(Smoothstep, smoothstep)
        CL_T(Linearstep, linearstep)
        case Fn::SmoothLinearstep: {
            CPtr e = R[in.s[3]];
            for (size_t i = 0; i < n; ++i) d[i] = k::smooth_linearstep(a[i], b[i], c[i], e[i]);
            return;
        }
        CL_U(Radians, radians)
        CL_U(Degrees, degrees)
        case Fn::Hypot:
            if (nargs == 3) map3(d, a, b, c, n, [](float x, float y, float z) { return k::hypot3(x, y, z); });
            else bin(d, a, b, cm, n, [](float x, float y) { return k::hypot2(x, y); });
            return;
        CL_U(Erf, erf_)
        CL_U(Erfc, erfc_)
        CL_U(IsNan, isnan_)
        CL_U(IsInf, isinf_)
        CL_U(IsFinite, isfinite_)
        CL_B(BitAnd, bitand_)
        CL_B(BitOr, bitor_)
        CL_B(BitXor, bitxor_)
        CL_B(Shl, shl)
        CL_B(Shr, shr)
        CL_U(BitNot, bitnot_)
        default: throw std::logic_error(fmt::format("evaluator: no kernel for '{}'", builtin_info(fn).name));
    }
#undef CL_U
#undef CL_B
#undef CL_T
}

// Whether none of the n values is NaN or Inf (all exponent bits set), on the bits
// with an OR reduction so that the loop vectorises; copies them to d first unless d
// is x (a Store whose producer wrote the output itself).
inline bool all_finite(const float* x, float* d, size_t n) {
    const uint32_t* b = reinterpret_cast<const uint32_t*>(x);
    uint32_t any = 0;
    if (d == x) {
        for (size_t i = 0; i < n; ++i) any |= uint32_t((b[i] & 0x7f800000u) == 0x7f800000u);
    } else {
        uint32_t* __restrict db = reinterpret_cast<uint32_t*>(d);
        for (size_t i = 0; i < n; ++i) {
            db[i] = b[i];
            any |= uint32_t((b[i] & 0x7f800000u) == 0x7f800000u);
        }
    }
    return any == 0;
}

// NaN -> 0, +-Inf -> +-FLT_MAX in place (the contract of evaluator.h); returns how
// many values were replaced.
size_t scrub(float* x, size_t n) {
    uint32_t* b = reinterpret_cast<uint32_t*>(x);
    size_t bad = 0;
    for (size_t i = 0; i < n; ++i) {
        const uint32_t v = b[i];
        if ((v & 0x7f800000u) != 0x7f800000u) continue;
        b[i] = (v & 0x007fffffu) != 0 ? 0u : ((v & 0x80000000u) | 0x7f7fffffu);
        ++bad;
    }
    return bad;
}

// ---- the multiply-add family (program.h is_affine) ---------------------------------
// One loop computes the sum (and its clamp) and, when it writes an output (Check), ORs
// the NaN/Inf test of each result into a flag while the value is still in a register:
// no second pass over the lanes. Returns whether a result is NaN or Inf.
inline uint32_t nonfinite_bit(float x) { return uint32_t((std::bit_cast<uint32_t>(x) & 0x7f800000u) == 0x7f800000u); }

template <bool Check, class F>
inline bool affine_lanes(Ptr d, size_t n, F f) {
    uint32_t any = 0;
    for (size_t i = 0; i < n; ++i) {
        const float x = f(i);
        d[i] = x;
        if constexpr (Check) any |= nonfinite_bit(x);
    }
    return any != 0;
}

// The common shapes get loops with their constant operands hoisted (the same
// operations in the same order, so the same values): a weighted sum of two values
// with constant weights (and constant clamp bounds), and a * k + c.
template <bool Check>
bool run_affine(Opc op, float* const* R, const Instr& in, size_t n, Ptr d) {
    CPtr a = R[in.s[0]];
    CPtr b = R[in.s[1]];
    CPtr c = R[in.s[2]];
    const ConstMask cm = in.konst;
    auto sum2 = [](float x, float y, float z, float w) { return k::add(k::mul(x, y), k::mul(z, w)); };
    auto sum1 = [](float x, float y, float z) { return k::add(k::mul(x, y), z); };
    switch (op) {
        case Opc::MulMulAdd: {
            CPtr e = R[in.s[3]];
            if ((cm & 0xau) == 0xau) {
                const float wb = b[0], we = e[0];
                return affine_lanes<Check>(d, n, [&](size_t i) { return sum2(a[i], wb, c[i], we); });
            }
            return affine_lanes<Check>(d, n, [&](size_t i) { return sum2(a[i], b[i], c[i], e[i]); });
        }
        case Opc::MulMulAddClamp: {
            CPtr e = R[in.s[3]];
            CPtr lo = R[in.s[4]];
            CPtr hi = R[in.s[5]];
            if ((cm & 0x3au) == 0x3au) {
                const float wb = b[0], we = e[0], l = lo[0], h = hi[0];
                return affine_lanes<Check>(d, n, [&](size_t i) { return k::clamp(sum2(a[i], wb, c[i], we), l, h); });
            }
            return affine_lanes<Check>(d, n,
                                       [&](size_t i) { return k::clamp(sum2(a[i], b[i], c[i], e[i]), lo[i], hi[i]); });
        }
        case Opc::MulAdd:
            if (cm & 2u) {
                const float y = b[0];
                if (cm & 4u) {
                    const float z = c[0];
                    return affine_lanes<Check>(d, n, [&](size_t i) { return sum1(a[i], y, z); });
                }
                return affine_lanes<Check>(d, n, [&](size_t i) { return sum1(a[i], y, c[i]); });
            }
            return affine_lanes<Check>(d, n, [&](size_t i) { return sum1(a[i], b[i], c[i]); });
        default: {  // MulAddClamp
            CPtr lo = R[in.s[3]];
            CPtr hi = R[in.s[4]];
            if ((cm & 0x1eu) == 0x1eu) {
                const float y = b[0], z = c[0], l = lo[0], h = hi[0];
                return affine_lanes<Check>(d, n, [&](size_t i) { return k::clamp(sum1(a[i], y, z), l, h); });
            }
            if ((cm & 0x1au) == 0x1au) {
                const float y = b[0], l = lo[0], h = hi[0];
                return affine_lanes<Check>(d, n, [&](size_t i) { return k::clamp(sum1(a[i], y, c[i]), l, h); });
            }
            return affine_lanes<Check>(d, n, [&](size_t i) { return k::clamp(sum1(a[i], b[i], c[i]), lo[i], hi[i]); });
        }
    }
}

// ---- per-lane triple ops ---------------------------------------------------------
// Each channel of each operand as a __restrict parameter: loops that index the
// register table (R[s][i]) leave GCC unable to rule out aliasing, so they stay
// scalar; these vectorise (sqrt and division included: IEEE exact, the same bits).
// Up to three triple operands a, b, c; unused ones repeat a.
struct Tri {
    const float* x;
    const float* y;
    const float* z;
};
inline Tri tri(float* const* R, const uint32_t* s) { return {R[s[0]], R[s[1]], R[s[2]]}; }

template <class F>
inline void tri_to_tri(Ptr dx, Ptr dy, Ptr dz, CPtr ax, CPtr ay, CPtr az, CPtr bx, CPtr by, CPtr bz, CPtr cx,
                       CPtr cy, CPtr cz, size_t n, F f) {
    for (size_t i = 0; i < n; ++i) {
        const k::V3 r = f(k::V3{ax[i], ay[i], az[i]}, k::V3{bx[i], by[i], bz[i]}, k::V3{cx[i], cy[i], cz[i]});
        dx[i] = r.x, dy[i] = r.y, dz[i] = r.z;
    }
}
template <class F>
inline void tri_to_float(Ptr d, CPtr ax, CPtr ay, CPtr az, CPtr bx, CPtr by, CPtr bz, size_t n, F f) {
    for (size_t i = 0; i < n; ++i) d[i] = f(k::V3{ax[i], ay[i], az[i]}, k::V3{bx[i], by[i], bz[i]});
}
// N: how many triple operands the op reads (the rest are not operands: a stands in,
// so that no pointer names a destination).
template <int N, class F>
inline void triples(float* const* R, const Instr& in, size_t n, F f) {
    const Tri a = tri(R, in.s), b = N > 1 ? tri(R, in.s + 3) : a, c = N > 2 ? tri(R, in.s + 6) : a;
    tri_to_tri(R[in.d[0]], R[in.d[1]], R[in.d[2]], a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z, n, f);
}
template <int N, class F>
inline void triple_float(float* const* R, const Instr& in, size_t n, F f) {
    const Tri a = tri(R, in.s), b = N > 1 ? tri(R, in.s + 3) : a;
    tri_to_float(R[in.d[0]], a.x, a.y, a.z, b.x, b.y, b.z, n, f);
}

inline k::V3 load3(float* const* R, const uint32_t* s, size_t i) { return {R[s[0]][i], R[s[1]][i], R[s[2]][i]}; }
inline void store3(float* const* R, const uint32_t* d, size_t i, k::V3 v) {
    R[d[0]][i] = v.x, R[d[1]][i] = v.y, R[d[2]][i] = v.z;
}

}  // namespace
}  // namespace cl::eval
