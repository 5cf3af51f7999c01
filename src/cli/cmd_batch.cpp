// closure-lod batch DIR|MANIFEST --target NAME -o OUT [--bake DIR] [-j N] [--shard i/n]:
// the pipeline mode. Every material is parsed, rewritten to the target, with --bake its
// arguments baked (DIR/<name>_<arg>.exr, the options of `bake`), and written as OSL
// with a JSON report; a failing material is reported and the rest go on; unchanged
// materials (by content hash of the input, its includes, the rule set, the options
// and the outputs) are skipped.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

#include "bake/material_bake.h"
#include "cli/bake_options.h"
#include "cli/command.h"
#include "core/atomic_file.h"
#include "emit/emit_osl.h"
#include "emit/lobe_count.h"
#include "eval/texture.h"
#include "frontend/frontend.h"
#include "pipeline/batch.h"
#include "pipeline/content_hash.h"
#include "rewrite/rewriter.h"

namespace cl::cli {

namespace {

namespace fs = std::filesystem;

struct BatchArgs {
    std::string input, target, rules, out = "out/batch", shard = "0/1";
    int jobs = 0;
    bool no_incremental = false;
    BakeCliArgs bake;  // --bake DIR and the bake options (bake_options.h)
};

// Every bake option that decides the textures (not --threads: the bake is the same
// for any thread count), and the content of the mesh and the OCIO config they name.
void add_bake_fingerprint(pipeline::HashBuilder& hb, const BakeCliArgs& b) {
    auto file_hash = [](const std::string& p) {
        auto h = p.empty() ? std::nullopt : pipeline::hash_file(p);
        return h ? pipeline::hex64(*h) : std::string("-");
    };
    hb.add("bake").add(b.out_dir).add(b.mesh).add(file_hash(b.mesh)).add(b.ocio).add(file_hash(b.ocio));
    hb.add(b.compression).add(b.format);
    hb.add(fmt::format("res={} screen={} max={} spp={} pad={} density={} planar={} mip={}", b.res, b.screen,
                       b.max_res, b.spp, b.padding, b.density, b.planar, b.mipmap));
    for (const std::string& r : b.roots) hb.add("root").add(r);
    for (const std::string& o : b.only) hb.add("only").add(o);
}

// A material's bake: into DIR/<folder of its name>/ as <stem>_<argument>.exr, so the
// file names are as unique as the report names. Texture roots default to the shader's
// folder and "." as for `bake`.
bake::BakeOptions item_bake_options(const bake::BakeOptions& base, const BatchArgs& a, const pipeline::BatchItem& item,
                                    const SourceManager& sm) {
    bake::BakeOptions o = base;
    fs::path rel(item.rel_name);
    o.out_dir = (fs::path(a.bake.out_dir) / rel.parent_path()).string();
    o.material_name = rel.filename().string();
    o.source_label = item.path;
    o.progress = false;  // the batch has its own bar
    o.compile.sources = &sm;
    if (a.bake.roots.empty()) {
        std::string dir = fs::path(item.path).parent_path().string();
        o.compile.texture_roots = {dir.empty() ? "." : dir, "."};
    }
    return o;
}

size_t count_lobes(const Material& m) { return emit::count_lobes(m, m.root); }

// The texture files a material reads (texture() with a constant file name, resolved
// against the roots the bake uses), so that an incremental run redoes a material whose
// texture changed: its constant folds and its bakes depend on the texels.
std::vector<std::string> texture_dependencies(const Material& m, const std::vector<std::string>& roots) {
    std::vector<std::string> files;
    for (TermId id = 0; id < m.size(); ++id) {
        const Term& t = m.term(id);
        if (t.op != Op::Call || t.fn() != Fn::Texture || t.nkids == 0) continue;
        TermId name = m.kid(id, 0);
        if (m.term(name).op != Op::Const || m.term(name).type != Type::String) continue;
        std::string path, error;
        if (eval::resolve_texture_path(m.const_str(name), roots, path, error) && fs::is_regular_file(path))
            // Relative to the working directory like the shader's own path, so a report
            // does not depend on where the tree was checked out.
            files.push_back(fs::path(path).lexically_proximate(fs::current_path()).generic_string());
    }
    std::sort(files.begin(), files.end());
    files.erase(std::unique(files.begin(), files.end()), files.end());
    return files;
}

pipeline::MaterialOutcome process_one(const pipeline::BatchItem& item, const rw::RuleSet& rs, const BatchArgs& a,
                                      const bake::BakeOptions& bake_base) {
    pipeline::MaterialOutcome out;
    SourceManager sm;
    Diagnostics diag(sm);
    FrontendOptions fo;
    fo.include_dirs = default_include_dirs(item.path);
    std::unique_ptr<Material> m = load_shader_file(item.path, sm, diag, fo);
    for (size_t f = 1; f <= sm.file_count(); ++f)
        if (fs::is_regular_file(sm.name(static_cast<uint32_t>(f)))) out.deps.push_back(sm.name(static_cast<uint32_t>(f)));
    if (!m || m->root == kNoTerm) {
        out.ok = false;
        out.error = m ? item.path + ": error: the shader produces no closure" : diag.format_all();
        if (!out.error.empty() && out.error.back() == '\n') out.error.pop_back();
        return out;
    }
    const bake::BakeOptions bake_opt = item_bake_options(bake_base, a, item, sm);
    for (std::string& t : texture_dependencies(*m, bake_opt.compile.texture_roots)) out.deps.push_back(std::move(t));
    size_t lobes_in = count_lobes(*m), terms_in = m->size();
    std::vector<std::string> approximated;
    size_t applied = 0;
    rw::NormalFormValue form = rw::rewrite_in_place(*m, rs, {}, &approximated, &applied);
    nlohmann::json bake_report;
    if (a.bake.given()) {
        try {
            bake::BakeResult b = bake::bake_material(*m, bake_opt, a.bake.only);
            bake_report = bake_summary_json(b.summary);
            for (const bake::BakedTexture& t : b.summary.textures)
                out.outputs.insert(out.outputs.end(), t.files.begin(), t.files.end());
        } catch (const std::exception& e) {  // a BakeError, or an evaluator refusal with its location
            out.ok = false;
            out.error = e.what();
            return out;
        }
    }
    fs::path osl_path = fs::path(a.out) / (item.rel_name + ".osl");
    if (std::string err = write_file_atomic(osl_path, emit_osl(*m)); !err.empty()) {
        out.ok = false;
        out.error = osl_path.string() + ": error: " + err;
        return out;
    }
    out.outputs.push_back(osl_path.string());
    out.ok = true;
    out.report = {{"target", rs.target},
                  {"normal_form", form.name},
                  {"output", osl_path.string()},
                  {"lobes_before", lobes_in},
                  {"lobes_after", count_lobes(*m)},
                  {"terms_before", terms_in},
                  {"rules_applied", applied},
                  {"approximated", approximated},
                  {"notes", m->notes}};
    if (!bake_report.is_null()) out.report["bake"] = bake_report;
    return out;
}

int run_batch_command(const BatchArgs& a) {
    SourceManager sm;
    Diagnostics diag(sm);
    pipeline::Shard shard;
    std::string err;
    if (!pipeline::parse_shard(a.shard, shard, err)) {
        std::fprintf(stderr, "closure-lod batch: error: %s\n", err.c_str());
        return kExitBadInput;
    }
    if (a.target.empty() && a.rules.empty()) {
        std::fprintf(stderr, "closure-lod batch: error: give --target NAME or --rules FILE\n");
        return kExitBadInput;
    }
    std::string rules_path = a.rules.empty() ? rw::rules_path_for_target(a.target) : a.rules;
    auto rs = rw::load_rule_set(rules_path, sm, diag);
    if (!rs) {
        diag.print(stderr);
        return kExitBadInput;
    }
    // The bake options are checked (and an --ocio config loaded) once, before any work.
    bake::BakeOptions bake_base;
    if (a.bake.given()) {
        if (a.bake.list || !a.bake.name.empty()) {
            std::fprintf(stderr, "closure-lod batch: error: --list and --name are per material; use `bake`\n");
            return kExitBadInput;
        }
        if (int rc = make_bake_options(Material{}, sm, "", a.bake, "batch", bake_base); rc != kExitOk) return rc;
    }
    auto all = pipeline::collect_batch_inputs(a.input, sm, diag);
    if (diag.has_errors()) {
        diag.print(stderr);
        return kExitBadInput;
    }
    auto items = pipeline::select_shard(all, shard);
    // The fingerprint covers everything but the inputs that decides the outputs.
    auto rules_hash = pipeline::hash_file(rules_path);
    pipeline::HashBuilder hb;
    hb.add("closure-lod 0.1.0").add(rs->target).add(rules_hash ? pipeline::hex64(*rules_hash) : "").add(a.out);
    if (a.bake.given()) add_bake_fingerprint(hb, a.bake);
    pipeline::BatchOptions bo;
    bo.out_dir = a.out;
    bo.jobs = a.jobs > 0 ? a.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    bo.fingerprint = pipeline::hex64(hb.value());
    bo.incremental = !a.no_incremental;
    const rw::RuleSet& rules = *rs;
    pipeline::BatchSummary s =
        pipeline::run_batch(items, bo, [&](const pipeline::BatchItem& it) { return process_one(it, rules, a, bake_base); });
    for (const auto& m : s.json["materials"])
        if (m["status"] != "ok") std::fprintf(stderr, "%s\n", m.value("error", std::string("failed")).c_str());
    std::printf("batch: %zu materials (shard %zu/%zu of %zu): %zu processed, %zu skipped unchanged, %zu failed, %.2f s\n",
                s.total, shard.index, shard.count, all.size(), s.processed, s.skipped, s.failed, s.seconds);
    std::printf("batch: reports in %s/ (summary.json, timings.json)\n", a.out.c_str());
    return s.failed ? kExitFailure : kExitOk;
}

const Registration reg{Command{
    "batch", "Simplify every material of a folder or manifest (incremental, sharded, parallel)",
    [](CLI::App& app) -> std::function<int()> {
        auto a = std::make_shared<BatchArgs>();
        app.add_option("input", a->input, "A folder of .osl files or a manifest (one path a line)")->required();
        app.add_option("-t,--target", a->target, "Target name: rules/<NAME>.rules");
        app.add_option("--rules", a->rules, "A rule file instead of the shipped one");
        app.add_option("-o,--output", a->out, "Output folder (default out/batch)");
        app.add_option("-j,--jobs", a->jobs, "Threads (default: all cores)");
        app.add_option("--shard", a->shard, "Process shard i of n (i/n, 0-based) of the sorted list");
        app.add_flag("--no-incremental", a->no_incremental, "Process every material, even unchanged ones");
        add_bake_options(app, a->bake, false);
        return [a] { return run_batch_command(*a); };
    }}};

}  // namespace

}  // namespace cl::cli
