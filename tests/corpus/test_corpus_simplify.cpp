// Issue 7 on the real-world corpus: every shader parses and simplifies to every target
// (the one appleseed shader whose header is missing fails with a clear error), and the
// closure trees that MaterialX emits come out minimal.
#include <catch2/catch.hpp>
#include <string>

#include "corpus_sweep.h"
#include "frontend/frontend.h"

using namespace cl;

namespace {

const char* const kMissingHeaderShader = "appleseed/shaders/as_metal.osl";

const std::vector<corpus::Outcome>& sweep() {
    static const std::vector<corpus::Outcome> all = [] {
        std::vector<corpus::Outcome> v;
        for (const auto& f : corpus::corpus_shaders()) v.push_back(corpus::sweep_one(f));
        return v;
    }();
    return all;
}

const corpus::Outcome& outcome(const std::string& rel) {
    for (const corpus::Outcome& o : sweep())
        if (o.rel == rel) return o;
    FAIL("not in the corpus: " << rel);
    throw;
}

// The names of the lobes of a canonical closure tree, sorted.
std::vector<std::string> lobe_names(const Material& m, TermId c) {
    std::vector<std::string> names;
    std::vector<TermId> todo{c};
    while (!todo.empty()) {
        TermId t = todo.back();
        todo.pop_back();
        const Term& x = m.term(t);
        if (x.op == Op::Closure) names.push_back(m.closure_decl(static_cast<uint32_t>(x.ival)).name);
        if (x.op == Op::Scale) todo.push_back(m.kid(t, 1));
        if (x.op == Op::Sum || x.op == Op::Layer)
            for (TermId k : m.kids(t)) todo.push_back(k);
    }
    std::sort(names.begin(), names.end());
    return names;
}

}  // namespace

TEST_CASE("every corpus shader parses and simplifies to every target, except the missing header", "[corpus]") {
    for (const corpus::Outcome& o : sweep()) {
        INFO(o.rel << "\n" << o.errors);
        if (o.rel == kMissingHeaderShader) {
            CHECK_FALSE(o.parsed);
            CHECK(o.errors.find("as_metal.osl:") != std::string::npos);
            CHECK(o.errors.find("error: cannot find include file 'appleseed/math/as_math_helpers.h'") !=
                  std::string::npos);
            continue;
        }
        CHECK(o.parsed);
        for (const auto& [target, why] : o.failed) FAIL_CHECK(target << ": " << why);
    }
}

TEST_CASE("parse and simplify success rate per corpus folder", "[corpus]") {
    auto r = corpus::rates(sweep());
    REQUIRE(r.size() == 4);
    for (const char* folder : {"osl", "materialx", "cycles"}) {
        INFO(folder);
        CHECK(r[folder].shaders > 0);
        CHECK(r[folder].parsed == r[folder].shaders);
        CHECK(r[folder].simplified == r[folder].shaders);
    }
    CHECK(r["materialx"].shaders == 60);
    CHECK(r["appleseed"].shaders == 5);
    CHECK(r["appleseed"].parsed == 4);
    CHECK(r["appleseed"].simplified == 4);
}

TEST_CASE("every MaterialX shader loses lobes to canonicalisation, never gains", "[corpus][materialx]") {
    for (const corpus::Outcome& o : sweep()) {
        if (o.folder != "materialx") continue;
        INFO(o.rel);
        REQUIRE(o.parsed);
        CHECK(o.lobes_written >= 1);
        CHECK(o.lobes_canonical <= o.lobes_written);
        for (const auto& [target, n] : o.lobes_after) {
            INFO(target);
            CHECK(n >= 1);
        }
    }
}

