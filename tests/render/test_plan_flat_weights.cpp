// A flat plan (plan_flat.cpp) whose item weights vary per hit: walk_flat's shortcuts
// (a root weight tested for finiteness once, no emission added by an item without
// emission) must give what walk() gives: every weight channel clamped at 0, and the
// emission of the items that emit.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <vector>

#include <fmt/format.h>

#include "scene_util.h"

using namespace cl::render;

TEST_CASE("flat plans with texture weights: clamped weights and emission", "[plan][texture]") {
    constexpr int kW = 4, kH = 4;
    std::vector<float> texels(kW * kH * 3, 0.0f);  // black but for texel (1, 1)
    texels[3 * 5 + 0] = 3.0f;
    texels[3 * 5 + 1] = -2.0f;  // a negative weight channel: clamped to 0
    texels[3 * 5 + 2] = 0.25f;
    const std::filesystem::path dir =
        std::filesystem::path(cl::test::write_rgb_exr("flat_weights_4x4.exr", kW, kH, texels)).parent_path();
    const std::string tex = R"(texture(\"flat_weights_4x4.exr\", u, v, \"wrap\", \"clamp\"))";
    const std::string scene = fmt::format(R"json({{
  "root": "{}",
  "camera": {{"eye": [0, 0, 4], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_x": 30}},
  "film": {{"width": 8, "height": 8, "spp": 1}},
  "environment": {{"type": "constant", "radiance": [1, 1, 1]}},
  "objects": [
    {{"sphere": {{"center": [0, 0, 0], "radius": 1, "segments": 8, "rings": 4}},
      "material": {{"expression": "{} * emission() + {} * diffuse(N)"}}}},
    {{"sphere": {{"center": [3, 0, 0], "radius": 1, "segments": 8, "rings": 4}},
      "material": {{"expression": "{} * diffuse(N)"}}}}]
}})json",
                                          dir.string(), tex, tex, tex);
    auto l = cl::test::load_world(cl::test::write_scene("flat_weights.json", scene));
    INFO(l->diag.format_all());
    REQUIRE(l->world);
    const World& w = *l->world;
    REQUIRE(w.plan(0).reads_texels());
    REQUIRE(w.plan(0).may_emit());
    ShadingPoint sp;
    sp.u = 1.5f / kW, sp.v = 1.5f / kH;  // texel (1, 1)'s centre
    sp.N = sp.Ng = Vec3(0, 0, 1);
    sp.I = Vec3(0, 0, -1);
    ShadeScratch scratch;
    Bsdf b;
    w.plan(0).shade(sp, scratch, b);
    CHECK(b.emission.x == 3.0f);
    CHECK(b.emission.y == 0.0f);
    CHECK_FALSE(std::signbit(b.emission.y));  // +0, as walk() gives
    CHECK(b.emission.z == 0.25f);
    REQUIRE(b.size() == 1);
    CHECK(b.weight(0).x == 3.0f);
    CHECK(b.weight(0).y == 0.0f);
    CHECK(b.weight(0).z == 0.25f);
    // A plan without emission emits +0.
    Bsdf d;
    w.plan(1).shade(sp, scratch, d);
    CHECK(d.emission.x == 0.0f);
    CHECK_FALSE(std::signbit(d.emission.x));
    REQUIRE(d.size() == 1);
    CHECK(d.weight(0).x == 3.0f);
    // A black texel: no lobe and no emission.
    sp.u = 3.5f / kW;
    w.plan(0).shade(sp, scratch, b);
    CHECK(b.size() == 0);
    CHECK(b.emission.x == 0.0f);
}
