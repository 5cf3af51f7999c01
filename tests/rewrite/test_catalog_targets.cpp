// Every catalog closure alone (and an opaque one) simplifies to every target: the
// output is canonical, made of the closures the target realises with, has finite
// constant fields, prints as OSL that the front-end reads back, and rewriting the
// output again reaches the same normal form (the realisation is a fixed point).
#include <filesystem>
#include <fstream>

#include "emit/emit_osl.h"
#include "frontend/frontend.h"
#include "rewrite_check.h"

namespace {

using namespace cl;

// A term for a closure parameter of type t: arbitrary but plausible constants.
TermId sample_arg(Material& m, const ClosureParam& p) {
    if (p.array_len > 0) {
        std::vector<TermId> c(size_t(p.array_len), m.const_color(0.5f, 0.5f, 0.5f));
        return m.call(Fn::MakeArray, Type::Array, c);
    }
    switch (p.type) {
        case Type::Int: return m.const_int(p.has_default ? int(p.num_default) : 0);
        case Type::Float: return m.const_float(p.has_default ? float(p.num_default) : 0.3f);
        case Type::Color: return m.const_color(0.5f, 0.5f, 0.5f);
        case Type::Normal: return m.global(GlobalId::N);
        case Type::Vector: return m.const_triple(Type::Vector, 0, 0, 0);
        case Type::Point: return m.const_triple(Type::Point, 0, 0, 0);
        case Type::String: return m.const_string(p.has_default ? p.str_default : (p.name == "distribution" ? "ggx" : "x"));
        default: return m.const_float(0);
    }
}

TermId sample_closure(Material& m, const ClosureDecl& d) {
    std::vector<TermId> args;
    for (const ClosureParam& p : d.params) args.push_back(sample_arg(m, p));
    for (const ClosureParam& p : d.keywords) args.push_back(sample_arg(m, p));
    return m.closure(d.id, args);
}

// The closures each target's realisation may produce.
bool allowed(const std::string& target, const std::string& closure) {
    if (closure == "diffuse" || closure == "emission" || closure == "transparent") return true;
    if (target == "diffuse") return false;
    if (target == "glossy_diffuse") return closure == "generalized_schlick_bsdf";
    return closure == "generalized_schlick_bsdf" || closure == "dielectric_bsdf";
}

void check_output(const Material& m, const std::string& target) {
    CHECK(check_invariants(m).empty());
    // Walk the output closure.
    std::vector<TermId> stack{m.root};
    while (!stack.empty()) {
        TermId c = stack.back();
        stack.pop_back();
        const Term& t = m.term(c);
        if (t.op == Op::Closure) {
            INFO("closure " << m.closure_decl(uint32_t(t.ival)).name);
            CHECK(allowed(target, m.closure_decl(uint32_t(t.ival)).name));
        } else if (t.op == Op::Scale) {
            float w[3];
            if (m.const_value(m.kid(c, 0), w))
                for (float x : w) CHECK((std::isfinite(x) && x >= 0));
            stack.push_back(m.kid(c, 1));
        } else {
            for (TermId k : m.kids(c)) stack.push_back(k);
        }
    }
}

}  // namespace

TEST_CASE("every catalog closure alone simplifies to every target", "[rewrite][catalog]") {
    const Catalog& cat = Catalog::builtin();
    auto tmp = std::filesystem::temp_directory_path() / "closure_lod_rw_catalog.osl";
    for (const char* target : {"diffuse", "glossy_diffuse", "metallic_roughness"}) {
        const rw::RuleSet& rs = rw::test::target(target);
        const rw::RewriteOptions opt = rw::test::counting_options(target);
        for (const ClosureDecl& d : cat.all()) {
            if (!d.variant.empty() || d.kind == ClosureKind::Combinator) continue;
            INFO(target << " <- " << d.name);
            Material m;
            m.name = "catalog_closure_alone";
            m.kind = "surface";
            m.root = m.add(sample_closure(m, d), m.scale(m.const_color(0.2f, 0.2f, 0.2f), m.closure(0, std::vector<TermId>{m.global(GlobalId::N), m.const_string("")})));
            m.outputs.push_back({"Ci", m.root});
            rw::RewriteResult r = rw::rewrite(m, rs, opt);
            REQUIRE(r.form.state >= 0);
            check_output(r.material, target);
            for (const rw::FormField& f : r.form.fields) {
                float v[3];
                if (r.material.const_value(f.term, v))
                    for (float x : v) CHECK(std::isfinite(x));
            }
            // The output prints and re-parses, and is a fixed point of the target.
            std::string osl = emit_osl(r.material);
            { std::ofstream(tmp) << osl; }
            SourceManager sm;
            Diagnostics diag(sm);
            auto back = load_shader_file(tmp.string(), sm, diag);
            INFO(osl << diag.format_all());
            REQUIRE(back != nullptr);
            rw::RewriteResult again = rw::rewrite(*back, rs);
            CHECK(again.form.name == r.form.name);
        }
    }
    std::filesystem::remove(tmp);
}

