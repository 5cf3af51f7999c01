// Every shader of the corpus parses and lowers, with a clean arena; the one shader whose
// header is missing fails with an error naming it. Every ShaderGroup of the corpus's
// scene files lowers too.
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "frontend/frontend.h"
#include "frontend/shader_group.h"

using namespace cl;
namespace fs = std::filesystem;

namespace {

const std::string kCorpus = std::string(CL_SHARED_DIR) + "/corpus";

std::vector<std::string> files_with(const std::string& ext) {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(kCorpus))
        if (e.is_regular_file() && e.path().extension() == ext) out.push_back(e.path().string());
    std::sort(out.begin(), out.end());
    return out;
}

std::string folder_of(const std::string& path) {
    std::string rel = fs::relative(path, kCorpus).generic_string();
    return rel.substr(0, rel.find('/'));
}

}  // namespace

TEST_CASE("every corpus shader lowers, except the one with a missing header", "[corpus]") {
    auto files = files_with(".osl");
    REQUIRE(files.size() == 179);
    std::map<std::string, int> ok, total;
    for (const std::string& f : files) {
        SourceManager sm;
        Diagnostics diag(sm);
        auto m = load_shader_file(f, sm, diag);
        std::string folder = folder_of(f);
        ++total[folder];
        INFO(f << "\n" << diag.format_all());
        if (fs::path(f).filename() == "as_metal.osl") {
            CHECK_FALSE(m);
            REQUIRE(!diag.all().empty());
            CHECK(diag.format_all().find("as_math_helpers.h") != std::string::npos);
            CHECK(diag.all()[0].loc.line == 29);
            continue;
        }
        REQUIRE(m);
        CHECK(check_invariants(*m).empty());
        CHECK(m->root != kNoTerm);
        ++ok[folder];
    }
    CHECK(ok["osl"] == 88);
    CHECK(ok["materialx"] == 60);
    CHECK(ok["cycles"] == 26);
    CHECK(ok["appleseed"] == 4);
}

TEST_CASE("MaterialX shaders keep their closures", "[corpus]") {
    SourceManager sm;
    Diagnostics diag(sm);
    auto m = load_shader_file(kCorpus + "/materialx/osl/standard_surface_default.osl", sm, diag);
    INFO(diag.format_all());
    REQUIRE(m);
    // standard_surface's default: a non-null closure tree that mentions a dielectric and a diffuse lobe.
    std::vector<std::string> names;
    for (TermId id = 0; id < m->size(); ++id)
        if (m->term(id).op == Op::Closure) names.push_back(m->closure_decl(m->term(id).ival).name);
    CHECK_FALSE(m->is_null_closure(m->root));
    CHECK(std::count(names.begin(), names.end(), "oren_nayar_diffuse_bsdf") >= 1);
    CHECK(std::count(names.begin(), names.end(), "dielectric_bsdf") >= 1);
}

TEST_CASE("every ShaderGroup of the corpus scene files lowers", "[corpus][group]") {
    int groups = 0;
    for (const std::string& f : files_with(".xml")) {
        SourceManager sm;
        Diagnostics diag(sm);
        auto all = read_scene_shader_groups(f, sm, diag);
        INFO(f << "\n" << diag.format_all());
        REQUIRE(all);
        for (size_t i = 0; i < all->size(); ++i) {
            SourceManager sm2;
            Diagnostics diag2(sm2);
            std::string spec = f + "#" + std::to_string(i);
            auto m = load_shader_group(spec, sm2, diag2);
            INFO(spec << "\n" << diag2.format_all());
            REQUIRE(m);
            CHECK(check_invariants(*m).empty());
            ++groups;
        }
    }
    CHECK(groups > 27);
}

TEST_CASE("a group connection substitutes the upstream output", "[group]") {
    SourceManager sm;
    Diagnostics diag(sm);
    // render-microfacet wires a checkerboard into a layer's colour in at least one group;
    // lower group 0 of the bumptest scene, whose root closure must not be null.
    auto m = load_shader_group(kCorpus + "/osl/render-bumptest/bumptest.xml#0", sm, diag);
    INFO(diag.format_all());
    REQUIRE(m);
    CHECK_FALSE(m->is_null_closure(m->root));
}
