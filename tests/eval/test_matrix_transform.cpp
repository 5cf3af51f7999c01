// transform(matrix, x): points, vectors and normals by constant, projective and varying
// matrices, against a double-precision reference of OSL's row-vector convention
// (x' = x M, translation in row 3, points divided by w, normals by the inverse transpose).
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <random>

#include "eval/evaluator.h"
#include "eval_test_util.h"

using namespace cl;
using namespace cl::eval;

namespace {

constexpr size_t kN = 300;  // two batches, the second partial

using M4 = std::array<double, 16>;  // row-major

std::array<double, 3> ref_point(const M4& m, const double x[3]) {
    double o[4];
    for (int c = 0; c < 4; ++c) o[c] = x[0] * m[c] + x[1] * m[4 + c] + x[2] * m[8 + c] + m[12 + c];
    const double w = o[3] != 0 ? o[3] : 1.0;
    return {o[0] / w, o[1] / w, o[2] / w};
}

std::array<double, 3> ref_vector(const M4& m, const double x[3]) {
    std::array<double, 3> o;
    for (int c = 0; c < 3; ++c) o[c] = x[0] * m[c] + x[1] * m[4 + c] + x[2] * m[8 + c];
    return o;
}

// Inverse by cofactors of the 4x4 (independent of the evaluator's Gauss-Jordan).
M4 inverse(const M4& a) {
    M4 inv;
    inv[0] = a[5] * a[10] * a[15] - a[5] * a[11] * a[14] - a[9] * a[6] * a[15] + a[9] * a[7] * a[14] +
             a[13] * a[6] * a[11] - a[13] * a[7] * a[10];
    inv[4] = -a[4] * a[10] * a[15] + a[4] * a[11] * a[14] + a[8] * a[6] * a[15] - a[8] * a[7] * a[14] -
             a[12] * a[6] * a[11] + a[12] * a[7] * a[10];
    inv[8] = a[4] * a[9] * a[15] - a[4] * a[11] * a[13] - a[8] * a[5] * a[15] + a[8] * a[7] * a[13] +
             a[12] * a[5] * a[11] - a[12] * a[7] * a[9];
    inv[12] = -a[4] * a[9] * a[14] + a[4] * a[10] * a[13] + a[8] * a[5] * a[14] - a[8] * a[6] * a[13] -
              a[12] * a[5] * a[10] + a[12] * a[6] * a[9];
    inv[1] = -a[1] * a[10] * a[15] + a[1] * a[11] * a[14] + a[9] * a[2] * a[15] - a[9] * a[3] * a[14] -
             a[13] * a[2] * a[11] + a[13] * a[3] * a[10];
    inv[5] = a[0] * a[10] * a[15] - a[0] * a[11] * a[14] - a[8] * a[2] * a[15] + a[8] * a[3] * a[14] +
             a[12] * a[2] * a[11] - a[12] * a[3] * a[10];
    inv[9] = -a[0] * a[9] * a[15] + a[0] * a[11] * a[13] + a[8] * a[1] * a[15] - a[8] * a[3] * a[13] -
             a[12] * a[1] * a[11] + a[12] * a[3] * a[9];
    inv[13] = a[0] * a[9] * a[14] - a[0] * a[10] * a[13] - a[8] * a[1] * a[14] + a[8] * a[2] * a[13] +
              a[12] * a[1] * a[10] - a[12] * a[2] * a[9];
    inv[2] = a[1] * a[6] * a[15] - a[1] * a[7] * a[14] - a[5] * a[2] * a[15] + a[5] * a[3] * a[14] +
             a[13] * a[2] * a[7] - a[13] * a[3] * a[6];
    inv[6] = -a[0] * a[6] * a[15] + a[0] * a[7] * a[14] + a[4] * a[2] * a[15] - a[4] * a[3] * a[14] -
             a[12] * a[2] * a[7] + a[12] * a[3] * a[6];
    inv[10] = a[0] * a[5] * a[15] - a[0] * a[7] * a[13] - a[4] * a[1] * a[15] + a[4] * a[3] * a[13] +
              a[12] * a[1] * a[7] - a[12] * a[3] * a[5];
    inv[14] = -a[0] * a[5] * a[14] + a[0] * a[6] * a[13] + a[4] * a[1] * a[14] - a[4] * a[2] * a[13] -
              a[12] * a[1] * a[6] + a[12] * a[2] * a[5];
    inv[3] = -a[1] * a[6] * a[11] + a[1] * a[7] * a[10] + a[5] * a[2] * a[11] - a[5] * a[3] * a[10] -
             a[9] * a[2] * a[7] + a[9] * a[3] * a[6];
    inv[7] = a[0] * a[6] * a[11] - a[0] * a[7] * a[10] - a[4] * a[2] * a[11] + a[4] * a[3] * a[10] +
             a[8] * a[2] * a[7] - a[8] * a[3] * a[6];
    inv[11] = -a[0] * a[5] * a[11] + a[0] * a[7] * a[9] + a[4] * a[1] * a[11] - a[4] * a[3] * a[9] -
              a[8] * a[1] * a[7] + a[8] * a[3] * a[5];
    inv[15] = a[0] * a[5] * a[10] - a[0] * a[6] * a[9] - a[4] * a[1] * a[10] + a[4] * a[2] * a[9] +
              a[8] * a[1] * a[6] - a[8] * a[2] * a[5];
    const double det = a[0] * inv[0] + a[1] * inv[4] + a[2] * inv[8] + a[3] * inv[12];
    for (double& x : inv) x /= det;
    return inv;
}

std::array<double, 3> ref_normal(const M4& m, const double n[3]) {
    const M4 inv = inverse(m);
    std::array<double, 3> o;
    for (int c = 0; c < 3; ++c) o[c] = n[0] * inv[4 * c] + n[1] * inv[4 * c + 1] + n[2] * inv[4 * c + 2];
    return o;
}

// P and u at random; N, Ng and I read P's lanes.
struct Fixture : test::RandomLanes {
    Fixture() : RandomLanes(kN, 5, -3.0f, 3.0f) {
        for (int c = 0; c < 3; ++c) in.N[c] = in.Ng[c] = in.I[c] = P[c].data();
    }
};

TermId matrix_term(Material& m, const M4& e, int varying_entry = -1) {
    std::vector<TermId> k;
    for (int i = 0; i < 16; ++i)
        k.push_back(i == varying_entry ? m.global(GlobalId::u) : m.const_float(float(e[size_t(i)])));
    return m.call(Fn::MakeMatrix, Type::Matrix, k);
}

void check(const test::Outputs& out, size_t root, size_t i, std::array<double, 3> want) {
    for (int c = 0; c < 3; ++c) {
        INFO("root " << root << " lane " << i << " channel " << c);
        CHECK(out[root][c][i] == Approx(want[size_t(c)]).epsilon(2e-5).margin(2e-5));
    }
}

}  // namespace

