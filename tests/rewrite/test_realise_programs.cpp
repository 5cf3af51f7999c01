// The realisation programs (RuleSet::realise_programs) against the template walk they
// replace, term for term: every normal form of the shipped targets is realised by a
// program, and the arena it builds is the walk's, in the same order.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "fast_path_check.h"
#include "rewrite/template_eval.h"

using namespace cl;
using namespace cl::rw;
using namespace cl::rw::test;

namespace {

// The expressions of test_realise_shortcuts plus weights and layers that exercise
// every closure step: varying, constant, zero and unit weights, sums and layers.
const std::initializer_list<const char*> kExprs = {
    "diffuse(N)", "color(1) * diffuse(N)", "0.5 * diffuse(N) + 0.5 * diffuse(N)", "color(u, v, 0) * diffuse(N)",
    "emission()", "transparent()", "0 * diffuse(N)", "u * emission() + (1 - u) * diffuse(N)",
    "layer(dielectric_bsdf(N, vector(0), color(1), color(0), 0.1, 0.1, 1.5, \"ggx\"), diffuse(N))",
    "layer(dielectric_bsdf(N, vector(0), color(1), color(0), u, v, 1.5, \"ggx\"), color(u) * diffuse(N))",
    "generalized_schlick_bsdf(N, vector(0), color(1), color(0), 0.2, 0.2, color(0.9), color(1), 5, \"ggx\")",
    "generalized_schlick_bsdf(N, vector(0), color(1), color(0), u, u, color(u, v, 0.5), color(1), 5, \"ggx\")",
    "microfacet(\"ggx\", N, vector(0), 0.3, 0.3, 1.5, 0) + 0 * diffuse(N)",
    "v * transparent() + u * emission() + color(0.2, u, 0.1) * diffuse(N)"};

}  // namespace

TEST_CASE("realisation programs build the arena of the template walk, term for term") {
    SourceManager sm;
    Diagnostics diag(sm);
    auto inputs = load_inputs(true, kExprs, sm, diag);
    for (const char* name : kShippedTargets) {
        auto fast = shipped_rule_set(name, sm, diag);
        // Every normal form that builds a closure has a program.
        for (size_t s = 0; s < fast->states.size(); ++s) {
            INFO(name << " " << fast->states[s].name);
            REQUIRE(fast->realise_program(int(s)) != nullptr);
        }
        RuleSet walk = *fast;
        walk.realise_programs.clear();
        REQUIRE(walk.realise_program(0) == nullptr);
        require_same_rewrites(inputs, *fast, walk, default_and({{"merge_normals", 0}}), name);
        // With the shortcuts off too (both sides then take the general weight path).
        RuleSet fast_general = *fast, walk_general = walk;
        fast_general.realise_shortcuts = walk_general.realise_shortcuts = false;
        require_same_rewrites(inputs, fast_general, walk_general, default_and({}), std::string(name) + " general");
    }
}

TEST_CASE("a realisation program builds closures of a realised form from its fields") {
    SourceManager sm;
    Diagnostics diag(sm);
    auto rs = shipped_rule_set("metallic_roughness", sm, diag);
    auto m = load_expression("color(0.25, 0.5, 0.75) * diffuse(N)", sm, diag);
    REQUIRE(m);
    RewriteResult r = rewrite(*m, *rs);
    // Surface(base_color, metallic 0, ...) realises as layer(specular * schlick, base * diffuse)
    // or base * diffuse when the specular factor is 0: either way a scaled diffuse of
    // the base colour is reachable from the root.
    bool found = false;
    std::vector<TermId> stack = {r.material.root};
    while (!stack.empty()) {
        TermId id = stack.back();
        stack.pop_back();
        const Term& t = r.material.term(id);
        if (t.op == Op::Scale) {
            float w[3];
            TermId c = r.material.kid(id, 1);
            if (r.material.const_value(r.material.kid(id, 0), w) && r.material.term(c).op == Op::Closure &&
                r.material.closure_decl(uint32_t(r.material.term(c).ival)).name == "diffuse")
                found = found || (w[0] == 0.25f && w[1] == 0.5f && w[2] == 0.75f);
        }
        if (t.op == Op::Sum || t.op == Op::Scale || t.op == Op::Layer)
            for (TermId k : r.material.kids(id)) stack.push_back(k);
    }
    REQUIRE(found);
    REQUIRE(check_invariants(r.material).empty());
}
