#pragma once
// Helpers of the tests that check the rewriter's fast paths against the paths they
// replace, term for term: the reference rule sets, the sample of the corpus, and one
// comparison of two rule sets' rewrites over many inputs.
#include <catch2/catch.hpp>

#include <algorithm>
#include <bit>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include "frontend/frontend.h"
#include "rewrite/rewriter.h"
#include "rewrite/rule_compiler.h"
#include "rewrite/rule_parser.h"

namespace cl::rw::test {

// The targets whose rule sets ship in rules/.
inline constexpr const char* kShippedTargets[] = {"diffuse", "glossy_diffuse", "metallic_roughness"};

// A shipped rule set, loaded, optimised and checked.
inline std::unique_ptr<RuleSet> shipped_rule_set(const std::string& name, SourceManager& sm, Diagnostics& diag) {
    auto rs = load_rule_set(rules_path_for_target(name), sm, diag);
    REQUIRE(rs);
    return rs;
}

// A shipped rule set compiled as written: no folding, no sharing, no memo, no programs.
inline std::unique_ptr<RuleSet> reference_rule_set(const std::string& name, SourceManager& sm, Diagnostics& diag) {
    auto file = sm.load(rules_path_for_target(name));
    REQUIRE(file);
    ast::File f = parse_rule_file(sm, *file, diag);
    auto rs = std::make_unique<RuleSet>();
    rs->catalog = &Catalog::builtin();
    rs->path = sm.name(*file);
    REQUIRE(compile_rules(f, *rs, diag, false));
    return rs;
}

// Every term of both arenas, the roots, outputs and notes: identical, not just alike.
inline void require_same_arena(const Material& a, const Material& b, const std::string& what) {
    INFO(what);
    REQUIRE(a.size() == b.size());
    for (TermId id = 0; id < a.size(); ++id) {
        const Term &x = a.term(id), &y = b.term(id);
        bool same = x.op == y.op && x.type == y.type && x.ival == y.ival && x.nkids == y.nkids;
        for (int i = 0; i < 3; ++i) same = same && std::bit_cast<uint32_t>(x.f[i]) == std::bit_cast<uint32_t>(y.f[i]);
        for (size_t i = 0; same && i < x.nkids; ++i) same = a.kid(id, i) == b.kid(id, i);
        if (!same) FAIL_CHECK("term " << id << " differs");
        REQUIRE(same);
    }
    REQUIRE(a.root == b.root);
    REQUIRE(a.outputs.size() == b.outputs.size());
    for (size_t i = 0; i < a.outputs.size(); ++i) REQUIRE(a.outputs[i].value == b.outputs[i].value);
    REQUIRE(a.notes == b.notes);
}

// Hand-written materials, every 8th generated one, the extremes (but the 10000-lobe
// sums, which the corpus test covers) and every 4th shader of the shared corpus.
inline std::vector<std::string> sample_shaders() {
    namespace fs = std::filesystem;
    std::vector<std::string> out;
    auto add_dir = [&](const fs::path& dir, size_t every) {
        std::vector<std::string> files;
        std::error_code ec;
        for (auto& e : fs::recursive_directory_iterator(dir, ec))
            if (e.path().extension() == ".osl" && e.path().string().find("sum_10000") == std::string::npos)
                files.push_back(e.path().string());
        std::sort(files.begin(), files.end());
        for (size_t i = 0; i < files.size(); i += every) out.push_back(files[i]);
    };
    add_dir(fs::path(CL_SHADERS_DIR) / "materials", 1);
    add_dir(fs::path(CL_SHADERS_DIR) / "extremes", 1);
    add_dir(fs::path(CL_SHADERS_DIR) / "generated", 8);
    add_dir(fs::path(CL_SHARED_DIR) / "corpus" / "materialx", 4);
    add_dir(fs::path(CL_SHARED_DIR) / "corpus" / "osl", 4);
    return out;
}

// The materials to rewrite: those of the sample that have a closure (with `sample`),
// then one per expression (each must load).
inline std::vector<std::unique_ptr<Material>> load_inputs(bool sample, std::initializer_list<const char*> exprs,
                                                         SourceManager& sm, Diagnostics& diag) {
    std::vector<std::unique_ptr<Material>> inputs;
    if (sample) {
        for (const std::string& path : sample_shaders()) {
            SourceManager msm;
            Diagnostics mdiag(msm);
            auto m = load_shader_file(path, msm, mdiag);
            if (m && m->root != kNoTerm) inputs.push_back(std::move(m));
        }
        REQUIRE(inputs.size() > 100);
    }
    for (const char* e : exprs) {
        auto m = load_expression(e, sm, diag);
        INFO(e);
        REQUIRE(m);
        inputs.push_back(std::move(m));
    }
    return inputs;
}

// Rewrites every input with `a` and with `b`, under each of `options`, and requires
// the same arena, normal form, rule count and approximations. Alternating the rule
// sets between rewrites also exercises the evaluator's per-thread caches.
inline void require_same_rewrites(const std::vector<std::unique_ptr<Material>>& inputs, const RuleSet& a,
                                  const RuleSet& b, const std::vector<RewriteOptions>& options,
                                  const std::string& what) {
    for (const RewriteOptions& opt : options) {
        for (const auto& in : inputs) {
            RewriteResult x = rewrite(*in, a, opt);
            RewriteResult y = rewrite(*in, b, opt);
            require_same_arena(x.material, y.material, what + " " + in->source_path);
            REQUIRE(x.form.state == y.form.state);
            REQUIRE(x.rules_applied == y.rules_applied);
            REQUIRE(x.approximated == y.approximated);
        }
    }
}

// The default options and options with the given overrides.
inline std::vector<RewriteOptions> default_and(std::vector<std::pair<std::string, double>> overrides) {
    std::vector<RewriteOptions> opts(2);
    opts[1].overrides = std::move(overrides);
    return opts;
}

}  // namespace cl::rw::test
