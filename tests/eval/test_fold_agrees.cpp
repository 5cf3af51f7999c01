// Constant folding (algebra/fold.cpp) and evaluation (eval/) must agree: for every
// foldable built-in and each of its signatures, the call is evaluated over points
// that include zeros, negatives, integers and equal pairs, and the folder is given
// the same argument values as constants. Both use algebra/scalar_kernels.h, so the
// results must be equal bit for bit wherever the folder folds.
#include <catch2/catch.hpp>

#include <fmt/format.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <random>

#include "algebra/fold.h"
#include "algebra/material.h"
#include "eval_test_util.h"

using namespace cl;

namespace {

constexpr size_t kN = 600;
constexpr int kSources = 9;  // u, v, P.xyz, N.xyz, I.x

struct Sources {
    std::vector<float> s[kSources];
    eval::Inputs in;
    Sources() {
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> d(-3.0f, 3.0f);
        const float special[] = {-2.0f, -1.5f, -1.0f, -0.5f, 0.0f, 0.5f, 1.0f, 2.0f, 3.0f};
        for (int j = 0; j < kSources; ++j) {
            s[j].resize(kN);
            for (size_t i = 0; i < kN; ++i)  // the first third exact special values, often equal across sources
                s[j][i] = i < kN / 3 ? special[(i * (j % 3 + 1) + (i / 9) * j) % 9] : d(rng);
        }
        in.n = kN;
        in.u = s[0].data(), in.v = s[1].data();
        for (int c = 0; c < 3; ++c) in.P[c] = s[2 + c].data(), in.N[c] = s[5 + c].data();
        in.I[0] = s[8].data();
    }
};

TermId source(Material& m, int j) {
    j %= kSources;
    if (j == 0) return m.global(GlobalId::u);
    if (j == 1) return m.global(GlobalId::v);
    if (j < 5) return m.component(m.global(GlobalId::P), j - 2);
    if (j < 8) return m.component(m.global(GlobalId::N), j - 5);
    return m.component(m.global(GlobalId::I), 0);
}

// A varying argument of type t, built from sources (never a constant, so never folded).
TermId arg(Material& m, Type t, int j) {
    if (t == Type::Float) return source(m, j);
    if (t == Type::Int)  // small ints, negative ones included
        return m.call(Fn::Cast, Type::Int, {m.call(Fn::Mul, Type::Float, {source(m, j), m.const_float(2.0f)})});
    return m.call(Fn::MakeTriple, t, {source(m, 3 * j), source(m, 3 * j + 1), source(m, 3 * j + 2)});
}

struct Sig {
    Type result;
    std::vector<Type> args;
};

// The signatures the front-end produces for fn (see builtins.h and Material::apply).
std::vector<Sig> signatures(Fn fn) {
    const Type F = Type::Float, I = Type::Int, C = Type::Color, V = Type::Vector, P = Type::Point;
    const BuiltinInfo& b = builtin_info(fn);
    switch (fn) {
        case Fn::Eq: case Fn::Ne: case Fn::Lt: case Fn::Le: case Fn::Gt: case Fn::Ge:
            return {{I, {F, F}}, {I, {C, C}}, {I, {I, I}}};
        case Fn::And: case Fn::Or: case Fn::BitAnd: case Fn::BitOr: case Fn::BitXor: case Fn::Shl: case Fn::Shr:
            return {{I, {I, I}}};
        case Fn::Not: case Fn::BitNot: return {{I, {I}}};
        case Fn::IsNan: case Fn::IsInf: case Fn::IsFinite: return {{I, {F}}};
        case Fn::Select: return {{F, {I, F, F}}, {C, {I, C, C}}};
        case Fn::MakeTriple: return {{C, {F, F, F}}};
        case Fn::Cast: return {{I, {F}}, {C, {F}}, {F, {I}}, {V, {C}}};
        case Fn::Comp: return {};  // needs a constant index: covered below
        case Fn::Hypot: return {{F, {F, F}}, {F, {F, F, F}}};
        case Fn::Dot: return {{F, {V, V}}};
        case Fn::Cross: return {{V, {V, V}}};
        case Fn::Length: return {{F, {V}}};
        case Fn::Distance: return {{F, {P, P}}};
        case Fn::Normalize: return {{V, {V}}};
        case Fn::Faceforward: return {{V, {V, V, V}}};
        case Fn::Reflect: return {{V, {V, V}}};
        case Fn::Refract: return {{V, {V, V, F}}};
        case Fn::Rotate: return {{P, {P, F, V}}, {P, {P, F, P, P}}};
        case Fn::Luminance: return {{F, {C}}};
        case Fn::Div: case Fn::Mod: {
            return {{F, {F, F}}, {C, {C, C}}, {I, {I, I}}};
        }
        default: {
            std::vector<Sig> out;
            for (int n = b.min_args; n <= b.max_args; ++n) {
                out.push_back({F, std::vector<Type>(size_t(n), F)});
                out.push_back({C, std::vector<Type>(size_t(n), C)});
            }
            return out;
        }
    }
}

// Evaluates the call and its arguments, folds at every point, compares.
void check(Material& m, Fn fn, TermId call, const std::vector<TermId>& args, const Sources& src) {
    std::vector<TermId> roots{call};
    roots.insert(roots.end(), args.begin(), args.end());
    test::Outputs out = test::run_roots(m, roots, src.in);
    const Type rt = m.term(call).type;
    const int lanes = is_triple(rt) ? 3 : 1;
    size_t folded = 0;
    for (size_t i = 0; i < kN; ++i) {
        FoldValue in[4];
        for (size_t a = 0; a < args.size(); ++a) {
            in[a].type = m.term(args[a]).type;
            for (int l = 0; l < 3; ++l) in[a].v[l] = out[a + 1][is_triple(in[a].type) ? l : 0][i];
        }
        FoldValue f;
        if (!fold_builtin(fn, rt, std::span<const FoldValue>(in, args.size()), f)) continue;
        ++folded;
        for (int l = 0; l < lanes; ++l) {
            const float e = out[0][l][i];
            if (std::memcmp(&e, &f.v[l], 4) != 0) {
                std::string a;
                for (size_t k = 0; k < args.size(); ++k)
                    a += fmt::format(" ({}, {}, {})", in[k].v[0], in[k].v[1], in[k].v[2]);
                FAIL(fmt::format("{} -> {}: folded {} but evaluated {} (lane {}) at args{}", builtin_info(fn).name,
                                 type_name(rt), f.v[l], e, l, a));
            }
        }
    }
    INFO(builtin_info(fn).name << " -> " << type_name(rt));
    CHECK(folded >= kN / 4);  // the comparison is not vacuous
}

}  // namespace

