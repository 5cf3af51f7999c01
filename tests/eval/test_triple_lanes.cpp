// The evaluator's per-lane triple ops (cross, length, distance, normalize,
// faceforward, reflect, refract, luminance, backfacing) run as vectorised loops over the
// lanes; each must give, bit for bit, the scalar kernel (algebra/scalar_kernels.h)
// applied to one point, including zero vectors and an operand used twice.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>

#include "algebra/scalar_kernels.h"
#include "eval/evaluator.h"
#include "eval_test_util.h"

using namespace cl;
using namespace cl::eval;

namespace {

constexpr size_t kN = 600;  // three batches, the last one partial

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("vectorised triple ops give the scalar kernels' bits", "[eval][triples]") {
    std::mt19937 rng(23);
    std::uniform_real_distribution<float> d(-4.0f, 4.0f);
    std::vector<float> P[3], N[3], I[3];
    for (int c = 0; c < 3; ++c) {
        P[c].resize(kN), N[c].resize(kN), I[c].resize(kN);
        for (size_t i = 0; i < kN; ++i) P[c][i] = d(rng), N[c][i] = d(rng), I[c][i] = d(rng);
    }
    for (size_t i : {size_t(3), size_t(257), size_t(599)})  // zero vectors: normalize(0) = 0
        for (int c = 0; c < 3; ++c) P[c][i] = 0.0f;
    std::vector<float> u(kN);
    for (float& x : u) x = d(rng);
    Inputs in;
    in.n = kN, in.u = u.data();
    for (int c = 0; c < 3; ++c) in.P[c] = P[c].data(), in.N[c] = N[c].data(), in.I[c] = I[c].data();
    in.Ng[0] = P[0].data(), in.Ng[1] = P[1].data(), in.Ng[2] = P[2].data();

    Material m;
    TermId p = m.global(GlobalId::P), n = m.global(GlobalId::N), iv = m.global(GlobalId::I);
    TermId eta = m.apply(Fn::Mul, {m.call(Fn::Abs, Type::Float, {m.global(GlobalId::u)}), m.const_float(0.5f)});
    std::vector<TermId> roots = {
        m.call(Fn::Cross, Type::Vector, {p, n}),
        m.call(Fn::Cross, Type::Vector, {p, p}),
        m.call(Fn::Length, Type::Float, {p}),
        m.call(Fn::Distance, Type::Float, {p, n}),
        m.call(Fn::Normalize, Type::Vector, {p}),
        m.call(Fn::Faceforward, Type::Vector, {n, iv, p}),
        m.call(Fn::Reflect, Type::Vector, {iv, n}),
        m.call(Fn::Luminance, Type::Float, {m.convert(p, Type::Color)}),
        m.call(Fn::Backfacing, Type::Int, {}),
        // eta = |u| / 2 in [0, 2): total internal reflection (0) in some lanes
        m.call(Fn::Refract, Type::Vector,
               {m.call(Fn::Normalize, Type::Vector, {iv}), m.call(Fn::Normalize, Type::Vector, {n}), eta}),
    };
    const Program prog = Program::compile(m, roots);
    size_t nonfinite = 0;
    auto out = test::run_roots(prog, in, &nonfinite);
    size_t tir = 0;  // lanes with total internal reflection
    for (size_t i = 0; i < kN; ++i) {
        const k::V3 a{P[0][i], P[1][i], P[2][i]}, b{N[0][i], N[1][i], N[2][i]}, c{I[0][i], I[1][i], I[2][i]};
        const k::V3 want3[] = {k::cross(a, b), k::cross(a, a), {}, {}, k::normalize(a), k::faceforward(b, c, a),
                               k::reflect(c, b)};
        const float want1[] = {0, 0, k::length(a), k::distance(a, b), 0, 0, 0, k::luminance(a),
                               k::dot(c, a) > 0.0f ? 1.0f : 0.0f};
        const k::V3 rf = k::refract(k::normalize(c), k::normalize(b), std::fabs(u[i]) * 0.5f);
        tir += rf.x == 0.0f && rf.y == 0.0f && rf.z == 0.0f;
        REQUIRE(same_bits(out[9][0][i], rf.x));
        REQUIRE(same_bits(out[9][1][i], rf.y));
        REQUIRE(same_bits(out[9][2][i], rf.z));
        INFO("lane " << i);
        for (size_t r = 0; r < 9; ++r) {
            INFO("root " << r);
            if (r < 7 && r != 2 && r != 3) {
                REQUIRE(same_bits(out[r][0][i], want3[r].x));
                REQUIRE(same_bits(out[r][1][i], want3[r].y));
                REQUIRE(same_bits(out[r][2][i], want3[r].z));
            } else {
                REQUIRE(same_bits(out[r][0][i], want1[r]));
            }
        }
    }
    // The zero vectors normalise to zero themselves: no NaN was scrubbed into it.
    CHECK(nonfinite == 0);
    CHECK(tir > 10);  // both arms of refract were taken
    CHECK(tir < kN - 10);
}
