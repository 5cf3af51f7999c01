#include "cli/simplify_max_error.h"

#include <cstdio>
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "core/atomic_file.h"
#include "emit/emit_osl.h"
#include "frontend/frontend.h"
#include "rewrite/lod_chain.h"
#include "trade/scene_level.h"

namespace cl::cli {

void add_max_error_options(CLI::App& app, MaxErrorArgs& a) {
    app.add_option("--max-error", a.max_error,
                   "Keep the cheapest LOD level whose error in --scene is within this bound")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--scene", a.scene, "Scene (JSON) that --max-error measures in; its first object gets the material");
    app.add_option("--error-metric", a.metric, "relmse_bias (noise separated, default) or flip (HDR-FLIP mean)")
        ->check(CLI::IsMember({"relmse_bias", "flip"}));
    app.add_option("--cost-order", a.cost, "chain (LOD order, default) or shading (measured ns/sample)")
        ->check(CLI::IsMember({"chain", "shading"}));
    app.add_option("--measure-spp", a.spp, "Samples per pixel of the --max-error renders (default 16)")
        ->check(CLI::Range(1, 1 << 16));
    app.add_option("--measure-width", a.width, "Film width of those renders (default: the scene's)")
        ->check(CLI::Range(1, 16384));
    app.add_option("--measure-height", a.height, "Film height of those renders (default: the scene's)")
        ->check(CLI::Range(1, 16384));
    app.add_option("--measure-threads", a.threads, "Render threads (default: all cores)");
}

int run_simplify_max_error(const std::string& file, const std::string& out, bool json, const MaxErrorArgs& a,
                           const BakeCliArgs& bake_args) {
    if (file.empty() || a.scene.empty()) {
        std::fprintf(stderr, "closure-lod simplify: error: --max-error needs a shader FILE and --scene S.json\n");
        return kExitBadInput;
    }
    if (bake_args.list) {
        std::fprintf(stderr, "closure-lod simplify: error: --list names a level's arguments; give --target, not --max-error\n");
        return kExitBadInput;
    }
    trade::SceneLevelRequest req;
    trade::error_metric_from_name(a.metric, req.metric);  // both checked by CLI11
    trade::cost_order_from_name(a.cost, req.order);
    req.max_error = a.max_error;
    SourceManager sm;
    Diagnostics diag(sm);
    rw::LodRuleSets rules;
    if (!rw::load_lod_rule_sets(rw::default_lod_targets(), sm, diag, rules)) {
        diag.print(stderr);
        return kExitBadInput;
    }
    // The shader and the bake options are checked before the (long) measuring renders.
    FrontendOptions fo;
    fo.include_dirs = default_include_dirs(file);
    std::unique_ptr<Material> original = load_shader_file(file, sm, diag, fo);
    if (!original) {
        diag.print(stderr);
        return kExitBadInput;
    }
    bake::BakeOptions bake_opt;
    if (bake_args.given())
        if (int rc = make_bake_options(*original, sm, file, bake_args, "simplify", bake_opt); rc != kExitOk) return rc;
    trade::TradeOptions& opt = req.measure;
    opt.scene_path = a.scene;
    opt.spp = a.spp;
    opt.width = a.width;
    opt.height = a.height;
    opt.threads = a.threads;
    opt.equal_time = false;  // the choice is at equal spp; equal time is trade's question
    opt.simplify_repeats = 5;
    trade::SceneLevel level = trade::choose_scene_level(file, std::move(original), rules.sets, req);
    const trade::MaterialTrade& t = level.trade;
    if (!t.ok) {
        std::fprintf(stderr, "%s\n", t.error.c_str());
        return t.bad_input ? kExitBadInput : kExitFailure;
    }
    const trade::LevelChoice& choice = level.choice;
    std::string table = trade::format_choice(t, choice);
    std::fputs(table.c_str(), stderr);

    if (bake_args.given()) {
        if (int rc = run_bake_step([&] { trade::bake_scene_level(level, bake_opt, bake_args.only); }); rc != kExitOk)
            return rc;
        std::fprintf(stderr, "bake of %s:\n%s", t.levels[choice.chosen].level.c_str(), level.bake->report().c_str());
    }
    std::string osl = emit_osl(*level.material);

    nlohmann::ordered_json j;
    j["source"] = file;
    j["scene"] = a.scene;
    j["metric"] = trade::error_metric_name(req.metric);
    j["cost_order"] = trade::cost_order_name(req.order);
    j["max_error"] = a.max_error;
    j["screen_pixels"] = t.screen_pixels;
    j["chosen"] = t.levels[choice.chosen].level;
    j["reason"] = choice.reason;
    for (size_t i = 0; i < t.levels.size(); ++i) {
        const trade::LevelMeasure& l = t.levels[i];
        j["levels"].push_back({{"level", l.level}, {"error", choice.verdicts[i].error},
                               {"within", choice.verdicts[i].within}, {"relmse_bias", l.relmse_bias},
                               {"bias_significant", l.bias_significant}, {"flip_mean", l.flip_mean},
                               {"lobes", l.lobes}, {"terms", l.terms}, {"simplify_us", l.simplify_us},
                               {"ns_per_sample", l.ns_per_sample}, {"speedup", l.speedup},
                               {"bake_status", l.bake.status}, {"bake_ms", l.bake.seconds * 1e3},
                               {"bake_resolution", l.bake.resolution}, {"texture_bytes", l.bake.texture_bytes}});
    }
    if (level.bake) {
        j["bake"] = bake_summary_json(*level.bake);
        j["bake"]["dir"] = bake_args.out_dir;
        j["bake"]["seconds"] = level.bake->seconds;
    }
    if (out.empty()) {
        std::string text = json ? j.dump(2) + "\n" : osl;
        std::fwrite(text.data(), 1, text.size(), stdout);
        return kExitOk;
    }
    if (std::string err = write_file_atomic(out, osl); !err.empty()) {
        std::fprintf(stderr, "%s: error: %s\n", out.c_str(), err.c_str());
        return kExitFailure;
    }
    if (json) {
        std::filesystem::path jp = out;
        jp.replace_extension(".json");
        if (std::string err = write_file_atomic(jp, j.dump(2) + "\n"); !err.empty()) {
            std::fprintf(stderr, "%s: error: %s\n", jp.string().c_str(), err.c_str());
            return kExitFailure;
        }
    }
    std::fprintf(stderr, "%s: %s (%s)\n", out.c_str(), t.levels[choice.chosen].level.c_str(), choice.reason.c_str());
    return kExitOk;
}

}  // namespace cl::cli
