#pragma once
// Helpers of the image tests: load a reference case's scene (tests/reference/<case>.json)
// and render it as independent passes, whole or as crops around its regions.
#include <cmath>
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

// A test-only region of the reference image where a one-pixel shift shows: the 16 x 8
// window (stride 4) whose horizontal neighbour differences are largest against the
// reference's own noise. The cases' regions sit inside uniform patches (quadrant
// interiors, flat ground), where a shifted image looks the same; this window crosses an
// edge instead. Its mean and standard error come from the reference image and its
// standard-error map.
inline render::ReferenceRegion edge_probe(const render::ReferenceCase& c) {
    constexpr int kW = 16, kH = 8, kStride = 4;
    const render::ImageRgb& im = c.image;
    const render::ImageRgb& se = c.stderr_image;
    double best = -1;
    render::ReferenceRegion r;
    r.name = "edge_probe";
    for (int y0 = 0; y0 + kH <= im.height; y0 += kStride)
        for (int x0 = 0; x0 + kW <= im.width; x0 += kStride) {
            double score = 0;
            for (int y = y0; y < y0 + kH; ++y)
                for (int x = x0; x + 1 < x0 + kW; ++x)
                    for (int ch = 0; ch < 3; ++ch) {
                        const double a = im.at(x, y)[ch], b = im.at(x + 1, y)[ch], d = b - a;
                        const double s1 = se.at(x, y)[ch], s2 = se.at(x + 1, y)[ch];
                        // A relative floor of 1 %: pixels that are noiseless in the
                        // reference (black, or seen directly) are not noiseless in ours.
                        const double floor = 0.01 * (std::abs(a) + std::abs(b)) / 2;
                        score += d * d / (s1 * s1 + s2 * s2 + floor * floor + 1e-12);
                    }
            if (score > best) {
                best = score;
                r.x0 = x0, r.y0 = y0, r.x1 = x0 + kW, r.y1 = y0 + kH;
            }
        }
    render::Rgb sum{0, 0, 0}, var{0, 0, 0};
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x)
            for (int ch = 0; ch < 3; ++ch) {
                sum[ch] += im.at(x, y)[ch];
                var[ch] += se.at(x, y)[ch] * se.at(x, y)[ch];
            }
    const float n = float(kW * kH);
    for (int ch = 0; ch < 3; ++ch) {
        r.ref_mean[ch] = sum[ch] / n;
        r.ref_se[ch] = std::sqrt(var[ch]) / n;
    }
    return r;
}

// `passes` moved one pixel to the left inside each crop: pixel (x, y) takes the value
// of (x + 1, y), and a crop's last column keeps its own. What a misregistered camera or
// a half-pixel error in the ray generation does to an image, for the test that the
// pixel chi2 notices it.
inline std::vector<render::ImageRgb> shifted_one_pixel(const std::vector<render::ImageRgb>& passes,
                                                       const std::vector<Rect>& crops) {
    std::vector<render::ImageRgb> out = passes;
    for (size_t k = 0; k < passes.size(); ++k)
        for (const Rect& r : crops)
            for (int y = r.y0; y < r.y1; ++y)
                for (int x = r.x0; x + 1 < r.x1; ++x) out[k].set(x, y, passes[k].at(x + 1, y));
    return out;
}

}  // namespace cl::test
