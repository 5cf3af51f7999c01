// The copies a compiled rule set keeps side by side for the rewriter (rule_set.h):
// the normal forms' field names (NormalForm::field_name) and the options' values
// (RuleSet::option_defaults), which a rewrite reads in place.
#include <catch2/catch.hpp>

#include <string>

#include "fast_path_check.h"
#include "rewrite/expr_builder.h"

using namespace cl;
using namespace cl::rw;
using namespace cl::rw::test;

namespace {

// The base colour a rewrite of translucent(N) gives with metallic_roughness `rs`,
// which sets it to colour(translucency_as_reflection).
float translucent_base_color(const RuleSet& rs, const RewriteOptions& opt = {}) {
    Material m;
    SourceManager sm;
    Diagnostics diag(sm);
    m.root = build_expression(m, "translucent(N)", sm, diag);
    REQUIRE(m.root != kNoTerm);
    RewriteResult r = rewrite(m, rs, opt);
    REQUIRE(r.form.name == "Surface");
    REQUIRE(r.form.fields[0].name == "base_color");
    return r.form.fields[0].value.v[0];
}

}  // namespace

TEST_CASE("the field names side by side are the fields' names, and name a rewrite's fields") {
    SourceManager sm;
    Diagnostics diag(sm);
    for (const char* name : kShippedTargets) {
        INFO(name);
        auto rs = shipped_rule_set(name, sm, diag);
        for (const NormalForm& nf : rs->states) {
            REQUIRE(nf.field_name_spans.size() == nf.fields.size());
            for (size_t i = 0; i < nf.fields.size(); ++i) CHECK(nf.field_name(i) == nf.fields[i].name);
        }
    }
    auto mr = shipped_rule_set("metallic_roughness", sm, diag);
    Material m;
    m.root = build_expression(m, "0.5 * diffuse(N)", sm, diag);
    REQUIRE(m.root != kNoTerm);
    RewriteResult r = rewrite(m, *mr, {});
    const NormalForm& surface = mr->states[size_t(mr->state_index("Surface"))];
    REQUIRE(r.form.fields.size() == surface.fields.size());
    const char* expected[] = {"base_color", "metallic",     "roughness", "specular",  "ior",
                              "N",          "emission",     "transparency", "clearcoat", "clearcoat_roughness",
                              "clearcoat_N"};
    REQUIRE(r.form.fields.size() == std::size(expected));
    for (size_t i = 0; i < std::size(expected); ++i) CHECK(r.form.fields[i].name == expected[i]);
    CHECK(r.form.fields[0].value.v[1] == 0.5f);  // base_color: the weight times colour(1)
}

TEST_CASE("a rewrite without overrides reads the options' values in place; overrides still win") {
    SourceManager sm;
    Diagnostics diag(sm);
    for (const char* name : kShippedTargets) {
        INFO(name);
        auto rs = shipped_rule_set(name, sm, diag);
        REQUIRE(rs->option_defaults.size() == rs->options.size());
        for (size_t i = 0; i < rs->options.size(); ++i) CHECK(rs->option_defaults[i] == rs->options[i].value);
    }
    auto mr = shipped_rule_set("metallic_roughness", sm, diag);
    const int o = mr->option_index("translucency_as_reflection");
    REQUIRE(o >= 0);
    CHECK(translucent_base_color(*mr) == 0.5f);
    RewriteOptions half;
    half.overrides = {{"translucency_as_reflection", 0.125}};
    CHECK(translucent_base_color(*mr, half) == 0.125f);
    // The values side by side are what a rewrite without overrides reads...
    RuleSet changed = *mr;
    changed.option_defaults[size_t(o)] = 0.25;
    CHECK(translucent_base_color(changed) == 0.25f);
    CHECK(translucent_base_color(changed, half) == 0.125f);
    // ...and a rule set without them (built by hand) copies the options' values.
    RuleSet without = *mr;
    without.option_defaults.clear();
    CHECK(translucent_base_color(without) == 0.5f);
}