TEST_CASE("transform() by a constant or varying matrix follows OSL's convention", "[eval][matrix]") {
    Fixture f;
    // A rotation about z by 30 degrees, scaled by (2, 0.5, 1.5), translated by (1, -2, 3).
    const double cz = std::cos(0.5235987755982988), sz = std::sin(0.5235987755982988);
    const M4 affine = {2 * cz, 2 * sz, 0, 0, -0.5 * sz, 0.5 * cz, 0, 0, 0, 0, 1.5, 0, 1, -2, 3, 1};
    // A projective matrix: w = 0.25 x + 2 (never 0 for |x| <= 3).
    const M4 projective = {1, 0, 0, 0.25, 0, 1, 0, 0, 0, 0, 1, 0, 0.5, 0, 0, 2};
    Material m;
    TermId p = m.global(GlobalId::P);
    TermId n = m.convert(p, Type::Normal), v = m.convert(p, Type::Vector);
    TermId ma = matrix_term(m, affine), mp = matrix_term(m, projective), mv = matrix_term(m, affine, 13);
    std::vector<TermId> roots = {
        m.call(Fn::Transform, Type::Point, {ma, p}),  m.call(Fn::Transform, Type::Vector, {ma, v}),
        m.call(Fn::Transform, Type::Normal, {ma, n}), m.call(Fn::Transform, Type::Point, {mp, p}),
        m.call(Fn::Transform, Type::Point, {mv, p}),  m.call(Fn::Transform, Type::Vector, {mv, v}),
    };
    size_t nonfinite = 0;
    const Program prog = Program::compile(m, roots);
    auto out = test::run_roots(prog, f.in, &nonfinite);
    CHECK(nonfinite == 0);
    for (size_t i = 0; i < kN; ++i) {
        const double x[3] = {f.P[0][i], f.P[1][i], f.P[2][i]};
        check(out, 0, i, ref_point(affine, x));
        check(out, 1, i, ref_vector(affine, x));
        check(out, 2, i, ref_normal(affine, x));
        check(out, 3, i, ref_point(projective, x));
        M4 varying = affine;
        varying[13] = f.u[i];  // the y translation is u
        check(out, 4, i, ref_point(varying, x));
        check(out, 5, i, ref_vector(varying, x));  // a vector ignores the translation
    }
    // The normal stays perpendicular to a transformed tangent: n . t = 0 when n0 . t0 = 0.
    const double n0[3] = {0, 0, 1}, t0[3] = {1, 2, 0};
    auto nt = ref_normal(affine, n0), tt = ref_vector(affine, t0);
    CHECK(nt[0] * tt[0] + nt[1] * tt[1] + nt[2] * tt[2] == Approx(0).margin(1e-12));
}

TEST_CASE("transform() of a normal needs a constant, invertible matrix", "[eval][matrix]") {
    Material m;
    TermId n = m.convert(m.global(GlobalId::P), Type::Normal);
    M4 singular{};  // all zero but w
    singular[15] = 1;
    M4 identity{};
    for (int i = 0; i < 4; ++i) identity[size_t(5 * i)] = 1;
    CHECK_THROWS(Program::compile(m, std::vector<TermId>{m.call(Fn::Transform, Type::Normal, {matrix_term(m, singular), n})}));
    CHECK_THROWS(Program::compile(m, std::vector<TermId>{m.call(Fn::Transform, Type::Normal, {matrix_term(m, identity, 0), n})}));
    CHECK_NOTHROW(Program::compile(m, std::vector<TermId>{m.call(Fn::Transform, Type::Normal, {matrix_term(m, identity), n})}));
}
