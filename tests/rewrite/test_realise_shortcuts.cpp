// The realisation's shortcuts (RuleSet::realise_shortcuts) against the general paths
// they replace, term for term: a Scale weight that is a field (or its conversion) and
// folds to 0 or 1 is read off its slot instead of running its program, and an input
// root that is already its own realisation is not realised a second time for its
// outputs. Also the leaf interning of constants (Material::intern_leaf) against the
// general intern().
#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "fast_path_check.h"

using namespace cl;
using namespace cl::rw;
using namespace cl::rw::test;

TEST_CASE("realisation shortcuts build the arena of the general paths, term for term") {
    SourceManager sm;
    Diagnostics diag(sm);
    // Inputs already in realised form (the second realisation the shortcut skips),
    // weights of 0 and 1 on every field kind, varying weights, and the corpus sample.
    auto inputs = load_inputs(true,
                              {"diffuse(N)", "color(1) * diffuse(N)", "0.5 * diffuse(N) + 0.5 * diffuse(N)",
                               "color(u, v, 0) * diffuse(N)", "emission()", "transparent()",
                               "layer(dielectric_bsdf(N, vector(0), color(1), color(0), 0.1, 0.1, 1.5, \"ggx\"), diffuse(N))",
                               "u * emission() + (1 - u) * diffuse(N)",
                               "generalized_schlick_bsdf(N, vector(0), color(1), color(0), 0.2, 0.2, color(0.9), color(1), 5, \"ggx\")",
                               "microfacet(\"ggx\", N, vector(0), 0.3, 0.3, 1.5, 0) + 0 * diffuse(N)"},
                              sm, diag);
    size_t skipped = 0;
    for (const char* name : kShippedTargets) {
        auto fast = shipped_rule_set(name, sm, diag);
        RuleSet general = *fast;
        general.realise_shortcuts = false;
        require_same_rewrites(inputs, *fast, general, default_and({}), name);
        // The shortcut for roots in realised form does apply to some inputs.
        for (const auto& in : inputs) {
            RewriteResult r = rewrite(*in, *fast);
            skipped += r.material.root == in->root;
        }
    }
    REQUIRE(skipped > 0);
}

TEST_CASE("constants and globals intern as leaves to the terms intern() makes") {
    Material m;
    const float values[] = {0.0f, -0.0f, 1.0f, -2.5f, 1e-40f, 3.4e38f, 0.03f};
    std::vector<TermId> ids;
    // More constants than the table's first size, so that it grows in between.
    for (int i = 0; i < 1500; ++i) {
        const float v = i < 7 ? values[i] : float(i) * 0.37f;
        TermId a = m.const_float(v);
        float f[3] = {v, v, v};
        REQUIRE(m.intern(Op::Const, Type::Float, 0, f, {}) == a);
        TermId c = m.const_triple(Type::Color, v, 2 * v, -v);
        float g[3] = {v, 2 * v, -v};
        REQUIRE(m.intern(Op::Const, Type::Color, 0, g, {}) == c);
        TermId n = m.const_int(i - 700);
        REQUIRE(m.intern(Op::Const, Type::Int, i - 700, nullptr, {}) == n);
        ids.push_back(a);
        ids.push_back(c);
        ids.push_back(n);
    }
    // -0 and +0 are one constant, in both paths.
    REQUIRE(m.const_float(-0.0f) == m.const_float(0.0f));
    REQUIRE(std::bit_cast<uint32_t>(m.term(m.const_float(-0.0f)).f[0]) == 0u);
    // Terms made by intern() first are found by the leaf path.
    Material fresh;
    float h[3] = {7.25f, 7.25f, 7.25f};
    TermId x = fresh.intern(Op::Const, Type::Float, 0, h, {});
    REQUIRE(fresh.const_float(7.25f) == x);
    TermId n = fresh.intern(Op::Global, global_type(GlobalId::N), int32_t(GlobalId::N), nullptr, {});
    REQUIRE(fresh.global(GlobalId::N) == n);
    TermId s = fresh.const_string("ggx");
    REQUIRE(fresh.intern(Op::Const, Type::String, fresh.intern_string("ggx"), nullptr, {}) == s);
    // A string hashed by the caller (a rule set's constants) is the same string.
    REQUIRE(fresh.const_string("ggx", Material::string_hash("ggx")) == s);
    REQUIRE(fresh.intern_string("beckmann", Material::string_hash("beckmann")) == fresh.intern_string("beckmann"));
    // Everything made before the table grew is found again, and the invariants hold.
    for (size_t i = 0; i < ids.size(); i += 3) {
        const Term& t = m.term(ids[i]);
        REQUIRE(m.const_float(t.f[0]) == ids[i]);
    }
    REQUIRE(check_invariants(m).empty());
    REQUIRE(check_invariants(fresh).empty());
}
