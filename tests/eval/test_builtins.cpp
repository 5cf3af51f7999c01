// Every built-in of builtins.h, evaluated by the batched evaluator at random points,
// against a scalar reference written here from the OSL specification (not from
// algebra/scalar_kernels.h, so a wrong kernel cannot agree with itself).
#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <set>

#include "algebra/material.h"
#include "eval/evaluator.h"
#include "eval_test_util.h"

using namespace cl;
using namespace cl::eval;

namespace {

constexpr size_t kN = 700;  // not a multiple of the batch size: the tail is exercised

struct Points : test::RandomLanes {
    explicit Points(uint32_t seed, float lo = -2.5f, float hi = 2.5f) : RandomLanes(kN, seed, lo, hi) {
        // A few exact special values: zeros, integers, halves, equal pairs.
        for (size_t i = 0; i < 40; ++i) {
            u[i] = float(int(i % 7) - 3) * 0.5f;
            v[i] = (i % 3 == 0) ? u[i] : float(int(i % 5) - 2);
        }
    }
    // Scalar argument j at point i: u, v, P.x, P.y, P.z.
    float arg(int j, size_t i) const {
        switch (j) {
            case 0: return u[i];
            case 1: return v[i];
            default: return P[j - 2][i];
        }
    }
};

TermId scalar_arg(Material& m, int j) {
    if (j == 0) return m.global(GlobalId::u);
    if (j == 1) return m.global(GlobalId::v);
    return m.component(m.global(GlobalId::P), j - 2);
}

// Evaluates root terms; returns out[root][channel][point].
std::vector<std::array<std::vector<float>, 3>> evaluate(const Material& m, std::vector<TermId> roots, const Inputs& in,
                                                    size_t* nonfinite = nullptr) {
    Program p = Program::compile(m, roots);
    std::vector<std::array<std::vector<float>, 3>> out(roots.size());
    std::vector<std::array<float*, 3>> ptr(roots.size());
    for (size_t r = 0; r < roots.size(); ++r)
        for (int c = 0; c < 3; ++c) {
            out[r][c].assign(in.n, -777.0f);
            ptr[r][c] = out[r][c].data();
        }
    Evaluator e;
    e.run(p, in, std::span<float* const[3]>(reinterpret_cast<float* const(*)[3]>(ptr.data()), ptr.size()));
    if (nonfinite) *nonfinite = e.nonfinite_count();
    return out;
}

// The evaluator's output policy applied to a reference value.
float policy(float x) {
    if (std::isnan(x)) return 0.0f;
    if (x > FLT_MAX) return FLT_MAX;
    if (x < -FLT_MAX) return -FLT_MAX;
    return x;
}

bool near(float got, float want) {
    want = policy(want);
    if (got == want) return true;
    float tol = 2e-5f * std::max(1.0f, std::fabs(want));
    return std::fabs(got - want) <= tol;
}

float safe_div(float a, float b) { return b == 0 ? 0.0f : a / b; }
float safe_log(float x) { return std::log(std::max(x, FLT_MIN)); }

using Ref = std::function<float(const float*)>;

struct ScalarCase {
    Fn fn;
    int nargs;
    Ref ref;
};

const std::vector<ScalarCase>& scalar_cases() {
    static const std::vector<ScalarCase> cases = {
        {Fn::Neg, 1, [](const float* a) { return -a[0]; }},
        {Fn::Add, 2, [](const float* a) { return a[0] + a[1]; }},
        {Fn::Sub, 2, [](const float* a) { return a[0] - a[1]; }},
        {Fn::Mul, 2, [](const float* a) { return a[0] * a[1]; }},
        {Fn::Div, 2, [](const float* a) { return safe_div(a[0], a[1]); }},
        {Fn::Mod, 2, [](const float* a) { return a[1] == 0 ? 0.0f : a[0] - a[1] * std::floor(a[0] / a[1]); }},
        {Fn::Sin, 1, [](const float* a) { return std::sin(a[0]); }},
        {Fn::Cos, 1, [](const float* a) { return std::cos(a[0]); }},
        {Fn::Tan, 1, [](const float* a) { return std::tan(a[0]); }},
        {Fn::Asin, 1, [](const float* a) { return std::asin(std::clamp(a[0], -1.0f, 1.0f)); }},
        {Fn::Acos, 1, [](const float* a) { return std::acos(std::clamp(a[0], -1.0f, 1.0f)); }},
        {Fn::Atan, 1, [](const float* a) { return std::atan(a[0]); }},
        {Fn::Atan2, 2, [](const float* a) { return std::atan2(a[0], a[1]); }},
        {Fn::Sinh, 1, [](const float* a) { return std::sinh(a[0]); }},
        {Fn::Cosh, 1, [](const float* a) { return std::cosh(a[0]); }},
        {Fn::Tanh, 1, [](const float* a) { return std::tanh(a[0]); }},
        {Fn::Exp, 1, [](const float* a) { return std::exp(a[0]); }},
        {Fn::Exp2, 1, [](const float* a) { return std::exp2(a[0]); }},
        {Fn::Expm1, 1, [](const float* a) { return std::expm1(a[0]); }},
        {Fn::Log, 1, [](const float* a) { return safe_log(a[0]); }},
        {Fn::Log, 2, [](const float* a) { return safe_div(safe_log(a[0]), safe_log(a[1])); }},
        {Fn::Log2, 1, [](const float* a) { return std::log2(std::max(a[0], FLT_MIN)); }},
        {Fn::Log10, 1, [](const float* a) { return std::log10(std::max(a[0], FLT_MIN)); }},
        {Fn::Pow, 2,
         [](const float* a) {
             if (a[1] == 0) return 1.0f;
             if (a[0] == 0) return 0.0f;
             if (a[0] < 0 && std::floor(a[1]) != a[1]) return 0.0f;
             return std::pow(a[0], a[1]);
         }},
        {Fn::Sqrt, 1, [](const float* a) { return a[0] <= 0 ? 0.0f : std::sqrt(a[0]); }},
        {Fn::InverseSqrt, 1, [](const float* a) { return a[0] <= 0 ? 0.0f : 1.0f / std::sqrt(a[0]); }},
        {Fn::Cbrt, 1, [](const float* a) { return std::cbrt(a[0]); }},
        {Fn::Abs, 1, [](const float* a) { return std::fabs(a[0]); }},
        {Fn::Fabs, 1, [](const float* a) { return std::fabs(a[0]); }},
        {Fn::Sign, 1, [](const float* a) { return float((a[0] > 0) - (a[0] < 0)); }},
        {Fn::Floor, 1, [](const float* a) { return std::floor(a[0]); }},
        {Fn::Ceil, 1, [](const float* a) { return std::ceil(a[0]); }},
        {Fn::Round, 1, [](const float* a) { return std::round(a[0]); }},
        {Fn::Trunc, 1, [](const float* a) { return std::trunc(a[0]); }},
        {Fn::Fmod, 2, [](const float* a) { return a[1] == 0 ? 0.0f : std::fmod(a[0], a[1]); }},
        {Fn::Min, 2, [](const float* a) { return std::min(a[0], a[1]); }},
        {Fn::Max, 2, [](const float* a) { return std::max(a[0], a[1]); }},
        {Fn::Clamp, 3, [](const float* a) { return std::min(std::max(a[0], a[1]), a[2]); }},
        {Fn::Mix, 3, [](const float* a) { return a[0] + (a[1] - a[0]) * a[2]; }},
        {Fn::Step, 2, [](const float* a) { return a[1] >= a[0] ? 1.0f : 0.0f; }},
        {Fn::Smoothstep, 3,
         [](const float* a) {
             if (a[2] < a[0]) return 0.0f;
             if (a[2] >= a[1]) return 1.0f;
             float t = (a[2] - a[0]) / (a[1] - a[0]);
             return t * t * (3 - 2 * t);
         }},
        {Fn::Linearstep, 3,
         [](const float* a) {
             if (a[2] < a[0]) return 0.0f;
             if (a[2] >= a[1]) return 1.0f;
             return (a[2] - a[0]) / (a[1] - a[0]);
         }},
        {Fn::Radians, 1, [](const float* a) { return a[0] * float(M_PI) / 180.0f; }},
        {Fn::Degrees, 1, [](const float* a) { return a[0] * 180.0f / float(M_PI); }},
        {Fn::Hypot, 2, [](const float* a) { return std::sqrt(a[0] * a[0] + a[1] * a[1]); }},
        {Fn::Hypot, 3, [](const float* a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }},
        {Fn::Erf, 1, [](const float* a) { return std::erf(a[0]); }},
        {Fn::Erfc, 1, [](const float* a) { return std::erfc(a[0]); }},
    };
    return cases;
}

const std::vector<ScalarCase>& int_cases() {
    static const std::vector<ScalarCase> cases = {
        {Fn::Eq, 2, [](const float* a) { return float(a[0] == a[1]); }},
        {Fn::Ne, 2, [](const float* a) { return float(a[0] != a[1]); }},
        {Fn::Lt, 2, [](const float* a) { return float(a[0] < a[1]); }},
        {Fn::Le, 2, [](const float* a) { return float(a[0] <= a[1]); }},
        {Fn::Gt, 2, [](const float* a) { return float(a[0] > a[1]); }},
        {Fn::Ge, 2, [](const float* a) { return float(a[0] >= a[1]); }},
        {Fn::And, 2, [](const float* a) { return float(a[0] != 0 && a[1] != 0); }},
        {Fn::Or, 2, [](const float* a) { return float(a[0] != 0 || a[1] != 0); }},
        {Fn::Not, 1, [](const float* a) { return float(a[0] == 0); }},
        {Fn::IsNan, 1, [](const float* a) { return float(std::isnan(a[0])); }},
        {Fn::IsInf, 1, [](const float* a) { return float(std::isinf(a[0])); }},
        {Fn::IsFinite, 1, [](const float* a) { return float(std::isfinite(a[0])); }},
        {Fn::BitAnd, 2, [](const float* a) { return float(int(a[0]) & int(a[1])); }},
        {Fn::BitOr, 2, [](const float* a) { return float(int(a[0]) | int(a[1])); }},
        {Fn::BitXor, 2, [](const float* a) { return float(int(a[0]) ^ int(a[1])); }},
        {Fn::Shl, 2, [](const float* a) { int n = std::clamp(int(a[1]), 0, 31); return float(int(unsigned(int(a[0])) << n)); }},
        {Fn::Shr, 2, [](const float* a) { int n = std::clamp(int(a[1]), 0, 31); return float(int(a[0]) >> n); }},
        {Fn::BitNot, 1, [](const float* a) { return float(~int(a[0])); }},
    };
    return cases;
}

}  // namespace

