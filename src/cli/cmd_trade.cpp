// closure-lod trade FILE|DIR --scene S.json: measures the speed/accuracy trade of each
// material's LOD sequence in one scene and writes trade.csv, trade.json, the trade
// curve (trade.svg), a contact sheet (contact_sheet.png) and the per-level summary
// (summary.md, also printed). Exit 2 when a shader or the scene is bad input.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/command.h"
#include "core/atomic_file.h"
#include "core/progress.h"
#include "pipeline/batch_inputs.h"
#include "render/material_loader.h"
#include "render/scene.h"
#include "rewrite/lod_chain.h"
#include "trade/trade_report.h"

namespace cl::cli {

namespace {

namespace fs = std::filesystem;

struct TradeArgs {
    std::string input, scene, out = "out/trade";
    std::vector<std::string> targets;
    int spp = 16, width = 0, height = 0, threads = 0, limit = 0, reference_factor = 4;
    bool no_bake = false, no_equal_time = false;
};

int run_trade(const TradeArgs& a) {
    SourceManager sm;
    Diagnostics diag(sm);
    std::vector<std::string> paths;
    if (fs::is_regular_file(a.input) && fs::path(a.input).extension() == ".osl") {
        paths.push_back(a.input);
    } else {
        for (const auto& it : pipeline::collect_batch_inputs(a.input, sm, diag)) paths.push_back(it.path);
        if (diag.has_errors()) {
            diag.print(stderr);
            return kExitBadInput;
        }
    }
    if (a.limit > 0 && paths.size() > size_t(a.limit)) paths.resize(a.limit);
    // A bad scene would fail every material the same way: say it once.
    if (!render::load_scene(a.scene, render::load_material_with_frontend, sm, diag)) {
        diag.print(stderr);
        return kExitBadInput;
    }
    std::vector<std::string> targets = a.targets.empty() ? rw::default_lod_targets() : a.targets;
    rw::LodRuleSets rules;
    if (!rw::load_lod_rule_sets(targets, sm, diag, rules)) {
        diag.print(stderr);
        return kExitBadInput;
    }
    const std::vector<const rw::RuleSet*>& sets = rules.sets;
    trade::TradeOptions opt;
    opt.scene_path = a.scene;
    opt.spp = a.spp;
    opt.width = a.width;
    opt.height = a.height;
    opt.threads = a.threads;
    opt.targets = targets;
    opt.reference_factor = a.reference_factor;
    opt.bake = !a.no_bake;
    opt.equal_time = !a.no_equal_time;
    std::vector<trade::MaterialTrade> all;
    Progress progress("trade", paths.size());
    size_t failed = 0, bad_input = 0;
    for (const std::string& p : paths) {
        all.push_back(trade::measure_material(p, sets, opt));
        if (!all.back().ok) {
            ++failed;
            bad_input += all.back().bad_input;
            std::fprintf(stderr, "%s\n", all.back().error.c_str());
        }
        progress.advance();
    }
    progress.finish();
    fs::path out(a.out);
    std::string err;
    if (err.empty()) err = write_file_atomic(out / "trade.csv", trade::trade_csv(all));
    if (err.empty()) err = write_file_atomic(out / "trade.json", trade::trade_json(all, opt));
    if (err.empty()) err = write_file_atomic(out / "trade.svg", trade::trade_svg(all));
    std::string summary = trade::trade_summary_markdown(all, opt);
    if (err.empty()) err = write_file_atomic(out / "summary.md", summary);
    if (err.empty() && failed < all.size()) err = trade::write_contact_sheet((out / "contact_sheet.png").string(), all);
    if (!err.empty()) {
        std::fprintf(stderr, "closure-lod trade: error: %s\n", err.c_str());
        return kExitFailure;
    }
    std::fputs(summary.c_str(), stdout);
    std::printf("trade: outputs in %s/\n", a.out.c_str());
    // A broken shader or scene is bad input (2) even among good ones; any other
    // material that could not be measured is a failure (1).
    return bad_input ? kExitBadInput : failed ? kExitFailure : kExitOk;
}

const Registration reg{Command{
    "trade", "Measure the speed/accuracy trade of each material's LOD levels in a scene",
    [](CLI::App& app) -> std::function<int()> {
        auto a = std::make_shared<TradeArgs>();
        app.add_option("input", a->input, "A material (.osl), a folder or a manifest")->required();
        app.add_option("--scene", a->scene, "Scene file (JSON); its first object gets each material")->required();
        app.add_option("-o,--output", a->out, "Output folder (default out/trade)");
        app.add_option("--spp", a->spp, "Samples per pixel at equal spp (default 16)")->check(CLI::Range(1, 1 << 20));
        app.add_option("--width", a->width, "Film width (default: the scene's)")->check(CLI::Range(1, 16384));
        app.add_option("--height", a->height, "Film height (default: the scene's)")->check(CLI::Range(1, 16384));
        app.add_option("--threads", a->threads, "Render threads (default: all cores)");
        app.add_option("--targets", a->targets, "Targets, richest first (default: the LOD chain)")->delimiter(',');
        app.add_option("--limit", a->limit, "Only the first N materials");
        app.add_option("--reference-factor", a->reference_factor, "Reference spp = spp x this (default 4)")
            ->check(CLI::Range(1, 1024));
        app.add_flag("--no-bake", a->no_bake, "Skip the bake cost columns");
        app.add_flag("--no-equal-time", a->no_equal_time, "Skip the equal-time renders");
        return [a] { return run_trade(*a); };
    }}};

}  // namespace

}  // namespace cl::cli
