// closure-lod lod FILE [-o DIR]: the level-of-detail chain M1 => M2 => ... => Mn in one
// process (original -> metallic_roughness -> glossy_diffuse -> diffuse by default).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/command.h"
#include "core/atomic_file.h"
#include "emit/emit_osl.h"
#include "frontend/frontend.h"
#include "rewrite/lod_chain.h"
#include "rewrite/normal_form_json.h"

namespace cl::cli {

namespace {

struct LodArgs {
    std::string file, expr, out_dir;
    std::vector<std::string> targets;
    bool json = false;
};

int run_lod(const LodArgs& a) {
    if (a.file.empty() == a.expr.empty()) {
        std::fprintf(stderr, "closure-lod lod: give exactly one of FILE or -e EXPR\n");
        return kExitBadInput;
    }
    SourceManager sm;
    Diagnostics diag(sm);
    const std::vector<std::string>& names = a.targets.empty() ? rw::default_lod_targets() : a.targets;
    rw::LodRuleSets rules;
    if (!rw::load_lod_rule_sets(names, sm, diag, rules)) {
        diag.print(stderr);
        return kExitBadInput;
    }
    const std::vector<const rw::RuleSet*>& sets = rules.sets;
    std::unique_ptr<Material> m = a.file.empty() ? load_expression(a.expr, sm, diag) : load_shader_file(a.file, sm, diag);
    diag.print(stderr);
    if (!m) return kExitBadInput;
    if (m->root == kNoTerm) {
        std::fprintf(stderr, "%s: error: the shader produces no closure\n", m->source_path.c_str());
        return kExitBadInput;
    }
    std::vector<rw::LodLevel> chain = rw::build_lod_chain(*m, sets);
    std::string stem = a.file.empty() ? "expr" : std::filesystem::path(a.file).stem().string();
    nlohmann::ordered_json summary = nlohmann::ordered_json::array();
    for (size_t i = 0; i < chain.size(); ++i) {
        const rw::LodLevel& lv = chain[i];
        std::string label = i == 0 ? "original" : lv.target;
        std::string osl = emit_osl(lv.result.material);
        if (i > 0) summary.push_back(rw::normal_form_json(lv.result, *sets[i - 1]));
        if (a.out_dir.empty()) {
            std::printf("// ---- level %zu: %s\n%s", i, label.c_str(), osl.c_str());
            continue;
        }
        std::filesystem::path p = std::filesystem::path(a.out_dir) / fmt::format("{}.lod{}_{}.osl", stem, i, label);
        std::error_code ec;
        std::filesystem::create_directories(a.out_dir, ec);
        if (std::string err = write_file_atomic(p, osl); !err.empty()) {
            std::fprintf(stderr, "%s: error: %s\n", p.string().c_str(), err.c_str());
            return kExitFailure;
        }
        std::fprintf(stderr, "%s\n", p.string().c_str());
    }
    if (a.json) {
        std::string text = summary.dump(2) + "\n";
        if (a.out_dir.empty()) {
            std::fwrite(text.data(), 1, text.size(), stdout);
        } else {
            std::filesystem::path p = std::filesystem::path(a.out_dir) / (stem + ".lod.json");
            if (std::string err = write_file_atomic(p, text); !err.empty()) {
                std::fprintf(stderr, "%s: error: %s\n", p.string().c_str(), err.c_str());
                return kExitFailure;
            }
        }
    }
    return kExitOk;
}

const Registration reg{Command{
    "lod", "Write the level-of-detail chain of a material: original -> metallic_roughness -> glossy_diffuse -> diffuse",
    [](CLI::App& app) -> std::function<int()> {
        auto a = std::make_shared<LodArgs>();
        app.add_option("file", a->file, "OSL shader file");
        app.add_option("-e,--expr", a->expr, "A closure expression instead of a file");
        app.add_option("-o,--output-dir", a->out_dir, "Write NAME.lodI_TARGET.osl files here (stdout without)");
        app.add_option("--targets", a->targets, "The chain of targets, richest first (default: metallic_roughness glossy_diffuse diffuse)");
        app.add_flag("--json", a->json, "Also describe the normal form of every level (NAME.lod.json)");
        return [a] { return run_lod(*a); };
    }}};

}  // namespace

}  // namespace cl::cli
