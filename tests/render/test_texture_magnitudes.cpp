// The texel shortcut's "bounded" property (plan_textures.h) comes from the texture
// cache's per-file magnitudes (TextureCache::level0_magnitudes): the largest |texel|
// of each plane, NaN for a plane with a NaN, scanned once per file however many plans
// read it.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <limits>
#include <vector>

#include <fmt/format.h>

#include "eval/texture.h"
#include "scene_util.h"

using namespace cl::render;

namespace {

// A 4 x 4 RGB file in the test folder: 0.5 everywhere but for the given texels.
std::string write_texture(const std::string& name, float r_peak, float g_peak, float b_odd) {
    constexpr int kW = 4, kH = 4;
    std::vector<float> texels(kW * kH * 3, 0.5f);
    texels[3 * 5 + 0] = r_peak;   // texel (1, 1), red
    texels[3 * 14 + 1] = g_peak;  // texel (2, 3), green
    texels[3 * 7 + 2] = b_odd;    // texel (3, 1), blue
    return cl::test::write_rgb_exr(name, kW, kH, texels);
}

// Two spheres whose materials read `file` (a name in the test folder) with different
// wrap modes and closures: two plans on one texture.
std::string two_plans(const std::string& file) {
    return fmt::format(R"json({{
  "root": "{}",
  "camera": {{"eye": [0, 0, 4], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_x": 30}},
  "film": {{"width": 8, "height": 8, "spp": 1}},
  "environment": {{"type": "constant", "radiance": [1, 1, 1]}},
  "objects": [
    {{"sphere": {{"center": [0, 0, 0], "radius": 1, "segments": 8, "rings": 4}},
      "material": {{"expression": "texture(\"{}\", u, v, \"wrap\", \"periodic\") * diffuse(N)"}}}},
    {{"sphere": {{"center": [3, 0, 0], "radius": 1, "segments": 8, "rings": 4}},
      "material": {{"expression": "texture(\"{}\", u, v, \"wrap\", \"clamp\") * translucent(N)"}}}}]
}})json",
                       (std::filesystem::temp_directory_path() / "cl_test_render").string(), file, file);
}

}  // namespace

TEST_CASE("texture magnitudes: the largest |texel| per plane, NaN for a NaN plane", "[plan][texture]") {
    cl::eval::TextureCache cache;
    const std::string file = write_texture("magnitudes_4x4.exr", -7.25f, std::numeric_limits<float>::infinity(),
                                           std::numeric_limits<float>::quiet_NaN());
    const int id = cache.open(file);
    REQUIRE(cache.info(id).found);
    CHECK(cache.magnitude_scans() == 0);
    const std::array<float, 4> m = cache.level0_magnitudes(id);
    CHECK(m[0] == 7.25f);  // |-7.25|: the magnitude, not the maximum
    CHECK(m[1] == std::numeric_limits<float>::infinity());
    CHECK(std::isnan(m[2]));  // a NaN is not skipped by the running maximum
    CHECK(m[3] == 0.0f);      // no fourth plane
    CHECK(cache.magnitude_scans() == 1);
    // Asked again: the stored result, no second scan.
    const std::array<float, 4> again = cache.level0_magnitudes(id);
    CHECK(again[0] == 7.25f);
    CHECK(cache.magnitude_scans() == 1);
    // A missing file: zeros, no scan.
    const int missing = cache.open(file + ".none.exr");
    CHECK(cache.level0_magnitudes(missing) == std::array<float, 4>{0, 0, 0, 0});
    CHECK(cache.magnitude_scans() == 1);
}

TEST_CASE("plans sharing a texture scan its texels once", "[plan][texture]") {
    const std::string name = "shared_bounded_4x4.exr";
    write_texture(name, 3.0f, 0.25f, 1e20f);  // bounded: every texel finite, |x| <= 1e30
    cl::eval::TextureCache& cache = cl::eval::TextureCache::process();
    const size_t before = cache.magnitude_scans();
    auto l = cl::test::load_world(cl::test::write_scene("shared_texture.json", two_plans(name)));
    INFO(l->diag.format_all());
    REQUIRE(l->world);
    const World& w = *l->world;
    REQUIRE(w.plan(0).reads_texels());
    REQUIRE(w.plan(1).reads_texels());
    CHECK(cache.magnitude_scans() == before + 1);  // two plans, one scan
    // A second world on the same file: the cache still holds its magnitudes.
    auto l2 = cl::test::load_world(cl::test::write_scene("shared_texture_2.json", two_plans(name)));
    REQUIRE(l2->world);
    CHECK(l2->world->plan(0).reads_texels());
    CHECK(cache.magnitude_scans() == before + 1);
    // Both plans read the texels (bounded: the stores skip the scrub): at texel
    // (1, 1)'s centre, red 3 and green 0.5; at (3, 1)'s, blue 1e20.
    ShadingPoint sp;
    sp.u = 1.5f / 4, sp.v = 1.5f / 4;
    sp.N = sp.Ng = Vec3(0, 0, 1);
    sp.I = Vec3(0, 0, -1);
    ShadeScratch scratch;
    Bsdf a, b;
    w.plan(0).shade(sp, scratch, a);
    w.plan(1).shade(sp, scratch, b);
    REQUIRE(a.size() == 1);
    REQUIRE(b.size() == 1);
    CHECK(a.weight(0).x == 3.0f);
    CHECK(a.weight(0).y == 0.5f);
    CHECK(b.weight(0).x == 3.0f);
    sp.u = 3.5f / 4;
    w.plan(1).shade(sp, scratch, b);
    REQUIRE(b.size() == 1);
    CHECK(b.weight(0).z == 1e20f);
}