TEST_CASE("scalar built-ins match the reference at random points", "[eval][builtins]") {
    Points pts(1);
    for (bool want_int : {false, true}) {
        for (const ScalarCase& c : want_int ? int_cases() : scalar_cases()) {
            Material m;
            std::vector<TermId> args;
            // Rotate which globals feed which argument so equal pairs occur (u == v).
            for (int j = 0; j < c.nargs; ++j) args.push_back(scalar_arg(m, j));
            TermId t = m.call(c.fn, want_int ? Type::Int : Type::Float, args);
            auto out = evaluate(m, {t}, pts.in);
            size_t bad = 0;
            for (size_t i = 0; i < kN; ++i) {
                float a[4];
                for (int j = 0; j < c.nargs; ++j) a[j] = pts.arg(j, i);
                float want = c.ref(a);
                if (!near(out[0][0][i], want)) {
                    if (bad++ < 3)
                        FAIL_CHECK(builtin_info(c.fn).name << "(" << a[0] << ", " << a[1] << ", " << a[2]
                                                           << ") = " << out[0][0][i] << ", want " << want);
                }
            }
            INFO(builtin_info(c.fn).name << "/" << c.nargs);
            CHECK(bad == 0);
        }
    }
}

TEST_CASE("componentwise built-ins apply per channel to colours", "[eval][builtins]") {
    Points pts(2);
    Material m;
    TermId P = m.global(GlobalId::P), I = m.global(GlobalId::I);
    TermId pc = m.convert(P, Type::Color), ic = m.convert(I, Type::Color);
    TermId mx = m.call(Fn::Max, Type::Color, {pc, ic});
    TermId half = m.const_float(0.5f);
    TermId mixed = m.call(Fn::Mix, Type::Color, {pc, ic, half});  // float t broadcast
    TermId sel = m.call(Fn::Select, Type::Color, {m.call(Fn::Gt, Type::Int, {m.global(GlobalId::u), half}), pc, ic});
    auto out = evaluate(m, {mx, mixed, sel}, pts.in);
    for (size_t i = 0; i < kN; ++i)
        for (int c = 0; c < 3; ++c) {
            float p = pts.P[c][i], q = pts.I[c][i];
            REQUIRE(out[0][c][i] == std::max(p, q));
            REQUIRE(out[1][c][i] == Approx(p * 0.5f + q * 0.5f).margin(1e-6));
            REQUIRE(out[2][c][i] == (pts.u[i] > 0.5f ? p : q));
        }
}

