// Shadow rays pass through `transparent` closures (cutouts, opacity) with their weight,
// as in a production tracer; a path through one is no scattering vertex.
#include <catch2/catch.hpp>

#include "render/integrator.h"
#include "render/material_loader.h"
#include "render/renderer.h"
#include "scene_util.h"

using namespace cl;
using namespace cl::render;

namespace {

// A diffuse ground (y = 0), a 1x1 light facing down at y = 3 and, when `blocker` is not
// empty, a 2x2 quad of that material at y = 1.5 between them. The light's umbra under
// the blocker covers |x|, |z| <= 1.5. The camera stays below the blocker and never sees it.
std::string blocker_scene(const std::string& blocker, int max_depth, const std::string& second = "") {
    std::string objects = R"json({"quad": {"origin": [-5, 0, -5], "edge_u": [10, 0, 0], "edge_v": [0, 0, 10]},
                  "material": {"expression": "color(0.5) * diffuse(N)"}})json";
    auto quad_at = [](float y, const std::string& m) {
        return fmt::format(R"json(, {{"quad": {{"origin": [-1, {}, 1], "edge_u": [2, 0, 0], "edge_v": [0, 0, -2]}},
                  "material": {{"expression": "{}"}}}})json",
                           y, m);
    };
    if (!blocker.empty()) objects += quad_at(1.5f, blocker);
    if (!second.empty()) objects += quad_at(2.0f, second);
    std::string text = fmt::format(R"json({{
  "camera": {{"eye": [0, 0.8, 4], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_x": 30}},
  "film": {{"width": 32, "height": 32, "spp": 64}},
  "environment": {{"type": "none"}},
  "objects": [{}],
  "lights": [{{"quad": {{"origin": [-0.5, 3, 0.5], "edge_u": [1, 0, 0], "edge_v": [0, 0, -1]}},
              "material": {{"expression": "color(10) * emission()"}}}}],
  "integrator": {{"max_depth": {}}}
}})json",
                                   objects, max_depth);
    return cl::test::write_scene("transparent_shadow.json", text);
}

std::unique_ptr<cl::test::LoadedWorld> load(const std::string& path) { return cl::test::load_world(path); }

// Mean of the ground around the image centre (inside the umbra).
Rgb umbra_mean(const std::string& blocker, int max_depth, const std::string& second = "") {
    auto l = load(blocker_scene(blocker, max_depth, second));
    INFO(l->diag.format_all());
    REQUIRE(l->world);
    RenderOptions opt;
    opt.progress = false;
    opt.crop_x0 = 12;
    opt.crop_x1 = 20;
    opt.crop_y0 = 14;
    opt.crop_y1 = 18;
    ImageRgb img = render::render(*l->world, opt);
    Rgb s(0.0f);
    for (int y = 14; y < 18; ++y)
        for (int x = 12; x < 20; ++x) s += img.at(x, y);
    return s * (1.0f / 32.0f);
}

}  // namespace

TEST_CASE("shadow transmittance: opaque, transparent and stacked surfaces", "[integrator][transparent]") {
    Vec3 o(0.2f, 0.01f, -0.1f), up(0, 1, 0);
    TraceContext ctx;
    SECTION("nothing between") {
        auto l = load(blocker_scene("", 2));
        REQUIRE(l->world);
        CHECK_FALSE(l->world->has_pass_through());
        Rgb T = shadow_transmittance(*l->world, o, up, 2.9f, ctx);
        CHECK(T.x == 1.0f);
    }
    SECTION("an opaque blocker") {
        auto l = load(blocker_scene("color(0.5) * diffuse(N)", 2));
        REQUIRE(l->world);
        CHECK(shadow_transmittance(*l->world, o, up, 2.9f, ctx).x == 0.0f);
    }
    SECTION("two cutouts: the product of their transparent weights") {
        auto l = load(blocker_scene("color(0.5) * transparent()",
                                    2, "color(0.25, 0.5, 1) * transparent() + color(0.3) * diffuse(N)"));
        INFO(l->diag.format_all());
        REQUIRE(l->world);
        CHECK(l->world->has_pass_through());
        Rgb T = shadow_transmittance(*l->world, o, up, 2.9f, ctx);
        CHECK(T.x == Approx(0.125f));
        CHECK(T.y == Approx(0.25f));
        CHECK(T.z == Approx(0.5f));
        // Stopping short of the second cutout sees only the first.
        CHECK(shadow_transmittance(*l->world, o, up, 1.8f, ctx).z == Approx(0.5f));
        // A transparent surface is no vertex: opaque geometry behind it still blocks.
        auto opaque = load(blocker_scene("color(0.5) * transparent()", 2, "color(0.5) * diffuse(N)"));
        REQUIRE(opaque->world);
        CHECK(shadow_transmittance(*opaque->world, o, up, 2.9f, ctx).x == 0.0f);
    }
}

TEST_CASE("direct light reaches the ground through a cutout with its weight", "[integrator][transparent]") {
    // max_depth 2: direct lighting only, so the umbra holds exactly light x transmittance.
    Rgb open = umbra_mean("", 2);
    REQUIRE(open.x > 0.05f);
    // A fully transparent quad casts no shadow (both strategies of the MIS see through it).
    Rgb clear = umbra_mean("transparent()", 2);
    CHECK(clear.x == Approx(open.x).epsilon(0.02));
    // A 50% cutout halves the light; an opaque quad removes it.
    Rgb half = umbra_mean("color(0.5) * transparent()", 2);
    CHECK(half.x == Approx(0.5f * open.x).epsilon(0.02));
    Rgb tinted = umbra_mean("color(0.2, 0.5, 0.8) * transparent()", 2);
    CHECK(tinted.x == Approx(0.2f * open.x).epsilon(0.03));
    CHECK(tinted.z == Approx(0.8f * open.z).epsilon(0.02));
    CHECK(umbra_mean("color(0.5) * diffuse(N)", 2).x == 0.0f);
    // With indirect light the fully transparent quad still changes nothing.
    Rgb open_all = umbra_mean("", 64), clear_all = umbra_mean("transparent()", 64);
    CHECK(clear_all.x == Approx(open_all.x).epsilon(0.03));
}

TEST_CASE("area lights: packets of pixel blocks give the ray-by-ray image bit for bit", "[integrator][transparent]") {
    // An opaque blocker: shadow rays of finite length go to Embree as packets. A cutout:
    // shadow rays are traced at once, surface by surface.
    for (const char* blocker : {"color(0.5) * diffuse(N)", "color(0.5) * transparent() + color(0.3) * diffuse(N)"}) {
        INFO(blocker);
        auto l = load(blocker_scene(blocker, 64));
        REQUIRE(l->world);
        RenderOptions opt;
        opt.progress = false;
        opt.spp = 3;
        cl::test::check_packets_match_rays(*l->world, opt);
    }
}
