#pragma once
// Helpers of the scene-level render tests: write a scene file to a temporary folder,
// load it into a World, and hold the packet renderer to the ray-by-ray one.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "../test_image_files.h"
#include "frontend/frontend.h"
#include "render/closure_plan.h"
#include "render/material_loader.h"
#include "render/renderer.h"
#include "render/world.h"

namespace cl::test {

// A unit sphere seen from +Z, filling the centre of a 32 x 32 film (64 spp), under
// the given environment JSON.
inline std::string sphere_scene(const std::string& expr, const std::string& env, int max_depth = 64) {
    return fmt::format(R"({{
  "camera": {{"eye": [0, 0, 4], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_x": 30}},
  "film": {{"width": 32, "height": 32, "spp": 64}},
  "environment": {},
  "objects": [{{"sphere": {{"center": [0, 0, 0], "radius": 1, "segments": 64, "rings": 32}},
               "material": {{"expression": "{}"}}}}],
  "integrator": {{"max_depth": {}}}
}})",
                       env, expr, max_depth);
}

inline std::string write_scene(const std::string& name, const std::string& text) {
    auto dir = std::filesystem::temp_directory_path() / "cl_test_render";
    std::filesystem::create_directories(dir);
    auto p = dir / name;
    std::ofstream(p) << text;
    return p.string();
}

// A w x h float RGB EXR of `texels` (3 per texel, rows from the top) in the same folder
// as write_scene's files, so a scene there can name it relative to its root.
inline std::string write_rgb_exr(const std::string& name, int w, int h, const std::vector<float>& texels) {
    auto dir = std::filesystem::temp_directory_path() / "cl_test_render";
    std::filesystem::create_directories(dir);
    const std::string file = (dir / name).string();
    REQUIRE(texels.size() == size_t(w) * size_t(h) * 3);
    write_float_image(file, w, h, 3, texels.data());
    return file;
}

struct LoadedWorld {
    SourceManager sm;
    Diagnostics diag{sm};
    std::optional<render::Scene> scene;
    std::unique_ptr<render::World> world;
};

inline std::unique_ptr<LoadedWorld> load_world(const std::string& path) {
    auto l = std::make_unique<LoadedWorld>();
    l->scene = render::load_scene(path, render::load_material_with_frontend, l->sm, l->diag);
    if (l->scene) l->world = std::make_unique<render::World>(*l->scene, eval::CompileOptions{});
    return l;
}

// Renders `world` with `opt` twice: pixel blocks whose rays go to Embree as packets,
// then pixel by pixel and ray by ray. Both must give the same image bit for bit and
// trace the same rays. Returns the packet render's statistics.
inline render::RenderStats check_packets_match_rays(const render::World& world, render::RenderOptions opt) {
    opt.ray_by_ray = false;
    render::RenderStats packets, rays;
    render::ImageRgb a = render::render(world, opt, &packets);
    opt.ray_by_ray = true;
    render::ImageRgb b = render::render(world, opt, &rays);
    CHECK(a.data == b.data);
    CHECK(packets.rays == rays.rays);
    return packets;
}

// The set-up of the closure-plan unit tests: a shading point on a surface facing +z,
// seen head-on (tests set sp.I for another view), and the plans of inline closure
// expressions, each REQUIREd to compile (the diagnostics are shown when one does not).
struct PlanFixture {
    SourceManager sm;
    Diagnostics diag{sm};
    render::ShadingPoint sp = facing_plus_z();
    render::ShadeScratch scratch;
    render::Bsdf bsdf;
    std::vector<std::unique_ptr<Material>> materials;  // kept for the fixture's lifetime

    static render::ShadingPoint facing_plus_z() {
        render::ShadingPoint p;
        p.N = p.Ng = render::Vec3(0, 0, 1);
        p.I = render::Vec3(0, 0, -1);
        return p;
    }
    const Material& material(const std::string& expr) {
        auto m = load_expression(expr, sm, diag);
        INFO(expr << "\n" << diag.format_all());
        REQUIRE(m);
        materials.push_back(std::move(m));
        return *materials.back();
    }
    render::ClosurePlan plan(const std::string& expr) { return render::ClosurePlan(material(expr)); }
};

}  // namespace cl::test