TEST_CASE("int arithmetic truncates and ints convert like OSL", "[eval][builtins]") {
    Points pts(3);
    Material m;
    TermId u = m.global(GlobalId::u), v = m.global(GlobalId::v);
    TermId iu = m.call(Fn::Cast, Type::Int, {m.call(Fn::Mul, Type::Float, {u, m.const_float(3.0f)})});
    TermId iv = m.call(Fn::Cast, Type::Int, {m.call(Fn::Mul, Type::Float, {v, m.const_float(2.0f)})});
    TermId d = m.call(Fn::Div, Type::Int, {iu, iv});
    TermId r = m.call(Fn::Mod, Type::Int, {iu, iv});
    auto out = evaluate(m, {iu, d, r}, pts.in);
    for (size_t i = 0; i < kN; ++i) {
        int a = int(pts.u[i] * 3.0f), b = int(pts.v[i] * 2.0f);
        REQUIRE(out[0][0][i] == float(a));
        REQUIRE(out[1][0][i] == float(b == 0 ? 0 : a / b));
        REQUIRE(out[2][0][i] == float(b == 0 ? 0 : a % b));
    }
}

TEST_CASE("triple built-ins match the reference", "[eval][builtins]") {
    Points pts(4);
    Material m;
    TermId P = m.global(GlobalId::P), N = m.global(GlobalId::N), I = m.global(GlobalId::I);
    TermId u = m.global(GlobalId::u);
    TermId eta = m.call(Fn::Abs, Type::Float, {m.global(GlobalId::v)});
    std::vector<TermId> roots = {
        m.call(Fn::Dot, Type::Float, {P, N}),
        m.call(Fn::Cross, Type::Vector, {P, N}),
        m.call(Fn::Length, Type::Float, {P}),
        m.call(Fn::Distance, Type::Float, {P, N}),
        m.call(Fn::Normalize, Type::Vector, {P}),
        m.call(Fn::Faceforward, Type::Vector, {N, I, P}),
        m.call(Fn::Reflect, Type::Vector, {I, N}),
        m.call(Fn::Refract, Type::Vector, {m.call(Fn::Normalize, Type::Vector, {I}),
                                           m.call(Fn::Normalize, Type::Vector, {N}), eta}),
        m.call(Fn::Rotate, Type::Point, {P, u, N}),
        m.call(Fn::Rotate, Type::Point, {P, u, I, N}),
        m.call(Fn::Luminance, Type::Float, {m.convert(P, Type::Color)}),
        m.component(P, 1),
        m.call(Fn::MakeTriple, Type::Color, {u, m.component(P, 2), m.component(N, 0)}),
        m.call(Fn::Eq, Type::Int, {P, P}),
        m.call(Fn::Ne, Type::Int, {P, N}),
    };
    auto out = evaluate(m, roots, pts.in);
    using V = std::array<double, 3>;
    auto dot = [](V a, V b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    auto norm = [&](V a) {
        double l = std::sqrt(dot(a, a));
        return l > 0 ? V{a[0] / l, a[1] / l, a[2] / l} : V{0, 0, 0};
    };
    auto rot = [&](V p, double ang, V a, V b) {
        V k = norm({b[0] - a[0], b[1] - a[1], b[2] - a[2]});
        V q{p[0] - a[0], p[1] - a[1], p[2] - a[2]};
        V kxq{k[1] * q[2] - k[2] * q[1], k[2] * q[0] - k[0] * q[2], k[0] * q[1] - k[1] * q[0]};
        double kd = dot(k, q), c = std::cos(ang), s = std::sin(ang);
        V r;
        for (int i = 0; i < 3; ++i) r[i] = q[i] * c + kxq[i] * s + k[i] * kd * (1 - c) + a[i];
        return r;
    };
    auto chk = [&](size_t root, size_t i, V want, int nch, double tol) {
        for (int c = 0; c < nch; ++c) {
            INFO("root " << root << " channel " << c << " point " << i);
            REQUIRE(out[root][c][i] == Approx(want[c]).margin(tol).epsilon(1e-4));
        }
    };
    for (size_t i = 0; i < kN; ++i) {
        V p{pts.P[0][i], pts.P[1][i], pts.P[2][i]}, n{pts.N[0][i], pts.N[1][i], pts.N[2][i]},
            I3{pts.I[0][i], pts.I[1][i], pts.I[2][i]};
        double uu = pts.u[i], e = std::fabs(pts.v[i]);
        chk(0, i, {dot(p, n), 0, 0}, 1, 1e-4);
        chk(1, i, {p[1] * n[2] - p[2] * n[1], p[2] * n[0] - p[0] * n[2], p[0] * n[1] - p[1] * n[0]}, 3, 1e-4);
        chk(2, i, {std::sqrt(dot(p, p)), 0, 0}, 1, 1e-5);
        V pn{p[0] - n[0], p[1] - n[1], p[2] - n[2]};
        chk(3, i, {std::sqrt(dot(pn, pn)), 0, 0}, 1, 1e-5);
        chk(4, i, norm(p), 3, 1e-5);
        double s = dot(I3, p) > 0 ? -1 : 1;
        chk(5, i, {s * n[0], s * n[1], s * n[2]}, 3, 0);
        double dn = 2 * dot(n, I3);
        chk(6, i, {I3[0] - dn * n[0], I3[1] - dn * n[1], I3[2] - dn * n[2]}, 3, 1e-4);
        V In = norm(I3), Nn = norm(n);
        double idn = dot(In, Nn), kk = 1 - e * e * (1 - idn * idn);
        V rf{0, 0, 0};
        if (kk >= 0)
            for (int c = 0; c < 3; ++c) rf[c] = e * In[c] - Nn[c] * (e * idn + std::sqrt(kk));
        chk(7, i, rf, 3, 2e-4);
        chk(8, i, rot(p, uu, {0, 0, 0}, n), 3, 1e-4);
        chk(9, i, rot(p, uu, I3, n), 3, 2e-4);
        chk(10, i, {0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2], 0, 0}, 1, 1e-5);
        chk(11, i, {p[1], 0, 0}, 1, 0);
        chk(12, i, {uu, p[2], n[0]}, 3, 0);
        chk(13, i, {1, 0, 0}, 1, 0);
        chk(14, i, {1, 0, 0}, 1, 0);
    }
}

