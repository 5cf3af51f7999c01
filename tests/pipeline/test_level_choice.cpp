// Choosing the LOD level a scene requires (trade/level_choice.h) and the cost columns
// of the trade (bake time, texture memory, screen footprint): on made-up measurements,
// where the answer is known, and on real renders of materials whose levels differ.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "frontend/frontend.h"
#include "render/material_loader.h"
#include "rewrite/lod_chain.h"
#include "trade/level_choice.h"
#include "trade/scene_footprint.h"

using namespace cl;
using namespace cl::trade;
namespace fs = std::filesystem;

namespace {

const char* kExampleScene = CL_SHADERS_DIR "/examples/scene.json";

MaterialTrade made_up(std::vector<std::tuple<const char*, double, double, double>> levels) {
    MaterialTrade t;
    t.ok = true;
    for (auto [name, bias, flip, ns] : levels) {
        LevelMeasure l;
        l.level = name;
        l.relmse_bias = bias;
        l.flip_mean = flip;
        l.ns_per_sample = ns;
        t.levels.push_back(l);
    }
    return t;
}

fs::path write_shader(const std::string& name, const std::string& body) {
    fs::path d = fs::temp_directory_path() / ("closure_lod_choice_" + std::to_string(::getpid()));
    fs::create_directories(d);
    fs::path p = d / (name + ".osl");
    std::ofstream(p) << "surface " << name << "()\n{\n" << body << "\n}\n";
    return p;
}

struct Chain {
    SourceManager sm;
    Diagnostics diag{sm};
    rw::LodRuleSets rules;
    const std::vector<const rw::RuleSet*>& sets = rules.sets;
    bool loaded = rw::load_lod_rule_sets(rw::default_lod_targets(), sm, diag, rules);
};

TradeOptions small_options() {
    TradeOptions o;
    o.scene_path = kExampleScene;
    o.width = o.height = 24;
    o.spp = 8;
    o.threads = 2;
    o.simplify_repeats = 3;
    o.equal_time = false;
    return o;
}

}  // namespace

TEST_CASE("choose_level keeps the cheapest level within the bound", "[trade][choice]") {
    MaterialTrade t = made_up({{"original", 0.0, 0.05, 100},
                               {"metallic_roughness", 0.01, 0.08, 60},
                               {"glossy_diffuse", 0.05, 0.12, 80},
                               {"diffuse", 0.4, 0.45, 50}});
    SECTION("chain order, relMSE bias") {
        CHECK(choose_level(t, 1.0, ErrorMetric::RelmseBias, CostOrder::Chain).chosen == 3);
        CHECK(choose_level(t, 0.1, ErrorMetric::RelmseBias, CostOrder::Chain).chosen == 2);
        CHECK(choose_level(t, 0.02, ErrorMetric::RelmseBias, CostOrder::Chain).chosen == 1);
        LevelChoice none = choose_level(t, 0.001, ErrorMetric::RelmseBias, CostOrder::Chain);
        CHECK(none.chosen == 0);
        CHECK(none.verdicts[0].within);  // the original is the reference: always admissible
        CHECK_FALSE(none.verdicts[1].within);
        CHECK(none.reason.find("original is kept") != std::string::npos);
    }
    SECTION("FLIP picks by its own values") {
        CHECK(choose_level(t, 0.1, ErrorMetric::Flip, CostOrder::Chain).chosen == 1);
        CHECK(choose_level(t, 0.2, ErrorMetric::Flip, CostOrder::Chain).chosen == 2);
    }
    SECTION("shading order uses measured ns per sample") {
        // glossy_diffuse is within 0.1 but measured slower than metallic_roughness.
        LevelChoice c = choose_level(t, 0.1, ErrorMetric::RelmseBias, CostOrder::Shading);
        CHECK(c.chosen == 1);
        CHECK(c.verdicts[2].within);
        std::string table = format_choice(t, c);
        CHECK(table.find("CHOSEN") != std::string::npos);
        CHECK(table.find("metallic_roughness is the cheapest level") != std::string::npos);
    }
}

TEST_CASE("screen footprint of the example sphere", "[trade][footprint]") {
    SourceManager sm;
    Diagnostics diag(sm);
    auto scene = render::load_scene(kExampleScene, render::load_material_with_frontend, sm, diag);
    REQUIRE(scene);
    // Radius 1 at distance 4 under a 30 degree field: tan(asin(1/4)) / tan(15 deg) =
    // 0.964 of the film's half-width on each side.
    CHECK(screen_pixels(*scene, 0, 256, 256) == Approx(0.964 * 256).margin(3));
    CHECK(screen_pixels(*scene, 0, 24, 24) == Approx(0.964 * 24).margin(1));
    CHECK(screen_pixels(*scene, 7, 24, 24) == 0);  // no such object
    CHECK(fs::path(object_mesh_path(*scene, 0)).filename() == "sphere.obj");
}

