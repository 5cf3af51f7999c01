#pragma once
// Helpers of the image tests: load a reference case's scene (tests/reference/<case>.json)
// and render it as independent passes, whole or as crops around its regions.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "render/agreement.h"
#include "render/material_loader.h"
#include "render/renderer.h"

namespace cl::test {

inline std::string reference_dir() { return std::string(CL_SHARED_DIR) + "/reference"; }
inline std::string case_scene(const std::string& name) { return std::string(CL_TEST_DATA) + "/reference/" + name + ".json"; }

inline const std::vector<std::string>& reference_case_names() {
    static const std::vector<std::string> names = {
        "furnace_diffuse_0p5", "const_textured_sphere", "uv_quad_quadrants", "env_diffuse_color",
        "env_gold_ggx_0p05",   "env_gold_ggx_0p3",      "env_gold_ggx_0p7",  "env_gold_smooth",
        "env_mirror",          "env_glass_ggx_0p3",     "env_glass_smooth",  "env_direct_view",
        "area_diffuse_ground", "area_gold_ggx_0p3_ground"};
    return names;
}

struct LoadedScene {
    SourceManager sm;
    std::unique_ptr<Diagnostics> diag;
    std::optional<render::Scene> scene;
    std::unique_ptr<render::World> world;
    std::string errors;
};

inline std::unique_ptr<LoadedScene> load_case_scene(const std::string& path) {
    auto s = std::make_unique<LoadedScene>();
    s->diag = std::make_unique<Diagnostics>(s->sm);
    s->scene = render::load_scene(path, render::load_material_with_frontend, s->sm, *s->diag);
    s->errors = s->diag->format_all();
    if (s->scene) s->world = std::make_unique<render::World>(*s->scene, eval::CompileOptions{});
    return s;
}

// K passes of spp_total / K samples each (seeds 1..K). With `crops`, only those
// rectangles are rendered (the rest of each image stays 0).
struct Rect {
    int x0, y0, x1, y1;
};
inline std::vector<render::ImageRgb> render_passes(const render::World& world, int spp_total, int passes,
                                                   const std::vector<Rect>& crops = {}, int threads = 0) {
    std::vector<render::ImageRgb> out;
    for (int k = 0; k < passes; ++k) {
        render::RenderOptions opt;
        opt.spp = std::max(1, spp_total / passes);
        opt.seed = uint64_t(k + 1);
        opt.threads = threads;
        opt.progress = false;
        if (crops.empty()) {
            out.push_back(render::render(world, opt));
            continue;
        }
        render::ImageRgb acc;
        for (const Rect& r : crops) {
            opt.crop_x0 = r.x0;
            opt.crop_y0 = r.y0;
            opt.crop_x1 = r.x1;
            opt.crop_y1 = r.y1;
            render::ImageRgb img = render::render(world, opt);
            if (acc.width == 0) {
                acc = std::move(img);
                continue;
            }
            for (int y = r.y0; y < r.y1; ++y)
                for (int x = r.x0; x < r.x1; ++x) acc.set(x, y, img.at(x, y));
        }
        out.push_back(std::move(acc));
    }
    return out;
}

}  // namespace cl::test
