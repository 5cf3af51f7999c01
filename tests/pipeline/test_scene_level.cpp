// `simplify --max-error E --scene S --bake DIR` through its library entry points
// (trade/scene_level.h): the level is chosen by measured error in the scene, then
// baked at the object's screen footprint on the scene's film, or at the resolution
// given; a bake that cannot be done throws before anything is written.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "emit/emit_osl.h"
#include "frontend/frontend.h"
#include "pipeline_test_util.h"
#include "trade/scene_level.h"

using namespace cl;
using namespace cl::trade;
namespace fs = std::filesystem;

namespace {

const char* kExampleScene = CL_SHADERS_DIR "/examples/scene.json";  // 256x256 film, sphere.obj

fs::path scratch(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("closure_lod_scene_level_" + std::to_string(::getpid())) / name;
    fs::remove_all(d);
    fs::create_directories(d.parent_path());
    return d;
}

// A plastic whose colour follows position noise: every level keeps a varying
// argument, so the chosen level has something to bake (from the mesh's P).
struct Measured {
    test::LodRules chain;
    SourceManager sm;
    Diagnostics diag{sm};
    fs::path shader = scratch("noisy_plastic.osl");
    SceneLevel level;
    Material chosen;  // a copy of the chosen level before any bake

    Measured() {
        std::ofstream(shader) << "surface noisy_plastic()\n{\n"
                                 "    color c = color(noise(\"perlin\", P * 4.0), 0.3, 0.2);\n"
                                 "    Ci = 0.8 * diffuse(N) * c + 0.2 * microfacet(\"ggx\", N, 0.3, 1.5, 0);\n}\n";
        REQUIRE(chain.loaded);
        std::unique_ptr<Material> m = load_shader_file(shader.string(), sm, diag);
        INFO(diag.format_all());
        REQUIRE(m);
        SceneLevelRequest req;
        req.measure.scene_path = kExampleScene;
        req.measure.width = req.measure.height = 24;
        req.measure.spp = 4;
        req.measure.reference_factor = 1;
        req.measure.threads = 2;
        req.measure.simplify_repeats = 1;
        req.measure.equal_time = false;
        req.max_error = 1e9;  // every level is within: the cheapest, diffuse, is chosen
        level = choose_scene_level(shader.string(), std::move(m), chain.rules.sets, req);
        INFO(level.trade.error);
        REQUIRE(level.trade.ok);
        REQUIRE(level.material);
        chosen = *level.material;
    }
};

Measured& measured() {
    static Measured m;
    return m;
}

// A fresh SceneLevel on the measured trade and an unbaked copy of the chosen level.
SceneLevel fresh_level() {
    SceneLevel l;
    l.trade = measured().level.trade;
    l.choice = measured().level.choice;
    l.material = std::make_unique<Material>(measured().chosen);
    return l;
}

}  // namespace

TEST_CASE("scene level: a large bound keeps the cheapest level, baked at the scene's footprint",
          "[trade][scene][bake][render]") {
    SceneLevel l = fresh_level();
    REQUIRE(l.trade.levels.size() == 4);
    CHECK(l.choice.chosen == 3);
    CHECK(l.trade.levels[l.choice.chosen].level == "diffuse");
    // The chosen level is the diffuse rewrite: no specular lobe is left.
    std::string before = emit_osl(*l.material);
    CHECK(before.find("diffuse(") != std::string::npos);
    CHECK(before.find("microfacet") == std::string::npos);
    // 0.964 of the half-width on each side: ~23 px on the 24-px measuring film, ~247 px
    // on the scene's 256-px film. The bake follows the scene's film.
    CHECK(l.trade.screen_pixels == Approx(0.964 * 24).margin(1));
    CHECK(l.trade.film_screen_pixels == Approx(0.964 * 256).margin(3));
    CHECK(fs::path(l.trade.mesh_path).filename() == "sphere.obj");

    fs::path dir = scratch("bake_footprint");
    bake::BakeOptions o;
    o.out_dir = dir.string();
    o.material_name = "noisy_plastic";
    o.threads = 2;
    o.progress = false;
    bake_scene_level(l, o);
    REQUIRE(l.bake);
    CHECK(l.bake->resolution == 256);  // the smallest power of two covering ~247 px
    REQUIRE(l.bake->textures.size() >= 1);
    for (const bake::BakedTexture& t : l.bake->textures) {
        CHECK(t.width == 256);
        CHECK(t.variation == "position");  // P read from the scene's mesh, not the plane
        REQUIRE(t.files.size() == 1);
        CHECK(fs::exists(t.files[0]));
        CHECK(test::exr_finite(t.files[0]));
        CHECK(l.bake->nonfinite == 0);
    }
    // The material now reads the files it wrote.
    std::string after = emit_osl(*l.material);
    CHECK(after.find("texture(") != std::string::npos);
    CHECK(after.find(l.bake->textures[0].path) != std::string::npos);
}

