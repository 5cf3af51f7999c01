#include "trade/trade.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "emit/lobe_count.h"
#include "metrics/flip.h"
#include "metrics/image_error.h"
#include "render/material_loader.h"
#include "render/image.h"
#include "render/renderer.h"
#include "render/scene.h"
#include "render/world.h"
#include "rewrite/rewriter.h"
#include "trade/scene_footprint.h"

namespace cl::trade {

namespace {

size_t reachable_terms(const Material& m) {
    if (m.root == kNoTerm) return 0;
    std::vector<char> seen(m.size(), 0);
    std::vector<TermId> stack{m.root};
    size_t n = 0;
    while (!stack.empty()) {
        TermId t = stack.back();
        stack.pop_back();
        if (seen[t]) continue;
        seen[t] = 1;
        ++n;
        for (TermId k : m.kids(t)) stack.push_back(k);
    }
    return n;
}

struct Rendered {
    metrics::RgbImage a, b;  // two seeds
    double seconds = 0, ns_per_sample = 0;
    double ns_per_lobe_eval = 0, lobe_evals_per_sample = 0;
};

// Renders `seeds` independent images (seed_base, seed_base + 1, ...); a is the first.
Rendered render_seeds(render::Scene& scene, const Material& mat, const TradeOptions& opt, int spp, uint64_t seed_base,
                      int seeds = 2) {
    scene.objects[0].material = std::make_unique<Material>(mat);
    render::World world(scene, eval::CompileOptions{});
    Rendered r;
    double thread_seconds = 0;
    uint64_t samples = 0, lobe_evals = 0;
    for (int k = 0; k < seeds; ++k) {
        render::RenderOptions ro;
        ro.width = opt.width;
        ro.height = opt.height;
        ro.spp = spp;
        ro.threads = opt.threads;
        ro.seed = seed_base + k;
        ro.progress = false;
        render::RenderStats st;
        render::ImageRgb img = render::render(world, ro, &st);
        (k == 0 ? r.a : r.b) = render::to_metrics(img);
        r.seconds += st.seconds;
        thread_seconds += st.seconds * std::max(1, st.threads);
        samples += st.samples;
        lobe_evals += st.lobe_evals;
    }
    r.ns_per_sample = samples ? thread_seconds * 1e9 / double(samples) : 0;
    // Render time (tracing included) per lobe the BSDFs evaluated: what one more lobe
    // costs in this scene. The count itself says how much shading work a sample does.
    r.ns_per_lobe_eval = lobe_evals ? thread_seconds * 1e9 / double(lobe_evals) : 0;
    r.lobe_evals_per_sample = samples ? double(lobe_evals) / double(samples) : 0;
    return r;
}

double median_rewrite_us(const Material& original, const rw::RuleSet& rs, int repeats) {
    std::vector<double> us;
    for (int i = 0; i < std::max(1, repeats); ++i) {
        Material copy = original;  // rewrite_in_place grows the arena: start each run fresh
        auto t0 = std::chrono::steady_clock::now();
        rw::rewrite_in_place(copy, rs, {});
        us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
    std::nth_element(us.begin(), us.begin() + us.size() / 2, us.end());
    return us[us.size() / 2];
}

}  // namespace

MaterialTrade measure_material(const std::string& path, const std::vector<const rw::RuleSet*>& sets, const TradeOptions& opt) {
    MaterialTrade out;
    out.material = path;
    SourceManager sm;
    Diagnostics diag(sm);
    FrontendOptions fo;
    fo.include_dirs = default_include_dirs(path);
    std::unique_ptr<Material> original = load_shader_file(path, sm, diag, fo);
    if (!original || original->root == kNoTerm) {
        out.error = original ? path + ": error: the shader produces no closure" : diag.format_all();
        out.bad_input = true;
        return out;
    }
    auto scene = render::load_scene(opt.scene_path, render::load_material_with_frontend, sm, diag);
    if (!scene || scene->objects.empty()) {
        out.error = scene ? opt.scene_path + ": error: the scene has no object to put the material on" : diag.format_all();
        out.bad_input = true;
        return out;
    }
    BakeCostOptions bake_opt;
    bake_opt.screen_pixels = out.screen_pixels =
        screen_pixels(*scene, 0, opt.width ? opt.width : scene->film.width, opt.height ? opt.height : scene->film.height);
    out.film_screen_pixels = screen_pixels(*scene, 0, scene->film.width, scene->film.height);
    bake_opt.mesh_path = out.mesh_path = object_mesh_path(*scene, 0);
    bake_opt.threads = opt.threads;
    try {
        // The levels: the original and its rewrite to each target.
        std::vector<std::pair<std::string, Material>> levels;
        std::vector<std::string> forms{""};
        std::vector<double> rewrite_us{0};
        levels.emplace_back("original", *original);
        for (const rw::RuleSet* rs : sets) {
            rw::RewriteResult r = rw::rewrite(*original, *rs, {});
            forms.push_back(r.form.name);
            rewrite_us.push_back(median_rewrite_us(*original, *rs, opt.simplify_repeats));
            levels.emplace_back(rs->target, std::move(r.material));
        }
        // Reference: the original at reference_factor x spp, two seeds.
        Rendered ref = render_seeds(*scene, levels[0].second, opt, opt.spp * opt.reference_factor, 1000);
        metrics::RgbImage ref_mean = metrics::mean_of(ref.a, ref.b);
        double original_ns = 0;
        for (size_t i = 0; i < levels.size(); ++i) {
            LevelMeasure lm;
            lm.level = levels[i].first;
            lm.normal_form = forms[i];
            lm.simplify_us = rewrite_us[i];
            // Every lobe a renderer evaluates, through layers too: a coated material is not "1 lobe".
            lm.lobes = emit::count_lobes(levels[i].second, levels[i].second.root);
            lm.terms = reachable_terms(levels[i].second);
            if (opt.bake) {
                bake_opt.label = std::filesystem::path(path).stem().string() + "_" + lm.level;
                lm.bake = measure_bake_cost(levels[i].second, bake_opt);
            }
            Rendered r = render_seeds(*scene, levels[i].second, opt, opt.spp, 1);
            lm.render_seconds = r.seconds;
            lm.ns_per_sample = r.ns_per_sample;
            lm.ns_per_lobe_eval = r.ns_per_lobe_eval;
            lm.lobe_evals_per_sample = r.lobe_evals_per_sample;
            if (i == 0) original_ns = r.ns_per_sample;
            lm.speedup = r.ns_per_sample > 0 ? original_ns / r.ns_per_sample : 1;
            metrics::BiasNoise bn = metrics::bias_and_noise(ref.a, ref.b, r.a, r.b);
            lm.relmse = bn.of_means.relmse;
            lm.relmse_bias = bn.relmse_bias;
            lm.bias_significant = bn.significant;
            metrics::RgbImage mean = metrics::mean_of(r.a, r.b);
            lm.flip_mean = metrics::hdr_flip(ref_mean, mean).mean;
            // Equal time: the samples this level affords in the original's time per
            // sample (thread-seconds, so less sensitive to other load than wall time).
            if (opt.equal_time) {
                lm.equal_time_spp = std::clamp(static_cast<int>(std::lround(opt.spp * lm.speedup)), 1, opt.spp * 16);
                if (i == 0 || lm.equal_time_spp == opt.spp) {
                    lm.equal_time_relmse = metrics::compare_images(ref_mean, r.a).relmse;
                } else {
                    Rendered et = render_seeds(*scene, levels[i].second, opt, lm.equal_time_spp, 7, 1);
                    lm.equal_time_relmse = metrics::compare_images(ref_mean, et.a).relmse;
                }
            }
            out.levels.push_back(lm);
            out.images.push_back(std::move(mean));
        }
        out.ok = true;
    } catch (const std::exception& e) {
        out.error = path + ": error: " + e.what();
    }
    return out;
}

}  // namespace cl::trade
