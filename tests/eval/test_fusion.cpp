// The evaluator's fused forms (compile.cpp): a weighted sum of two products in one
// instruction (MulMulAdd), a result written straight into the output with the
// NaN/Inf scrub done in place, and constant operands read once. Each must give the
// bits of the plain, unfused sequence of operations, written here as scalar code.
#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "eval/evaluator.h"
#include "eval_test_util.h"

using namespace cl;
using namespace cl::eval;

namespace {

constexpr size_t kN = 700;  // three batches, the last one partial

// u, v and P.x (px) are the operands of these tests.
struct Lanes : test::RandomLanes {
    std::vector<float>& px = P[0];
    explicit Lanes(uint32_t seed) : RandomLanes(kN, seed, -3.0f, 3.0f) {}
};

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Volatile keeps GCC from contracting a * b + c * d into an FMA, which the
// evaluator never does (clones.h).
float weighted(float a, float wa, float b, float wb) {
    volatile float x = a * wa, y = b * wb;
    return x + y;
}

}  // namespace

TEST_CASE("a clamped weighted sum is one fused instruction with the unfused bits", "[eval][fusion]") {
    Lanes l(7);
    Material m;
    TermId u = m.global(GlobalId::u), v = m.global(GlobalId::v);
    TermId sum = m.apply(Fn::Add, {m.apply(Fn::Mul, {u, m.const_float(0.7f)}), m.apply(Fn::Mul, {v, m.const_float(0.3f)})});
    TermId root = m.apply(Fn::Clamp, {sum, m.const_float(-1.0f), m.const_float(1.0f)});
    std::vector<TermId> roots = {root};
    Program p = Program::compile(m, roots);
    // One instruction: the weighted sum, clamped, written to the output and checked
    // for NaN/Inf in the same loop.
    CHECK(p.instruction_count() == 1);
    auto out = test::run_roots(p, l.in);
    for (size_t i = 0; i < kN; ++i) {
        const float want = std::min(std::max(weighted(l.u[i], 0.7f, l.v[i], 0.3f), -1.0f), 1.0f);
        INFO("lane " << i);
        REQUIRE(same_bits(out[0][0][i], want));
    }
}

TEST_CASE("weighted sums with varying weights and shared products", "[eval][fusion]") {
    Lanes l(11);
    Material m;
    TermId u = m.global(GlobalId::u), v = m.global(GlobalId::v), px = m.component(m.global(GlobalId::P), 0);
    // u*v + px*u: nothing constant.
    TermId a = m.apply(Fn::Add, {m.apply(Fn::Mul, {u, v}), m.apply(Fn::Mul, {px, u})});
    // A product with a second use is not fused away: (u*px) + (v*v), and u*px again.
    TermId shared = m.apply(Fn::Mul, {u, px});
    TermId b = m.apply(Fn::Add, {shared, m.apply(Fn::Mul, {v, v})});
    TermId c = m.apply(Fn::Sub, {shared, m.const_float(2.0f)});
    // The same term as two roots: no output is written by a producer twice.
    auto out = test::run_roots(m, {a, b, c, a}, l.in);
    for (size_t i = 0; i < kN; ++i) {
        INFO("lane " << i);
        REQUIRE(same_bits(out[0][0][i], weighted(l.u[i], l.v[i], l.px[i], l.u[i])));
        REQUIRE(same_bits(out[1][0][i], weighted(l.u[i], l.px[i], l.v[i], l.v[i])));
        REQUIRE(same_bits(out[2][0][i], l.u[i] * l.px[i] - 2.0f));
        REQUIRE(same_bits(out[3][0][i], out[0][0][i]));
    }
}

TEST_CASE("constant operands on either side give the per-lane results", "[eval][fusion]") {
    Lanes l(13);
    Material m;
    TermId u = m.global(GlobalId::u), v = m.global(GlobalId::v);
    TermId k_minus = m.apply(Fn::Sub, {m.const_float(1.5f), u});
    TermId over_k = m.apply(Fn::Div, {u, m.const_float(3.0f)});
    TermId k_over = m.apply(Fn::Div, {m.const_float(3.0f), v});  // safe division: x / 0 = 0
    TermId t = m.apply(Fn::Clamp, {u, m.const_float(0.0f), m.const_float(1.0f)});
    TermId mixed = m.call(Fn::Mix, Type::Color, {m.const_color(0.8f, 0.3f, 0.1f), m.const_color(0.1f, 0.4f, 0.9f), t});
    TermId ramp = m.call(Fn::Smoothstep, Type::Float, {m.const_float(-1.0f), m.const_float(2.0f), v});
    l.v[5] = 0.0f;
    auto out = test::run_roots(m, {k_minus, over_k, k_over, mixed, ramp}, l.in);
    const float ca[3] = {0.8f, 0.3f, 0.1f}, cb[3] = {0.1f, 0.4f, 0.9f};
    for (size_t i = 0; i < kN; ++i) {
        INFO("lane " << i);
        REQUIRE(same_bits(out[0][0][i], 1.5f - l.u[i]));
        REQUIRE(same_bits(out[1][0][i], l.u[i] / 3.0f));
        REQUIRE(same_bits(out[2][0][i], l.v[i] == 0.0f ? 0.0f : 3.0f / l.v[i]));
        const float tt = std::min(std::max(l.u[i], 0.0f), 1.0f);
        for (int c = 0; c < 3; ++c) {
            volatile float x = ca[c] * (1.0f - tt), y = cb[c] * tt;
            REQUIRE(same_bits(out[3][c][i], x + y));
        }
        const float s = std::min(std::max((l.v[i] + 1.0f) / 3.0f, 0.0f), 1.0f);
        REQUIRE(out[4][0][i] == Approx(s * s * (3.0f - 2.0f * s)).margin(1e-6));
    }
}