TEST_CASE("colour built-ins", "[eval][builtins]") {
    Material m;
    TermId u = m.global(GlobalId::u);
    TermId T = m.call(Fn::Mul, Type::Float, {u, m.const_float(10000.0f)});
    TermId lambda = m.call(Fn::Mul, Type::Float, {u, m.const_float(1000.0f)});
    TermId rgb = m.call(Fn::MakeTriple, Type::Color, {u, m.const_float(0.25f), m.global(GlobalId::v)});
    TermId hsv = m.call(Fn::Transformc, Type::Color, {m.const_string("hsv"), rgb});
    TermId back = m.call(Fn::Transformc, Type::Color, {m.const_string("hsv"), m.const_string("rgb"), hsv});
    TermId xyz = m.call(Fn::Transformc, Type::Color, {m.const_string("XYZ"), rgb});
    std::vector<TermId> roots = {m.call(Fn::Blackbody, Type::Color, {T}),
                                 m.call(Fn::Wavelength, Type::Color, {lambda}), hsv, back, xyz};
    std::vector<float> us = {0.65f, 0.30f, 0.15f, 0.9f}, vs = {0.5f, 0.1f, 0.7f, 0.0f};
    Inputs in;
    in.n = us.size();
    in.u = us.data();
    in.v = vs.data();
    auto out = evaluate(m, roots, in);
    // 6500 K is close to white at unit luminance; 3000 K is reddish; 1500 K redder.
    auto lum = [&](size_t i) { return 0.2126f * out[0][0][i] + 0.7152f * out[0][1][i] + 0.0722f * out[0][2][i]; };
    CHECK(lum(0) == Approx(1.0f).margin(0.03));
    CHECK(out[0][0][0] == Approx(1.0f).margin(0.08));
    CHECK(out[0][2][0] == Approx(1.0f).margin(0.12));
    CHECK(out[0][0][1] > out[0][1][1]);
    CHECK(out[0][1][1] > out[0][2][1]);
    CHECK(out[0][2][2] < out[0][2][1]);
    // 650 nm is red, 300 nm is outside the visible range (black), 900 nm too.
    CHECK(out[1][0][0] > 5 * out[1][1][0]);
    CHECK(out[1][0][1] + out[1][1][1] + out[1][2][1] < 1e-3f);
    CHECK(out[1][0][3] + out[1][1][3] + out[1][2][3] < 1e-3f);
    for (size_t i = 0; i < us.size(); ++i) {
        float r = us[i], g = 0.25f, b = vs[i];
        float mx = std::max({r, g, b}), mn = std::min({r, g, b});
        CHECK(out[2][2][i] == Approx(mx));
        CHECK(out[2][1][i] == Approx(mx > 0 ? (mx - mn) / mx : 0));
        CHECK(out[3][0][i] == Approx(r).margin(1e-5));
        CHECK(out[3][1][i] == Approx(g).margin(1e-5));
        CHECK(out[3][2][i] == Approx(b).margin(1e-5));
        CHECK(out[4][1][i] == Approx(0.2126729f * r + 0.7151522f * g + 0.0721750f * b).margin(1e-5));
    }
}

