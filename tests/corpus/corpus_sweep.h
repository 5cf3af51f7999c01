#pragma once
// Issue 7's sweep over ../shared/corpus: every shader is loaded and simplified to every
// shipped target, with the lobe count at each stage. Shared by the corpus tests and
// tests/bench/bench_lobes.cpp, so that the figures printed are the ones asserted.
#include <algorithm>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "emit/lobe_count.h"
#include "frontend/load_stats.h"
#include "rewrite/rewriter.h"
#include "rewrite/rule_set.h"

namespace cl::corpus {

inline const std::vector<std::string>& targets() {
    static const std::vector<std::string> t = {"diffuse", "glossy_diffuse", "metallic_roughness"};
    return t;
}

inline const std::filesystem::path& corpus_dir() {
    static const std::filesystem::path p = std::filesystem::path(CL_SHARED_DIR) / "corpus";
    return p;
}

// The shipped rule set of a target, loaded once per process (null if it does not load).
inline const rw::RuleSet* rule_set(const std::string& target) {
    static std::map<std::string, std::unique_ptr<rw::RuleSet>> sets;
    static SourceManager sm;
    auto& rs = sets[target];
    if (!rs) {
        Diagnostics diag(sm);
        rs = rw::load_rule_set(rw::rules_path_for_target(target), sm, diag);
    }
    return rs.get();
}

struct Outcome {
    std::string rel;     // path under the corpus, "materialx/osl/x.osl"
    std::string folder;  // first component: osl, materialx, cycles, appleseed
    bool parsed = false;
    std::string errors;  // the front-end's diagnostics when it failed
    size_t lobes_written = 0;    // closure calls evaluated (LoadStats)
    size_t lobes_canonical = 0;  // after the builder's canonicalisation
    std::map<std::string, size_t> lobes_after;   // per target that succeeded
    std::map<std::string, std::string> failed;   // target -> why
    bool simplified() const { return parsed && failed.empty(); }
};

// Loads one corpus shader and simplifies it to every target.
inline Outcome sweep_one(const std::filesystem::path& file) {
    Outcome o;
    o.rel = std::filesystem::relative(file, corpus_dir()).generic_string();
    o.folder = o.rel.substr(0, o.rel.find('/'));
    SourceManager sm;
    Diagnostics diag(sm);
    LoadStats stats;
    std::unique_ptr<Material> m = load_shader_file(file.string(), sm, diag, {}, stats);
    o.parsed = m && !diag.has_errors();
    if (!o.parsed) {
        o.errors = diag.format_all();
        return o;
    }
    o.lobes_written = stats.closure_calls;
    o.lobes_canonical = emit::count_lobes(*m, m->root);
    for (const std::string& t : targets()) {
        const rw::RuleSet* rs = rule_set(t);
        if (!rs) {
            o.failed[t] = "rule set does not load";
            continue;
        }
        try {
            rw::RewriteResult r = rw::rewrite(*m, *rs);
            if (r.material.root == kNoTerm || r.form.state < 0) {
                o.failed[t] = "no normal form reached";
            } else if (auto bad = check_invariants(r.material); !bad.empty()) {
                o.failed[t] = "invariant: " + bad.front();
            } else {
                o.lobes_after[t] = emit::count_lobes(r.material, r.material.root);
            }
        } catch (const std::exception& e) {
            o.failed[t] = e.what();
        }
    }
    return o;
}

// Every .osl under the corpus, sorted by path.
inline std::vector<std::filesystem::path> corpus_shaders() {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::recursive_directory_iterator(corpus_dir()))
        if (e.is_regular_file() && e.path().extension() == ".osl") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

// Success counts of one corpus folder.
struct FolderRate {
    size_t shaders = 0, parsed = 0, simplified = 0;
};

inline std::map<std::string, FolderRate> rates(const std::vector<Outcome>& all) {
    std::map<std::string, FolderRate> r;
    for (const Outcome& o : all) {
        FolderRate& f = r[o.folder];
        ++f.shaders;
        f.parsed += o.parsed;
        f.simplified += o.simplified();
    }
    return r;
}

// The five MaterialX materials whose lobe counts issue 7 reports.
struct NamedMaterial {
    const char* label;
    const char* rel;
};
inline const std::vector<NamedMaterial>& named_materials() {
    static const std::vector<NamedMaterial> n = {
        {"standard_surface default", "materialx/osl/standard_surface_default.osl"},
        {"standard_surface base_color+specular_roughness", "materialx/osl/standard_surface_plastic.osl"},
        {"standard_surface glass", "materialx/osl/standard_surface_glass.osl"},
        {"standard_surface car paint (coat)", "materialx/osl/standard_surface_carpaint.osl"},
        {"UsdPreviewSurface default", "materialx/osl/usd_preview_surface_default.osl"},
    };
    return n;
}

}  // namespace cl::corpus