TEST_CASE("NaN and Inf written by a fused producer are scrubbed and counted in place", "[eval][fusion]") {
    Lanes l(17);
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    // Non-finite inputs in the second and third batches only.
    l.u[300] = inf, l.u[301] = -inf, l.u[650] = nan;
    Material m;
    TermId u = m.global(GlobalId::u), v = m.global(GlobalId::v);
    TermId root = m.apply(Fn::Add, {m.apply(Fn::Mul, {u, m.const_float(2.0f)}), m.apply(Fn::Mul, {v, m.const_float(0.5f)})});
    std::vector<TermId> roots = {root};
    Program p = Program::compile(m, roots);
    CHECK(p.instruction_count() == 1);  // the weighted sum into the output, checked as it is written
    size_t bad = 0;
    auto out = test::run_roots(p, l.in, &bad);
    CHECK(bad == 3);
    CHECK(out[0][0][300] == FLT_MAX);
    CHECK(out[0][0][301] == -FLT_MAX);
    CHECK(out[0][0][650] == 0.0f);
    for (size_t i = 0; i < kN; ++i) {
        if (i == 300 || i == 301 || i == 650) continue;
        INFO("lane " << i);
        REQUIRE(same_bits(out[0][0][i], weighted(l.u[i], 2.0f, l.v[i], 0.5f)));
    }
}

TEST_CASE("clamped multiply-adds: constant and varying bounds, NaN through the clamp, per-root counts",
          "[eval][fusion]") {
    Lanes l(19);
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    l.u[10] = nan, l.u[400] = inf, l.v[520] = nan;
    Material m;
    TermId u = m.global(GlobalId::u), v = m.global(GlobalId::v), px = m.component(m.global(GlobalId::P), 0);
    // clamp(u * 0.5 + 0.25, 0, 1): MulAddClamp with every operand but u constant.
    TermId a = m.apply(Fn::Clamp, {m.apply(Fn::Add, {m.apply(Fn::Mul, {u, m.const_float(0.5f)}), m.const_float(0.25f)}),
                                   m.const_float(0.0f), m.const_float(1.0f)});
    // clamp(u * px + v, -px, 2): a varying addend and a varying bound.
    TermId b = m.apply(Fn::Clamp, {m.apply(Fn::Add, {m.apply(Fn::Mul, {u, px}), v}), m.apply(Fn::Neg, {px}),
                                   m.const_float(2.0f)});
    // clamp(u * v + px * 3, lo = v, 1): a weighted sum with varying weight and bound.
    TermId c = m.apply(Fn::Clamp, {m.apply(Fn::Add, {m.apply(Fn::Mul, {u, v}), m.apply(Fn::Mul, {px, m.const_float(3.0f)})}),
                                   v, m.const_float(1.0f)});
    // The clamped sum read by a second op: it stays a register, not an output.
    TermId d = m.apply(Fn::Mul, {a, m.const_float(4.0f)});
    std::vector<TermId> roots = {a, b, c, d};
    Program p = Program::compile(m, roots);
    INFO(p.listing());
    // a (kept in a register for d, then stored), b's negation, b, c and d (each written
    // to its output), d's in-place check (a plain Mul checks in a second pass).
    CHECK(p.instruction_count() == 7);
    Evaluator e;
    test::Outputs out(roots.size());
    std::vector<std::array<float*, 3>> ptr(roots.size());
    for (size_t r = 0; r < roots.size(); ++r)
        for (int ch = 0; ch < 3; ++ch) out[r][ch].assign(kN, -777.0f), ptr[r][ch] = out[r][ch].data();
    e.run(p, l.in, std::span<float* const[3]>(reinterpret_cast<float* const(*)[3]>(ptr.data()), ptr.size()));
    auto scrubbed = [](float x) { return std::isnan(x) ? 0.0f : std::isinf(x) ? std::copysign(FLT_MAX, x) : x; };
    auto clampk = [](float x, float lo, float hi) {  // the kernels' min(max(x, lo), hi), NaN passing through
        const float y = lo > x ? lo : x;
        return y > hi ? hi : y;
    };
    size_t want_bad[4] = {0, 0, 0, 0};
    for (size_t i = 0; i < kN; ++i) {
        INFO("lane " << i);
        volatile float ua = l.u[i] * 0.5f, up = l.u[i] * l.px[i], uv = l.u[i] * l.v[i], p3 = l.px[i] * 3.0f;
        const float wa = clampk(ua + 0.25f, 0.0f, 1.0f);
        const float wb = clampk(up + l.v[i], -l.px[i], 2.0f);
        const float wc = clampk(uv + p3, l.v[i], 1.0f);
        volatile float wd = wa * 4.0f;
        const float want[4] = {wa, wb, wc, wd};
        for (int r = 0; r < 4; ++r) {
            want_bad[r] += !std::isfinite(want[r]);
            REQUIRE(same_bits(out[size_t(r)][0][i], scrubbed(want[r])));
        }
    }
    // A NaN sum passes through a clamp (a NaN bound does not reach the result), an
    // infinite one clamps to a bound: a has lane 10, b lanes 10 and 520.
    CHECK(want_bad[0] == 1);
    CHECK(want_bad[1] == 2);
    for (size_t r = 0; r < 4; ++r) CHECK(e.nonfinite_count(r) == want_bad[r]);
    CHECK(e.nonfinite_count() == want_bad[0] + want_bad[1] + want_bad[2] + want_bad[3]);
}