TEST_CASE("smooth_linearstep follows OSL's rounded ramp", "[eval][builtins]") {
    Material m;
    TermId x = m.global(GlobalId::u);
    TermId t = m.call(Fn::SmoothLinearstep, Type::Float, {m.const_float(0.0f), m.const_float(1.0f), x, m.const_float(0.1f)});
    std::vector<float> xs = {-0.2f, -0.1f, 0.0f, 0.1f, 0.5f, 0.9f, 1.0f, 1.1f, 1.5f};
    Inputs in;
    in.n = xs.size();
    in.u = xs.data();
    auto out = evaluate(m, {t}, in);
    std::vector<float> want = {0.0f, 0.0f, 0.025f, 0.1f, 0.5f, 0.9f, 0.975f, 1.0f, 1.0f};
    for (size_t i = 0; i < xs.size(); ++i) CHECK(out[0][0][i] == Approx(want[i]).margin(1e-6));
}

TEST_CASE("derivatives are zero, renderer queries have documented values", "[eval][builtins]") {
    Points pts(5);
    Material m;
    TermId u = m.global(GlobalId::u), P = m.global(GlobalId::P);
    std::vector<TermId> roots = {
        m.call(Fn::Dx, Type::Float, {u}),
        m.call(Fn::Dy, Type::Point, {P}),
        m.call(Fn::Area, Type::Float, {P}),
        m.call(Fn::FilterWidth, Type::Float, {u}),
        m.call(Fn::CalculateNormal, Type::Vector, {P}),
        m.call(Fn::Backfacing, Type::Int, std::span<const TermId>{}),
        m.call(Fn::Raytype, Type::Int, {m.const_string("camera")}),
        m.call(Fn::Raytype, Type::Int, {m.const_string("shadow")}),
        m.call(Fn::GetAttribute, Type::Int, {m.const_string("object:name"), m.const_string("x")}),
        m.call(Fn::Transform, Type::Point, {m.const_string("object"), P}),
    };
    auto out = evaluate(m, roots, pts.in);
    for (size_t i = 0; i < kN; ++i) {
        REQUIRE(out[0][0][i] == 0.0f);
        for (int c = 0; c < 3; ++c) REQUIRE(out[1][c][i] == 0.0f);
        REQUIRE(out[2][0][i] == 0.0f);
        REQUIRE(out[3][0][i] == 0.0f);
        for (int c = 0; c < 3; ++c) REQUIRE(out[4][c][i] == pts.N[c][i]);
        float idn = pts.I[0][i] * pts.N[0][i] + pts.I[1][i] * pts.N[1][i] + pts.I[2][i] * pts.N[2][i];
        REQUIRE(out[5][0][i] == (idn > 0 ? 1.0f : 0.0f));  // Ng defaults to N
        REQUIRE(out[6][0][i] == 1.0f);
        REQUIRE(out[7][0][i] == 0.0f);
        REQUIRE(out[8][0][i] == 0.0f);
        for (int c = 0; c < 3; ++c) REQUIRE(out[9][c][i] == pts.P[c][i]);
    }
}

