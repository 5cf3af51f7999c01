// Every extreme material of shaders/extremes (weights 0, 1e-30, 1e6; roughness 0 and
// 1; IOR 1; all-black; emission only; 100 nested layers; a 10,000-term sum; ...) goes
// through each simplification target, the baker and validation against the original
// in a small scene, and nothing non-finite comes out of any stage.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "bake/material_bake.h"
#include "frontend/frontend.h"
#include "pipeline_test_util.h"
#include "render/material_loader.h"
#include "render/validation.h"
#include "rewrite/lod_chain.h"

using namespace cl;
using cl::test::exr_finite;
namespace fs = std::filesystem;

namespace {

const char* kScene = CL_TEST_DATA "/pipeline/data/extremes_scene.json";

std::vector<fs::path> extreme_materials() {
    std::vector<fs::path> v;
    for (const auto& e : fs::directory_iterator(fs::path(CL_SHADERS_DIR) / "extremes"))
        if (e.path().extension() == ".osl") v.push_back(e.path());
    std::sort(v.begin(), v.end());
    return v;
}

// Every numeric constant reachable from the root is finite.
bool constants_finite(const Material& m) {
    if (m.root == kNoTerm) return true;
    std::vector<char> seen(m.size(), 0);
    std::vector<TermId> stack{m.root};
    while (!stack.empty()) {
        TermId t = stack.back();
        stack.pop_back();
        if (seen[t]) continue;
        seen[t] = 1;
        float v[3];
        if (m.const_value(t, v) && !(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]))) return false;
        for (TermId k : m.kids(t)) stack.push_back(k);
    }
    return true;
}

bool image_finite_nonnegative(const render::ImageRgb& im) {
    return std::all_of(im.data.begin(), im.data.end(), [](float x) { return std::isfinite(x) && x >= 0; });
}

struct RuleSets {
    SourceManager sm;
    Diagnostics diag{sm};
    rw::LodRuleSets sets;
    bool loaded = rw::load_lod_rule_sets(rw::default_lod_targets(), sm, diag, sets);
    const std::vector<std::unique_ptr<rw::RuleSet>>& owned = sets.owned;
};

}  // namespace

TEST_CASE("extreme materials: simplify, bake and validate stay finite", "[extremes]") {
    static RuleSets rules;
    REQUIRE(rules.loaded);
    // Baked textures must lie under the scene's folder (the texture roots), so the
    // scene (which names no file) is copied next to them.
    fs::path bake_dir = fs::temp_directory_path() / ("closure_lod_extremes_" + std::to_string(::getpid()));
    fs::create_directories(bake_dir);
    fs::copy_file(kScene, bake_dir / "scene.json", fs::copy_options::overwrite_existing);
    SourceManager sm;
    Diagnostics sdiag(sm);
    auto scene = render::load_scene((bake_dir / "scene.json").string(), render::load_material_with_frontend, sm, sdiag);
    REQUIRE(scene);

    std::vector<fs::path> files = extreme_materials();
    REQUIRE(files.size() >= 22);
    for (const fs::path& file : files) {
        DYNAMIC_SECTION(file.filename().string()) {
            Diagnostics diag(sm);
            std::unique_ptr<Material> original = load_shader_file(file.string(), sm, diag);
            INFO(diag.format_all());
            REQUIRE(original);
            CHECK(constants_finite(*original));
            for (size_t k = 0; k < rules.owned.size(); ++k) {
                const rw::RuleSet& rs = *rules.owned[k];
                INFO("target " << rs.target);
                rw::RewriteResult r = rw::rewrite(*original, rs, {});
                CHECK(!r.form.name.empty());
                CHECK(constants_finite(r.material));

                // Bake every computed closure argument of the level (planar: the test
                // has no mesh); the files must read back finite.
                Material level = r.material;
                bake::BakeOptions bo;
                bo.out_dir = bake_dir.string();
                bo.material_name = file.stem().string() + "_" + rs.target;
                bo.resolution = 8;
                bo.planar = true;
                bo.progress = false;
                bo.threads = 1;
                bake::BakeResult baked;
                REQUIRE_NOTHROW(baked = bake::bake_material(level, bo));
                for (const bake::BakedTexture& t : baked.summary.textures)
                    for (const std::string& f : t.files) CHECK(exr_finite(f));
                CHECK(constants_finite(level));

                // Validate the baked level against the original.
                render::RenderOptions ro;
                ro.spp = 4;
                ro.threads = 2;
                ro.progress = false;
                render::ValidationResult v = render::validate_materials(
                    *scene, std::make_unique<Material>(*original), std::make_unique<Material>(level), ro);
                CHECK(image_finite_nonnegative(v.original));
                CHECK(image_finite_nonnegative(v.simplified));
                CHECK(std::isfinite(v.error.of_means.relmse));
                CHECK(std::isfinite(v.error.relmse_bias));
            }
        }
    }
    fs::remove_all(bake_dir);
}
