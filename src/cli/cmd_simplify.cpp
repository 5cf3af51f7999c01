// closure-lod simplify FILE|-e EXPR --target NAME: rewrite a material to a target's
// normal form and write it as OSL (re-parseable) plus an optional JSON description.
// With --bake DIR [--mesh M.obj] [--res N | --texel-density D | --screen-size PX]
// [--spp K] the simplified closure's arguments are folded and baked to EXR first.
// With --max-error E --scene S the level is chosen by measurement (simplify_max_error.h),
// and --bake bakes that level at the scene's resolution.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/bake_options.h"
#include "cli/command.h"
#include "cli/simplify_max_error.h"
#include "core/atomic_file.h"
#include "emit/emit_json.h"
#include "emit/emit_osl.h"
#include "frontend/frontend.h"
#include "rewrite/normal_form_json.h"
#include "rewrite/rewriter.h"

namespace cl::cli {

namespace {

struct SimplifyArgs {
    std::string file, expr, target, rules, out;
    bool json = false, trace = false;
    std::vector<std::string> options;
    MaxErrorArgs max_error;  // --max-error: the level is chosen by measurement (simplify_max_error.h)
    BakeCliArgs bake;        // --bake DIR: the simplified material's arguments are baked (bake_options.h)
};

// "k=v" -> (k, v); an error message when malformed.
std::string parse_overrides(const std::vector<std::string>& in, std::vector<std::pair<std::string, double>>& out) {
    for (const std::string& kv : in) {
        auto eq = kv.find('=');
        if (eq == std::string::npos || eq == 0) return fmt::format("--option needs NAME=VALUE, got '{}'", kv);
        std::string v = kv.substr(eq + 1);
        char* end = nullptr;
        double d = std::strtod(v.c_str(), &end);
        if (v.empty() || *end != '\0') return fmt::format("--option {}: '{}' is not a number", kv.substr(0, eq), v);
        out.emplace_back(kv.substr(0, eq), d);
    }
    return {};
}

int run_simplify(const SimplifyArgs& a) {
    if (a.max_error.given()) return run_simplify_max_error(a.file, a.out, a.json, a.max_error, a.bake);
    if (a.file.empty() == a.expr.empty()) {
        std::fprintf(stderr, "closure-lod simplify: give exactly one of FILE or -e EXPR\n");
        return kExitBadInput;
    }
    if (a.target.empty() && a.rules.empty()) {
        std::fprintf(stderr, "closure-lod simplify: give --target NAME (rules/<NAME>.rules) or --rules FILE\n");
        return kExitBadInput;
    }
    SourceManager sm;
    Diagnostics diag(sm);
    std::string rules_path = a.rules.empty() ? rw::rules_path_for_target(a.target) : a.rules;
    if (!std::filesystem::is_regular_file(rules_path)) {
        std::fprintf(stderr, "%s: error: no such rule file (target '%s')\n", rules_path.c_str(), a.target.c_str());
        return kExitBadInput;
    }
    auto rs = rw::load_rule_set(rules_path, sm, diag);
    if (!rs) {
        diag.print(stderr);
        return kExitBadInput;
    }
    if (!a.target.empty() && !a.rules.empty() && rs->target != a.target) {
        std::fprintf(stderr, "%s: error: the rule file defines target '%s', not '%s'\n", rules_path.c_str(),
                     rs->target.c_str(), a.target.c_str());
        return kExitBadInput;
    }
    rw::RewriteOptions opt;
    if (std::string e = parse_overrides(a.options, opt.overrides); !e.empty()) {
        std::fprintf(stderr, "closure-lod simplify: error: %s\n", e.c_str());
        return kExitBadInput;
    }
    if (std::string e = rw::check_option_overrides(*rs, opt.overrides); !e.empty()) {
        std::fprintf(stderr, "closure-lod simplify: error: %s\n", e.c_str());
        return kExitBadInput;
    }
    std::unique_ptr<Material> m = a.file.empty() ? load_expression(a.expr, sm, diag) : load_shader_file(a.file, sm, diag);
    diag.print(stderr);
    if (!m) return kExitBadInput;
    if (m->root == kNoTerm) {
        std::fprintf(stderr, "%s: error: the shader produces no closure (no Ci or output closure)\n",
                     m->source_path.c_str());
        return kExitBadInput;
    }
    std::vector<rw::TraceEvent> trace;
    if (a.trace) opt.trace = &trace;
    rw::RewriteResult r = rw::rewrite(*m, *rs, opt);
    for (const rw::TraceEvent& e : trace)
        std::fprintf(stderr, "%s\n", rw::format_trace(e, *m, *rs, diag).c_str());

    // --bake: fold and bake the simplified closure's arguments; the OSL then reads the textures.
    if (a.bake.given() || a.bake.list)
        if (int rc = bake_for_cli(r.material, sm, a.file, a.bake, "simplify"); rc != kExitOk || a.bake.list) return rc;
    std::string osl = emit_osl(r.material);
    nlohmann::ordered_json j = rw::normal_form_json(r, *rs);
    j["source"] = m->source_path;
    j["material"] = material_to_json(r.material, &sm);
    if (a.out.empty()) {
        std::string text = a.json ? j.dump(2) + "\n" : osl;
        std::fwrite(text.data(), 1, text.size(), stdout);
        return kExitOk;
    }
    if (std::string err = write_file_atomic(a.out, osl); !err.empty()) {
        std::fprintf(stderr, "%s: error: %s\n", a.out.c_str(), err.c_str());
        return kExitFailure;
    }
    if (a.json) {
        std::filesystem::path jp = a.out;
        jp.replace_extension(".json");
        if (std::string err = write_file_atomic(jp, j.dump(2) + "\n"); !err.empty()) {
            std::fprintf(stderr, "%s: error: %s\n", jp.string().c_str(), err.c_str());
            return kExitFailure;
        }
    }
    std::fprintf(stderr, "%s: %s -> %s (%zu rules applied)\n", a.out.c_str(), rs->target.c_str(), r.form.name.c_str(),
                 r.rules_applied);
    return kExitOk;
}

const Registration reg{Command{
    "simplify", "Rewrite a material to a target (diffuse, glossy_diffuse, metallic_roughness) and write OSL",
    [](CLI::App& app) -> std::function<int()> {
        auto a = std::make_shared<SimplifyArgs>();
        app.add_option("file", a->file, "OSL shader file");
        app.add_option("-e,--expr", a->expr, "A closure expression instead of a file");
        app.add_option("-t,--target", a->target, "Target name: rules/<NAME>.rules");
        app.add_option("--rules", a->rules, "A rule file instead of the shipped one");
        app.add_option("-o,--output", a->out, "Write the simplified OSL here (and OUT.json with --json)");
        app.add_flag("--json", a->json, "JSON description of the normal form reached (stdout without -o)");
        app.add_flag("--trace", a->trace, "Print every rule applied, its node and location (stderr)");
        app.add_option("--option", a->options, "Override a rule-set option: NAME=VALUE (repeatable)");
        add_max_error_options(app, a->max_error);
        add_bake_options(app, a->bake, false);
        return [a] { return run_simplify(*a); };
    }}};

}  // namespace

}  // namespace cl::cli