TEST_CASE("every built-in is either evaluated or refused with its location", "[eval][builtins]") {
    // The covered set of the cases above plus the special forms; a new built-in in
    // builtins.h without an evaluator case makes this fail.
    std::set<Fn> covered;
    for (const auto& c : scalar_cases()) covered.insert(c.fn);
    for (const auto& c : int_cases()) covered.insert(c.fn);
    for (Fn f : {Fn::Select, Fn::MakeTriple, Fn::Cast, Fn::Comp, Fn::Dot, Fn::Cross, Fn::Length, Fn::Distance,
                 Fn::Normalize, Fn::Faceforward, Fn::Reflect, Fn::Refract, Fn::Rotate, Fn::Luminance,
                 Fn::Transform, Fn::Transformc, Fn::Blackbody, Fn::Wavelength, Fn::Noise, Fn::Snoise, Fn::Pnoise,
                 Fn::Psnoise, Fn::Cellnoise, Fn::Hashnoise, Fn::Texture, Fn::Texture3d, Fn::Environment, Fn::Dx, Fn::Dy, Fn::Area,
                 Fn::FilterWidth, Fn::SurfaceArea, Fn::CalculateNormal, Fn::Backfacing, Fn::Raytype, Fn::GetAttribute,
                 Fn::SmoothLinearstep})
        covered.insert(f);
    // Refused as values: an array literal is only a closure argument (the front-end unrolls
    // arrays), a matrix only transform()'s operand. (test_builtin_coverage.cpp compiles a
    // use of every other built-in from OSL source.)
    for (Fn f : {Fn::MakeArray, Fn::MakeMatrix}) {
        Material m;
        m.source_path = "shader.osl";
        SourceLoc loc{1, 7, 3};
        std::vector<TermId> args;
        for (int i = 0; i < builtin_info(f).min_args; ++i) args.push_back(m.global(GlobalId::u));
        // Typed as float so that the root passes the type check and the op is reached.
        TermId t = m.call(f, Type::Float, args, loc);
        std::vector<TermId> roots = {t};
        REQUIRE_THROWS_WITH(Program::compile(m, roots), Catch::Contains("shader.osl:7:3: error:"));
        covered.insert(f);
    }
    for (size_t f = 0; f < size_t(Fn::Count); ++f) {
        INFO(builtin_info(Fn(f)).name);
        CHECK(covered.count(Fn(f)) == 1);
    }
}