TEST_CASE("scene level: a given resolution wins over the footprint", "[trade][scene][bake][render]") {
    SceneLevel l = fresh_level();
    fs::path dir = scratch("bake_res");
    bake::BakeOptions o;
    o.out_dir = dir.string();
    o.resolution = 48;
    o.threads = 2;
    o.progress = false;
    bake_scene_level(l, o);
    REQUIRE(l.bake);
    CHECK(l.bake->resolution == 48);
    REQUIRE_FALSE(l.bake->textures.empty());
    CHECK(l.bake->textures[0].width == 48);
    CHECK(test::exr_finite(l.bake->textures[0].files.at(0)));
}

TEST_CASE("scene level: a bake that cannot be done throws and writes nothing", "[trade][scene][bake][render]") {
    SECTION("over the resolution cap") {
        SceneLevel l = fresh_level();
        fs::path dir = scratch("bake_cap");
        bake::BakeOptions o;
        o.out_dir = dir.string();
        o.resolution = 16384;
        o.max_resolution = 8192;
        o.progress = false;
        CHECK_THROWS_AS(bake_scene_level(l, o), bake::BakeError);
        CHECK_FALSE(l.bake);
        CHECK_FALSE(fs::exists(dir));
    }
    SECTION("an unreadable mesh") {
        SceneLevel l = fresh_level();
        fs::path dir = scratch("bake_mesh");
        bake::BakeOptions o;
        o.out_dir = dir.string();
        o.mesh_path = (dir.parent_path() / "no_such_mesh.obj").string();
        o.progress = false;
        CHECK_THROWS_AS(bake_scene_level(l, o), bake::BakeError);
        CHECK_FALSE(l.bake);
        CHECK_FALSE(fs::exists(dir));
    }
}

TEST_CASE("scene bake defaults: what the scene decides and what the caller fixed", "[trade][scene]") {
    MaterialTrade t;
    t.film_screen_pixels = 247;
    t.mesh_path = "obj/sphere.obj";
    bake::BakeOptions o;
    apply_scene_bake_defaults(t, o);
    CHECK(o.screen_size == 247);
    CHECK(o.mesh_path == "obj/sphere.obj");
    CHECK_FALSE(o.planar);

    bake::BakeOptions res;
    res.resolution = 64;
    apply_scene_bake_defaults(t, res);
    CHECK(res.screen_size == 0);
    CHECK(res.resolution == 64);

    bake::BakeOptions density;  // texel density needs a mesh: the scene's
    density.texel_density = 40;
    apply_scene_bake_defaults(t, density);
    CHECK(density.screen_size == 0);
    CHECK(density.mesh_path == "obj/sphere.obj");

    bake::BakeOptions planar;
    planar.planar = true;
    apply_scene_bake_defaults(t, planar);
    CHECK(planar.mesh_path.empty());

    MaterialTrade shape;  // a sphere shape: no mesh, and nothing of it on screen
    bake::BakeOptions p;
    apply_scene_bake_defaults(shape, p);
    CHECK(p.planar);
    CHECK(p.mesh_path.empty());
    CHECK(p.screen_size == 1);
}
