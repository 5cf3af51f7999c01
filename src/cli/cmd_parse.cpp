// closure-lod parse FILE | -e EXPR | --group FILE[#N]: the canonical closure tree.
#include <cstdio>
#include <memory>

#include "cli/command.h"
#include "core/diagnostics.h"
#include "core/source_manager.h"
#include "frontend/frontend.h"
#include "emit/emit_json.h"
#include "emit/emit_tree.h"


namespace cl::cli {

namespace {

struct ParseArgs {
    std::string file;
    std::string expr;
    std::string group;
    bool json = false;
    bool tree = false;
    bool no_bind = false;
    std::vector<std::string> include_dirs;
    std::vector<std::string> defines;
    std::vector<std::string> params;
};

int run_parse(const ParseArgs& a) {
    int sources = !a.file.empty() + !a.expr.empty() + !a.group.empty();
    if (sources != 1) {
        std::fprintf(stderr, "closure-lod parse: give exactly one of FILE, -e EXPR or --group FILE[#N]\n");
        return kExitBadInput;
    }
    FrontendOptions opt;
    opt.include_dirs = a.include_dirs;
    opt.bind_params = !a.no_bind;
    for (const std::string& d : a.defines) {
        auto eq = d.find('=');
        opt.defines.emplace_back(d.substr(0, eq), eq == std::string::npos ? "" : d.substr(eq + 1));
    }
    for (const std::string& p : a.params) {
        auto eq = p.find('=');
        if (eq == std::string::npos || eq == 0) {
            std::fprintf(stderr, "closure-lod parse: --param needs NAME=EXPR, got '%s'\n", p.c_str());
            return kExitBadInput;
        }
        opt.param_overrides.emplace_back(p.substr(0, eq), p.substr(eq + 1));
    }
    SourceManager sm;
    Diagnostics diag(sm);
    std::unique_ptr<Material> m;
    if (!a.file.empty()) m = load_shader_file(a.file, sm, diag, opt);
    else if (!a.expr.empty()) m = load_expression(a.expr, sm, diag, opt);
    else m = load_shader_group(a.group, sm, diag, opt);
    diag.print(stderr);
    if (!m) return kExitBadInput;
    std::string out;
    if (a.json) out = emit_json(*m, &sm);
    if (a.json && a.tree) out += "\n";
    if (!a.json || a.tree) out += emit_tree(*m);
    std::fwrite(out.data(), 1, out.size(), stdout);
    return kExitOk;
}

const Registration reg{Command{
    "parse", "Parse an OSL shader, a closure expression or a shader group and print its canonical closure tree",
    [](CLI::App& app) -> std::function<int()> {
        auto a = std::make_shared<ParseArgs>();
        app.add_option("file", a->file, "OSL shader file");
        app.add_option("-e,--expr", a->expr, "a closure expression, e.g. '0.5*diffuse(N) + 0.5*diffuse(N)'");
        app.add_option("--group", a->group, "a shader group: a file, or a testrender scene FILE#N (N-th ShaderGroup)");
        app.add_flag("--json", a->json, "print the material as JSON (closure tree and function graph)");
        app.add_flag("--tree", a->tree, "print the human-readable tree (the default; with --json, both)");
        app.add_option("-I", a->include_dirs, "include folder (repeatable); default: the corpus layout rule");
        app.add_option("-D", a->defines, "preprocessor define NAME[=VALUE] (repeatable)");
        app.add_option("--param", a->params, "override a parameter: NAME=EXPR (repeatable)");
        app.add_flag("--no-bind", a->no_bind, "keep parameters as free Param terms instead of their defaults");
        return [a] { return run_parse(*a); };
    }}};

}  // namespace

}  // namespace cl::cli
