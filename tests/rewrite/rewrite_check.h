#pragma once
// Helpers of the rewrite tests: the shipped rule sets loaded once, a one-line
// CHECK_REWRITES(input, target, expected) and per-rule hit counts for coverage.
#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <map>
#include <memory>
#include <string>

#include "algebra/material.h"
#include "rewrite/expr_builder.h"
#include "rewrite/rewriter.h"
#include "rewrite/rule_set.h"

namespace cl::rw::test {

// The three shipped targets, loaded and checked once per process.
inline const RuleSet& target(const std::string& name) {
    static std::map<std::string, std::unique_ptr<RuleSet>> sets;
    static SourceManager sm;
    auto& rs = sets[name];
    if (!rs) {
        Diagnostics diag(sm);
        rs = load_rule_set(rules_path_for_target(name), sm, diag);
        if (!rs) FAIL("rule set " << name << " does not load:\n" << diag.format_all());
    }
    return *rs;
}

// Rule hits per target over every CHECK_REWRITES of the run (for the coverage test).
inline std::map<std::string, std::vector<uint32_t>>& coverage() {
    static std::map<std::string, std::vector<uint32_t>> c;
    return c;
}

// Options that count the rules a rewrite to `target_name` applies into coverage().
inline RewriteOptions counting_options(const std::string& target_name) {
    auto& hits = coverage()[target_name];
    hits.resize(target(target_name).rules.size());
    RewriteOptions opt;
    opt.rule_hits = &hits;
    return opt;
}

// Structural equality with a relative tolerance on constants: the expected side is
// written with rounded numbers.
inline bool terms_close(const Material& m, TermId a, TermId b, float tol, std::string* why) {
    if (a == b) return true;
    const Term& x = m.term(a);
    const Term& y = m.term(b);
    if (x.op == Op::Const && y.op == Op::Const && x.type != Type::String && y.type != Type::String) {
        float u[3], v[3];
        m.const_value(a, u);
        m.const_value(b, v);
        for (int i = 0; i < 3; ++i)
            if (std::abs(u[i] - v[i]) > tol * std::max(1.0f, std::abs(v[i]))) {
                if (why) *why = fmt::format("constant {} vs expected {}", u[i], v[i]);
                return false;
            }
        return true;
    }
    if (x.op != y.op || x.ival != y.ival || x.nkids != y.nkids || (x.op != Op::Const && x.type != y.type)) {
        if (why)
            *why = fmt::format("{} #{} ({}) vs expected {} #{} ({})", op_name(x.op), a,
                               x.op == Op::Closure ? m.closure_decl(uint32_t(x.ival)).name : std::to_string(x.ival),
                               op_name(y.op), b,
                               y.op == Op::Closure ? m.closure_decl(uint32_t(y.ival)).name : std::to_string(y.ival));
        return false;
    }
    for (uint16_t i = 0; i < x.nkids; ++i)
        if (!terms_close(m, m.kid(a, i), m.kid(b, i), tol, why)) return false;
    return true;
}

struct Outcome {
    std::unique_ptr<Material> material;
    NormalFormValue form;
    std::string error;
};

// Builds `input`, rewrites it to `target_name` in place and counts the rules applied.
inline Outcome rewrite_text(const std::string& input, const std::string& target_name,
                            std::vector<std::pair<std::string, double>> overrides = {}) {
    Outcome o;
    o.material = std::make_unique<Material>();
    SourceManager sm;
    Diagnostics diag(sm);
    TermId in = build_expression(*o.material, input, sm, diag);
    if (in == kNoTerm) {
        o.error = diag.format_all();
        return o;
    }
    o.material->root = in;
    RewriteOptions opt = counting_options(target_name);
    opt.overrides = std::move(overrides);
    o.form = rewrite_in_place(*o.material, target(target_name), opt);
    intern_fields(*o.material, o.form);
    auto inv = check_invariants(*o.material);
    if (!inv.empty()) o.error = "invariant: " + inv[0];
    return o;
}

inline std::string check_rewrites(const std::string& input, const std::string& target_name, const std::string& expected,
                                  std::vector<std::pair<std::string, double>> overrides = {}) {
    Outcome o = rewrite_text(input, target_name, std::move(overrides));
    if (!o.error.empty()) return o.error;
    SourceManager sm;
    Diagnostics diag(sm);
    TermId want = build_expression(*o.material, expected, sm, diag, "<expected>");
    if (want == kNoTerm) return "expected text does not build: " + diag.format_all();
    std::string why;
    if (!terms_close(*o.material, o.material->root, want, 2e-3f, &why)) return "output differs: " + why;
    return {};
}

}  // namespace cl::rw::test

// One rule behaviour per line: input closure expression, target, expected output.
#define CHECK_REWRITES(input, target_name, expected) \
    CHECK(::cl::rw::test::check_rewrites(input, target_name, expected) == "")
#define CHECK_REWRITES_OPT(input, target_name, expected, ...) \
    CHECK(::cl::rw::test::check_rewrites(input, target_name, expected, {__VA_ARGS__}) == "")

namespace cl::rw::test {

// Checks the normal form reached and some of its fields (expected as expressions).
inline std::string check_fields(const std::string& input, const std::string& target_name, const std::string& state,
                                const std::vector<std::pair<std::string, std::string>>& fields) {
    Outcome o = rewrite_text(input, target_name);
    if (!o.error.empty()) return o.error;
    if (o.form.name != state) return "reached " + o.form.name + ", expected " + state;
    for (auto& [name, text] : fields) {
        TermId got = kNoTerm;
        for (const FormField& f : o.form.fields)
            if (f.name == name) got = f.term;
        if (got == kNoTerm) return "no field " + name;
        SourceManager sm;
        Diagnostics diag(sm);
        TermId want = build_expression(*o.material, text, sm, diag, "<expected>");
        if (want == kNoTerm) return "expected text does not build: " + diag.format_all();
        // Compare as the field's type (an expected `0.5` for a color field).
        want = o.material->convert(want, o.material->term(got).type);
        std::string why;
        if (!terms_close(*o.material, got, want, 2e-3f, &why)) return "field " + name + ": " + why;
    }
    return {};
}

// The glossy_diffuse normal form as text: a generalised Schlick GGX over `base`.
inline std::string gd(const std::string& f0, const std::string& f90, const std::string& alpha,
                      const std::string& base = "") {
    std::string top = fmt::format(
        "generalized_schlick_bsdf(N, vector(0), color(1), color(0), {0}, {0}, color({1}), color({2}), 5, \"ggx\")", alpha,
        f0, f90);
    return base.empty() ? top : "layer(" + top + ", " + base + ")";
}

}  // namespace cl::rw::test

#define CHECK_FIELDS(input, target_name, state, ...) \
    CHECK(::cl::rw::test::check_fields(input, target_name, state, {__VA_ARGS__}) == "")
