// The shipped rule sets' programs compiled to C++ (compiled_rules.h) against the
// interpreter on the same programs, term for term; and a rule file that differs from
// the one compiled in, even by one constant, is interpreted.
#include <catch2/catch.hpp>

#include <string>

#include "fast_path_check.h"
#include "rewrite/compiled_rules.h"

using namespace cl;
using namespace cl::rw;
using namespace cl::rw::test;

namespace {

const std::initializer_list<const char*> kExprs = {
    "diffuse(N)", "0.5 * diffuse(N) + 0.5 * diffuse(N)", "color(u, v, 0) * diffuse(N)",
    "u * emission() + (1 - u) * diffuse(N)",
    "layer(dielectric_bsdf(N, vector(0), color(1), color(0), u, v, 1.5, \"ggx\"), color(u) * diffuse(N))",
    "generalized_schlick_bsdf(N, vector(0), color(1), color(0), u, u, color(u, v, 0.5), color(1), 5, \"ggx\")",
    "conductor_bsdf(N, vector(0), u, u, color(0.2, 0.9, 1.1), color(3.9, 2.4, 2.2), \"ggx\")",
    "v * transparent() + u * emission() + color(0.2, u, 0.1) * diffuse(N)"};

}  // namespace

TEST_CASE("every program of a shipped rule set runs compiled") {
    SourceManager sm;
    Diagnostics diag(sm);
    for (const char* name : kShippedTargets) {
        INFO(name);
        auto rs = shipped_rule_set(name, sm, diag);
        REQUIRE(rs->compiled.size() == rs->pcode.size());
        size_t programs = 0;
        for (const auto* list : {&rs->programs, &rs->rule_programs, &rs->realise_programs})
            for (const TProgram& p : *list)
                if (p.count) {
                    ++programs;
                    REQUIRE(rs->compiled_program(p.begin) != nullptr);
                }
        REQUIRE(programs > 20);
        // A program that was never built (begin 0, the leading End) has no function.
        REQUIRE(rs->compiled_program(0) == nullptr);
    }
}

TEST_CASE("compiled programs build the interpreter's arena, term for term") {
    SourceManager sm;
    Diagnostics diag(sm);
    auto inputs = load_inputs(true, kExprs, sm, diag);
    REQUIRE(inputs.size() > 100);
    for (const char* name : kShippedTargets) {
        auto compiled = shipped_rule_set(name, sm, diag);
        REQUIRE(!compiled->compiled.empty());
        RuleSet interpreted = *compiled;
        interpreted.compiled.clear();
        require_same_rewrites(inputs, *compiled, interpreted, default_and({{"merge_normals", 0}}), name);
    }
}

TEST_CASE("a rule file that differs from the compiled one is interpreted") {
    SourceManager sm;
    Diagnostics diag(sm);
    const auto shipped = sm.load(rules_path_for_target("metallic_roughness"));
    REQUIRE(shipped);
    const std::string text(sm.text(*shipped));
    REQUIRE(!text.empty());
    // The same text under another name: the same programs, so the compiled code.
    auto same = compile_rule_set(sm.add("copy_of_metallic_roughness.rules", text), sm, diag);
    REQUIRE(same);
    REQUIRE(attach_compiled_programs(*same) == "metallic_roughness");
    REQUIRE(!same->compiled.empty());
    // A TD's edit of one constant of a formula that the optimiser folds into other
    // constants: other programs, interpreted, and the edit takes effect.
    std::string edited = text;
    const std::string from = "func sheen_eavg(r) = 0.3612 *", to = "func sheen_eavg(r) = 0.5 *";
    const size_t at = edited.find(from);
    REQUIRE(at != std::string::npos);
    edited.replace(at, from.size(), to);
    auto changed = compile_rule_set(sm.add("edited_metallic_roughness.rules", edited), sm, diag);
    REQUIRE(changed);
    REQUIRE(changed->compiled.empty());
    REQUIRE(attach_compiled_programs(*changed).empty());
    REQUIRE(program_fingerprint(*changed) != program_fingerprint(*same));

    auto m = load_expression("sheen_bsdf(N, color(1), 0.5)", sm, diag);
    REQUIRE(m);
    auto base_color = [](const RewriteResult& r) {
        for (const FormField& f : r.form.fields)
            if (f.name == "base_color") return f.term;
        return kNoTerm;
    };
    RewriteResult a = rewrite(*m, *same), b = rewrite(*m, *changed);
    float ca[3], cb[3];
    REQUIRE(base_color(a) != kNoTerm);
    REQUIRE(base_color(b) != kNoTerm);
    REQUIRE(a.material.const_value(base_color(a), ca));
    REQUIRE(b.material.const_value(base_color(b), cb));
    // 0.3612 -> 0.5 scales the sheen albedo, and so the base colour, by 0.5 / 0.3612.
    REQUIRE(cb[0] == Approx(ca[0] * 0.5 / 0.3612).epsilon(1e-5));
    REQUIRE(ca[0] > 0.05f);
}

TEST_CASE("an edit of a constant's value keeps the compiled programs, which read it") {
    SourceManager sm;
    Diagnostics diag(sm);
    const auto shipped = sm.load(rules_path_for_target("diffuse"));
    REQUIRE(shipped);
    std::string edited(sm.text(*shipped));
    const std::string from = "func burley_albedo(r) = 0.952948 +", to = "func burley_albedo(r) = 0.95 +";
    const size_t at = edited.find(from);
    REQUIRE(at != std::string::npos);
    edited.replace(at, from.size(), to);
    auto same = compile_rule_set(*shipped, sm, diag);
    auto changed = compile_rule_set(sm.add("edited_diffuse.rules", edited), sm, diag);
    REQUIRE(same);
    REQUIRE(changed);
    // The same instructions on other constants: the compiled code, run on the new value.
    // (A value that another constant of the file already has would merge the two, and
    // so change the programs' layout: that file is interpreted.)
    REQUIRE(!changed->compiled.empty());
    REQUIRE(program_fingerprint(*changed) == program_fingerprint(*same));
    auto m = load_expression("burley_diffuse_bsdf(N, color(1), 0)", sm, diag);
    REQUIRE(m);
    float a[3], b[3];
    RewriteResult ra = rewrite(*m, *same), rb = rewrite(*m, *changed);
    REQUIRE(ra.form.fields[0].term != kNoTerm);
    REQUIRE(rb.form.fields[0].term != kNoTerm);
    REQUIRE(ra.material.const_value(ra.form.fields[0].term, a));
    REQUIRE(rb.material.const_value(rb.form.fields[0].term, b));
    // At roughness 0 the albedo is the constant itself.
    CHECK(a[0] == Approx(0.952948f).epsilon(1e-5));
    CHECK(b[0] == Approx(0.95f).epsilon(1e-5));
}