TEST_CASE("folding a built-in on constants equals evaluating it, for every foldable built-in", "[eval][fold]") {
    Sources src;
    int tested = 0;
    for (uint16_t f = 0; f < static_cast<uint16_t>(Fn::Count); ++f) {
        const Fn fn = static_cast<Fn>(f);
        if (!builtin_info(fn).foldable) continue;
        const std::vector<Sig> sigs = signatures(fn);
        if (fn != Fn::Comp) {
            INFO(builtin_info(fn).name);
            CHECK(!sigs.empty());
        }
        for (const Sig& s : sigs) {
            Material m;
            std::vector<TermId> a;
            for (size_t j = 0; j < s.args.size(); ++j) a.push_back(arg(m, s.args[j], int(j) + 1));
            check(m, fn, m.call(fn, s.result, a), a, src);
            ++tested;
        }
    }
    for (int c = 0; c < 3; ++c) {  // component access with a constant index
        Material m;
        std::vector<TermId> a{arg(m, Type::Color, 1), m.const_int(c)};
        check(m, Fn::Comp, m.call(Fn::Comp, Type::Float, a), a, src);
        ++tested;
    }
    CHECK(tested > 120);
}

TEST_CASE("the folder follows OSL's safe maths where the C library differs", "[eval][fold]") {
    Material m;
    auto fold1 = [&](Fn fn, std::initializer_list<TermId> args) {
        TermId t = m.apply(fn, args);
        float v[3];
        REQUIRE(m.const_value(t, v));
        return v[0];
    };
    CHECK(fold1(Fn::Log, {m.const_float(-1.0f)}) == std::log(FLT_MIN));
    CHECK(fold1(Fn::Log, {m.const_float(0.0f)}) == std::log(FLT_MIN));
    CHECK(fold1(Fn::Pow, {m.const_float(-2.0f), m.const_float(0.5f)}) == 0.0f);
    CHECK(fold1(Fn::Pow, {m.const_float(-2.0f), m.const_float(3.0f)}) == -8.0f);
    CHECK(fold1(Fn::Pow, {m.const_float(0.0f), m.const_float(0.0f)}) == 1.0f);
    CHECK(fold1(Fn::Hypot, {m.const_float(3.0f), m.const_float(4.0f)}) == 5.0f);
    // Triples compare componentwise, all components must hold.
    TermId a = m.const_color(1, 2, 3), b = m.const_color(2, 3, 1), c = m.const_color(2, 3, 4);
    CHECK(fold1(Fn::Lt, {a, b}) == 0.0f);
    CHECK(fold1(Fn::Lt, {a, c}) == 1.0f);
    CHECK(fold1(Fn::Ne, {a, b}) == 1.0f);
    CHECK(fold1(Fn::Eq, {a, m.const_color(1, 2, 3)}) == 1.0f);
    // NaN-producing folds stay unfolded, so the evaluator's NaN rule applies.
    FoldValue x[2], out;
    x[0].v[0] = x[0].v[1] = x[0].v[2] = 1e30f;
    x[1] = x[0];
    CHECK_FALSE(fold_builtin(Fn::Mul, Type::Float, std::span<const FoldValue>(x, 2), out));
}
