// Partial evaluation: classification of terms and substitution with re-folding.
#include <catch2/catch.hpp>

#include <unordered_map>

#include "eval/partial_eval.h"

using namespace cl;
using namespace cl::eval;

TEST_CASE("terms are classified as constant, uniform, uv or position", "[eval][partial]") {
    Material m;
    ShaderParam p;
    p.name = "Kd";
    m.params.push_back(p);
    TermId kd = m.param(0);
    TermId u = m.global(GlobalId::u), P = m.global(GlobalId::P);
    TermId c = m.const_float(0.5f);
    TermId uni = m.apply(Fn::Mul, {kd, c});
    TermId uv = m.apply(Fn::Add, {uni, m.apply(Fn::Sin, {u})});
    TermId pos = m.apply(Fn::Add, {uv, m.component(P, 0)});
    TermId t = m.apply(Fn::Mul, {m.global(GlobalId::time), c});
    TermId back = m.call(Fn::Backfacing, Type::Int, std::span<const TermId>{});
    std::vector<Variation> v = classify(m);
    CHECK(v[c] == Variation::Constant);
    CHECK(v[uni] == Variation::Uniform);
    CHECK(v[uv] == Variation::UV);
    CHECK(v[pos] == Variation::Position);
    CHECK(v[t] == Variation::Uniform);
    CHECK(v[back] == Variation::Position);
    CHECK(std::string(variation_name(Variation::UV)) == "uv");
}

TEST_CASE("substitution re-folds what becomes constant", "[eval][partial]") {
    Material m;
    TermId u = m.global(GlobalId::u);
    TermId x = m.apply(Fn::Sin, {u});
    TermId y = m.apply(Fn::Add, {m.apply(Fn::Mul, {x, m.const_float(2.0f)}), m.const_float(1.0f)});
    TermId z = m.apply(Fn::Add, {y, u});
    std::unordered_map<TermId, TermId> s = {{x, m.const_float(0.25f)}};
    TermId y2 = substitute(m, y, s);
    float val[3];
    REQUIRE(m.const_value(y2, val));
    CHECK(val[0] == 1.5f);
    TermId z2 = substitute(m, z, s);
    CHECK_FALSE(m.is_const(z2));
    CHECK(classify(m, z2) == Variation::UV);
    CHECK(substitute(m, u, s) == u);  // untouched terms keep their id
}
