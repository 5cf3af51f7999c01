// Interning constants with a precomputed hash (Material::leaf_hash, intern_leaf_hashed,
// RuleSet::pconst_hashes, ConstantLeaf) and the canonical zero of a value: the fast
// paths must give exactly the terms and bits of the plain builders.
#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <limits>

#include "fast_path_check.h"
#include "rewrite/template_eval.h"

using namespace cl;
using namespace cl::rw;
using namespace cl::rw::test;

namespace {

uint32_t bits(float x) { return std::bit_cast<uint32_t>(x); }

FoldValue fold_value(Type t, float x, float y, float z) {
    FoldValue v;
    v.type = t;
    v.v[0] = x;
    v.v[1] = y;
    v.v[2] = z;
    return v;
}

}  // namespace

TEST_CASE("a leaf interned with its precomputed hash is the plain builder's term") {
    Material m;
    // Each pair: the hashed intern first (a new term), then the builder finds it.
    TermId f = m.intern_leaf_hashed(Op::Const, Type::Float, 0, 0.25f, 0.25f, 0.25f,
                                    Material::leaf_hash(Op::Const, Type::Float, 0, 0.25f, 0.25f, 0.25f));
    CHECK(m.const_float(0.25f) == f);
    TermId i = m.intern_leaf_hashed(Op::Const, Type::Int, 5, 0, 0, 0, Material::leaf_hash(Op::Const, Type::Int, 5, 0, 0, 0));
    CHECK(m.const_int(5) == i);
    TermId g = m.intern_leaf_hashed(Op::Global, Type::Normal, int32_t(GlobalId::N), 0, 0, 0,
                                    Material::leaf_hash(Op::Global, Type::Normal, int32_t(GlobalId::N), 0, 0, 0));
    CHECK(m.global(GlobalId::N) == g);
    // The builder first, then the hashed intern finds it.
    TermId c = m.const_color(0.1f, 0.2f, 0.3f);
    CHECK(m.intern_leaf_hashed(Op::Const, Type::Color, 0, 0.1f, 0.2f, 0.3f,
                               Material::leaf_hash(Op::Const, Type::Color, 0, 0.1f, 0.2f, 0.3f)) == c);
    // -0 is +0, in the hash and in the term: one term, stored with +0 bits.
    TermId z = m.const_color(0, 0, 0);
    CHECK(Material::leaf_hash(Op::Const, Type::Color, 0, -0.0f, 0, -0.0f) ==
          Material::leaf_hash(Op::Const, Type::Color, 0, 0, 0, 0));
    CHECK(m.intern_leaf_hashed(Op::Const, Type::Color, 0, -0.0f, 0, -0.0f,
                               Material::leaf_hash(Op::Const, Type::Color, 0, -0.0f, 0, -0.0f)) == z);
    CHECK(m.const_float(-0.0f) == m.const_float(0.0f));
    CHECK(bits(m.term(m.const_float(-0.0f)).f[0]) == 0u);
    const float nf[3] = {-0.0f, 1.0f, -0.0f};
    CHECK(bits(m.term(m.intern(Op::Const, Type::Vector, 0, nf, {})).f[2]) == 0u);
    CHECK(m.intern(Op::Const, Type::Vector, 0, nf, {}) == m.const_triple(Type::Vector, 0, 1, 0));
    // Distinct values stay distinct.
    CHECK(m.const_float(0.5f) != f);
    CHECK(m.const_float(-0.25f) != f);
}

TEST_CASE("intern_constant and ConstantLeaf give the builders' terms") {
    Material m;
    CHECK(intern_constant(m, fold_value(Type::Int, 3, 3, 3)) == m.const_int(3));
    CHECK(intern_constant(m, fold_value(Type::Float, 1.5f, 1.5f, 1.5f)) == m.const_float(1.5f));
    CHECK(intern_constant(m, fold_value(Type::Color, 1, 0.5f, -2)) == m.const_color(1, 0.5f, -2));
    CHECK(intern_constant(m, fold_value(Type::Normal, 0, 0, 1)) == m.const_triple(Type::Normal, 0, 0, 1));
    const ConstantLeaf l = constant_leaf(fold_value(Type::Float, 2, 2, 2));
    CHECK(l.type == Type::Float);
    CHECK(l.ival == 0);
    CHECK((l.x == 2 && l.y == 2 && l.z == 2));
    CHECK(l.intern(m, l.hash()) == m.const_float(2));
    const ConstantLeaf k = constant_leaf(fold_value(Type::Int, 7, 7, 7));
    CHECK((k.type == Type::Int && k.ival == 7 && k.x == 0));
}

TEST_CASE("the rule sets' constant hashes are those of their terms") {
    SourceManager sm;
    Diagnostics diag(sm);
    for (const char* name : kShippedTargets) {
        INFO(name);
        auto rs = shipped_rule_set(name, sm, diag);
        REQUIRE(rs->pconst_hashes.size() == rs->consts.size());
        REQUIRE(rs->pconsts.size() == rs->consts.size());
        Material m;
        size_t numeric = 0;
        for (size_t i = 0; i < rs->consts.size(); ++i) {
            if (!rs->pconsts[i].is_const) {
                CHECK(rs->pconst_hashes[i] == 0u);
                continue;
            }
            ++numeric;
            const ConstantLeaf l = constant_leaf(rs->pconsts[i].c);
            CHECK(rs->pconst_hashes[i] == l.hash());
            // Interned with the stored hash, the constant is the term intern_constant makes.
            const TermId t = l.intern(m, rs->pconst_hashes[i]);
            CHECK(intern_constant(m, rs->pconsts[i].c) == t);
        }
        CHECK(numeric > 10);
    }
}

TEST_CASE("a canonical value has +0 for -0 and keeps everything else") {
    Val v;
    v.is_const = true;
    v.c = fold_value(Type::Color, -0.0f, 0.5f, -3.0f);
    Val c = canonical(v);
    CHECK(bits(c.c.v[0]) == 0u);
    CHECK(bits(c.c.v[1]) == bits(0.5f));
    CHECK(bits(c.c.v[2]) == bits(-3.0f));
    v.c = fold_value(Type::Float, -1e-40f, -1e-40f, -1e-40f);  // a negative denormal stays
    CHECK(bits(canonical(v).c.v[0]) == bits(-1e-40f));
    v.c.v[0] = std::numeric_limits<float>::infinity();
    CHECK(std::isinf(canonical(v).c.v[0]));
    // A value that is not a constant is left as it is (its lanes are not read).
    Val t;
    t.id = 3;
    t.c = fold_value(Type::Float, -0.0f, -0.0f, -0.0f);
    CHECK(bits(canonical(t).c.v[0]) == bits(-0.0f));
    CHECK(canonical(t).id == 3u);
}