TEST_CASE("measured: a gold conductor keeps a rich level for a small bound, diffuse for a large one",
          "[trade][choice][render]") {
    static Chain chain;
    REQUIRE(chain.loaded);
    fs::path gold = write_shader("gold_smooth",
                                 "    vector U = normalize(dPdu);\n"
                                 "    Ci = conductor_bsdf(N, U, 0.05, 0.05, color(0.18, 0.42, 1.37), "
                                 "color(3.42, 2.35, 1.77), \"ggx\");");
    MaterialTrade t = measure_material(gold.string(), chain.sets, small_options());
    INFO(t.error);
    REQUIRE(t.ok);
    REQUIRE(t.levels.size() == 4);
    CHECK(t.levels[0].level == "original");
    CHECK(t.levels[3].level == "diffuse");
    // The tracer counts the lobes it evaluates: one lobe here, met by most camera
    // samples (the sphere fills most of the film), evaluated for the light sample and
    // for the BSDF sample at each vertex, so between 0.5 and 2 x max depth per sample.
    for (const LevelMeasure& l : t.levels) {
        INFO(l.level);
        CHECK(l.lobes == 1);
        CHECK(l.lobe_evals_per_sample > 0.5);
        CHECK(l.lobe_evals_per_sample < 2 * 64);
        CHECK(l.ns_per_lobe_eval > 0);
        CHECK(l.ns_per_lobe_eval * l.lobe_evals_per_sample == Approx(l.ns_per_sample).epsilon(1e-6));
    }
    // A mirror-like metal as a diffuse surface is far off; as metallic_roughness it is close.
    CHECK(t.levels[3].relmse_bias > 0.05);
    CHECK(t.levels[3].bias_significant);
    CHECK(t.levels[1].relmse_bias < 0.25 * t.levels[3].relmse_bias);
    CHECK(t.levels[3].flip_mean > t.levels[1].flip_mean);

    double large = 2 * t.levels[3].relmse_bias;
    LevelChoice big = choose_level(t, large, ErrorMetric::RelmseBias, CostOrder::Chain);
    CHECK(t.levels[big.chosen].level == "diffuse");
    // Below every simplified level's HDR-FLIP (which never reaches 0: it includes
    // the noise floor) only the original qualifies. (At 24x24 and 8 spp the relMSE
    // bias of metallic_roughness and glossy_diffuse is within noise, estimated 0.)
    double least = std::min({t.levels[1].flip_mean, t.levels[2].flip_mean, t.levels[3].flip_mean});
    REQUIRE(least > 0);
    LevelChoice small = choose_level(t, 0.5 * least, ErrorMetric::Flip, CostOrder::Chain);
    CHECK(t.levels[small.chosen].level == "original");
    LevelChoice small_flip = choose_level(t, t.levels[1].flip_mean, ErrorMetric::Flip, CostOrder::Chain);
    CHECK(small_flip.chosen != 3);
    // The tangent normalize(dPdu) varies over the sphere: baked, one colour texture
    // at the power of two covering the 23 pixels.
    CHECK(t.levels[0].bake.status == "baked");
    CHECK(t.levels[0].bake.resolution == 32);
    CHECK(t.screen_pixels == Approx(0.964 * 24).margin(1));
}

TEST_CASE("bake cost: constant arguments fold and cost nothing", "[trade][bake]") {
    SourceManager sm;
    Diagnostics diag(sm);
    std::unique_ptr<Material> m = load_expression("color(0.5, 0.4, 0.3) * diffuse(N) + 0.2 * microfacet(\"ggx\", N, 0.3, 1.5, 0)", sm, diag);
    REQUIRE(m);
    BakeCostOptions o;
    o.screen_pixels = 100;
    BakeCost c = measure_bake_cost(*m, o);
    CHECK(c.status == "constant");
    CHECK(c.texture_bytes == 0);
    CHECK(c.textures == 0);
    CHECK(c.seconds == 0);
}

TEST_CASE("measured: a procedural material is baked at the scene's screen size", "[trade][bake][render]") {
    static Chain chain;
    REQUIRE(chain.loaded);
    fs::path noisy = write_shader("noisy_plastic",
                                  "    color c = color(noise(\"perlin\", P * 4.0), 0.3, 0.2);\n"
                                  "    Ci = 0.8 * diffuse(N) * c + 0.2 * microfacet(\"ggx\", N, 0.3, 1.5, 0);");
    TradeOptions opt = small_options();
    opt.reference_factor = 1;
    MaterialTrade t = measure_material(noisy.string(), chain.sets, opt);
    INFO(t.error);
    REQUIRE(t.ok);
    const LevelMeasure& diffuse = t.levels.back();
    INFO(diffuse.bake.status);
    REQUIRE(diffuse.bake.status == "baked");
    // 23 pixels across -> the smallest power of two that covers them.
    CHECK(diffuse.bake.resolution == 32);
    CHECK(diffuse.bake.textures >= 1);
    CHECK(diffuse.bake.texture_bytes >= size_t(32 * 32 * 3 * 2));
    CHECK(diffuse.bake.texture_bytes % (32 * 32) == 0);
    CHECK(diffuse.bake.seconds > 0);
}