TEST_CASE("colour-array ramps average their colours", "[rewrite][catalog]") {
    for (const char* target : {"diffuse", "glossy_diffuse", "metallic_roughness"}) {
        for (const char* closure : {"diffuse_ramp", "phong_ramp"}) {
            Material m;
            const ClosureDecl& d = *m.catalog().find(closure);
            std::vector<TermId> args;
            for (const ClosureParam& p : d.params) {
                if (p.array_len > 0) {
                    std::vector<TermId> c;
                    for (int i = 0; i < p.array_len; ++i) c.push_back(m.const_color(i % 2 ? 0.2f : 0.6f, 0.4f, 0.4f));
                    args.push_back(m.call(Fn::MakeArray, Type::Array, c));
                } else {
                    args.push_back(sample_arg(m, p));
                }
            }
            for (const ClosureParam& p : d.keywords) args.push_back(sample_arg(m, p));
            m.root = m.closure(d.id, args);
            rw::RewriteResult r = rw::rewrite(m, rw::test::target(target), rw::test::counting_options(target));
            INFO(target << " " << closure);
            // The mean colour (0.4, 0.4, 0.4) lands in the albedo, f0 or base colour.
            bool found = false;
            for (const rw::FormField& f : r.form.fields) {
                float v[3];
                if ((f.name == "albedo" || f.name == "f0" || f.name == "base_color") && r.material.const_value(f.term, v))
                    found = found || (std::abs(v[0] - 0.4f) < 1e-4f && std::abs(v[1] - 0.4f) < 1e-4f);
            }
            CHECK(found);
        }
    }
}

TEST_CASE("opaque closures take the documented fallback and are reported", "[rewrite][catalog]") {
    for (const char* target : {"diffuse", "glossy_diffuse", "metallic_roughness"}) {
        Material m;
        ClosureDecl decl;
        decl.name = "thinlayer";
        ClosureParam n;
        n.name = "N";
        n.type = Type::Normal;
        decl.params.push_back(n);
        uint32_t id = m.add_opaque_closure(decl);
        m.root = m.closure(id, std::vector<TermId>{m.global(GlobalId::N)});
        rw::RewriteResult r = rw::rewrite(m, rw::test::target(target), rw::test::counting_options(target));
        INFO(target);
        REQUIRE(r.approximated.size() == 1);
        CHECK(r.approximated[0] == "thinlayer");
        REQUIRE(!r.material.notes.empty());
        CHECK(r.material.notes.back().find("thinlayer") != std::string::npos);
        SourceManager sm;
        Diagnostics diag(sm);
        TermId want = rw::build_expression(r.material, "color(0.5) * diffuse(N)", sm, diag);
        CHECK(r.material.root == want);
    }
}

TEST_CASE("shared sub-terms are rewritten once and the input is left unchanged", "[rewrite]") {
    Material m;
    SourceManager sm;
    Diagnostics diag(sm);
    TermId shared = rw::build_expression(m, "0.5*diffuse(N) + 0.5*microfacet(\"ggx\", N, vector(0), 0.1, 0.1, 1.5, 0)", sm, diag);
    m.root = m.add(m.layer(shared, shared), m.scale(m.const_color(0.3f, 0.3f, 0.3f), shared));
    size_t before = m.size();
    std::vector<rw::TraceEvent> trace;
    rw::RewriteOptions opt;
    opt.trace = &trace;
    rw::RewriteResult r = rw::rewrite(m, rw::test::target("glossy_diffuse"), opt);
    CHECK(m.size() == before);
    size_t visits_of_shared = 0;
    for (const rw::TraceEvent& e : trace) visits_of_shared += e.node == shared;
    CHECK(visits_of_shared == 1);  // the two-lobe sum: one add step, rewritten once
    CHECK(r.form.name == "GlossyDiffuse");
    CHECK(check_invariants(r.material).empty());
}