TEST_CASE("standard_surface with only base_color and specular_roughness is diffuse plus GGX", "[corpus][materialx]") {
    const corpus::Outcome& o = outcome("materialx/osl/standard_surface_plastic.osl");
    REQUIRE(o.parsed);
    // MaterialX writes every lobe of the uber-shader, almost all with zero weight.
    CHECK(o.lobes_written >= 10);
    CHECK(o.lobes_canonical == 2);

    SourceManager sm;
    Diagnostics diag(sm);
    auto m = load_shader_file((corpus::corpus_dir() / o.rel).string(), sm, diag);
    REQUIRE(m);
    CHECK(lobe_names(*m, m->root) == std::vector<std::string>{"dielectric_bsdf", "oren_nayar_diffuse_bsdf"});
    // The specular lobe is the GGX dielectric, layered over the diffuse base.
    TermId layer = m->split_scale(m->root).second;
    REQUIRE(m->term(layer).op == Op::Layer);
    TermId top = m->split_scale(m->kid(layer, 0)).second;
    TermId base = m->split_scale(m->kid(layer, 1)).second;
    REQUIRE(m->term(top).op == Op::Closure);
    REQUIRE(m->term(base).op == Op::Closure);
    const ClosureDecl& spec = m->closure_decl(static_cast<uint32_t>(m->term(top).ival));
    CHECK(spec.name == "dielectric_bsdf");
    CHECK(m->closure_decl(static_cast<uint32_t>(m->term(base).ival)).name == "oren_nayar_diffuse_bsdf");
    int distribution = spec.param_index("distribution");
    REQUIRE(distribution >= 0);
    CHECK(m->const_str(m->kid(top, static_cast<size_t>(distribution))) == "ggx");

    CHECK(o.lobes_after.at("diffuse") == 1);
    CHECK(o.lobes_after.at("glossy_diffuse") == 2);
}

TEST_CASE("MaterialX wrappers come out minimal", "[corpus][materialx]") {
    struct Case {
        const char* expr;
        const char* lobes;  // the canonical lobes, sorted, comma-separated
    };
    const Case cases[] = {
        // a null closure in a sum
        {"0 + oren_nayar_diffuse_bsdf(N, color(0.8), 0)", "oren_nayar_diffuse_bsdf"},
        // mix with a constant 0 or 1
        {"mix(oren_nayar_diffuse_bsdf(N, color(0.8), 0), uniform_edf(color(1)), 0)", "oren_nayar_diffuse_bsdf"},
        {"mix(oren_nayar_diffuse_bsdf(N, color(0.8), 0), uniform_edf(color(1)), 1)", "uniform_edf"},
        // layer over a zero-weight top
        {"layer(0 * sheen_bsdf(N, color(1), 0.3), oren_nayar_diffuse_bsdf(N, color(0.8), 0))",
         "oren_nayar_diffuse_bsdf"},
        // an emission of zero emittance (MaterialX's emission = 0)
        {"oren_nayar_diffuse_bsdf(N, color(0.8), 0) + uniform_edf(color(0.5) * 0)", "oren_nayar_diffuse_bsdf"},
        // the opacity wrapper at opacity 1
        {"(oren_nayar_diffuse_bsdf(N, color(0.8), 0) + 0 * uniform_edf(color(1))) * 1.0 + transparent() * (1.0 - 1.0)",
         "oren_nayar_diffuse_bsdf"},
    };
    for (const Case& c : cases) {
        INFO(c.expr);
        SourceManager sm;
        Diagnostics diag(sm);
        auto m = load_expression(c.expr, sm, diag);
        INFO(diag.format_all());
        REQUIRE(m);
        std::string names;
        for (const std::string& n : lobe_names(*m, m->root)) names += (names.empty() ? "" : ",") + n;
        CHECK(names == c.lobes);
        CHECK(m->term(m->root).op != Op::Sum);
        for (const std::string& t : corpus::targets()) {
            INFO(t);
            const rw::RuleSet* rs = corpus::rule_set(t);
            REQUIRE(rs);
            rw::RewriteResult r = rw::rewrite(*m, *rs);
            CHECK(emit::count_lobes(r.material, r.material.root) <= 2);
        }
    }
}