TEST_CASE("NaN and Inf never leave the evaluator", "[eval]") {
    Material m;
    TermId u = m.global(GlobalId::u);
    // 0 * inf = NaN; exp(1000) = inf; -exp(1000) = -inf
    TermId e = m.call(Fn::Exp, Type::Float, {m.call(Fn::Mul, Type::Float, {u, m.const_float(1000.0f)})});
    TermId nan = m.call(Fn::Mul, Type::Float, {m.call(Fn::Sub, Type::Float, {u, u}), e});
    TermId neg = m.call(Fn::Neg, Type::Float, {e});
    std::vector<float> us = {1.0f, 0.5f, 0.0f};
    Inputs in;
    in.n = us.size();
    in.u = us.data();
    size_t bad = 0;
    auto out = evaluate(m, {e, nan, neg}, in, &bad);
    CHECK(out[0][0][0] == FLT_MAX);
    CHECK(out[1][0][0] == 0.0f);
    CHECK(out[2][0][0] == -FLT_MAX);
    CHECK(out[0][0][2] == 1.0f);
    CHECK(bad == 6);  // u = 1 and u = 0.5 overflow in all three roots
}

TEST_CASE("programs share sub-expressions, drop dead code and reuse registers", "[eval]") {
    Material m;
    TermId u = m.global(GlobalId::u);
    TermId s = m.call(Fn::Sin, Type::Float, {u});
    TermId unused = m.call(Fn::Cos, Type::Float, {u});
    (void)unused;
    TermId x = s;
    for (int i = 0; i < 50; ++i) x = m.call(Fn::Add, Type::Float, {x, s});
    std::vector<TermId> roots = {x};
    Program p = Program::compile(m, roots);
    CHECK(p.instruction_count() == 1 + 50 + 1);  // sin once, 50 adds, one store
    CHECK(p.register_count() <= 4);              // a chain needs two temps and no constants
    std::vector<float> us = {0.3f};
    Inputs in;
    in.n = 1;
    in.u = us.data();
    auto out = evaluate(m, roots, in);
    CHECK(out[0][0][0] == Approx(51 * std::sin(0.3f)).epsilon(1e-5));
}
