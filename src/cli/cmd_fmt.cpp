// closure-lod fmt FILE: the shader's canonical closure tree as OSL source.
#include <cstdio>
#include <memory>

#include "cli/command.h"
#include "core/atomic_file.h"
#include "core/diagnostics.h"
#include "core/source_manager.h"
#include "emit/emit_osl.h"
#include "frontend/frontend.h"

namespace cl::cli {

namespace {

struct FmtArgs {
    std::string file;
    std::string expr;
    std::string output;
    std::vector<std::string> include_dirs;
    bool no_bind = false;
};

int run_fmt(const FmtArgs& a) {
    if (a.file.empty() == a.expr.empty()) {
        std::fprintf(stderr, "closure-lod fmt: give exactly one of FILE or -e EXPR\n");
        return kExitBadInput;
    }
    FrontendOptions opt;
    opt.include_dirs = a.include_dirs;
    opt.bind_params = !a.no_bind;
    SourceManager sm;
    Diagnostics diag(sm);
    std::unique_ptr<Material> m =
        a.file.empty() ? load_expression(a.expr, sm, diag, opt) : load_shader_file(a.file, sm, diag, opt);
    diag.print(stderr);
    if (!m) return kExitBadInput;
    std::string osl = emit_osl(*m);
    if (a.output.empty()) {
        std::fwrite(osl.data(), 1, osl.size(), stdout);
        return kExitOk;
    }
    std::string err = write_file_atomic(a.output, osl);
    if (!err.empty()) {
        std::fprintf(stderr, "closure-lod fmt: error: %s\n", err.c_str());
        return kExitFailure;
    }
    return kExitOk;
}

const Registration reg{Command{
    "fmt", "Print a shader's canonical closure tree as OSL source (re-parses to the same DAG)",
    [](CLI::App& app) -> std::function<int()> {
        auto a = std::make_shared<FmtArgs>();
        app.add_option("file", a->file, "OSL shader file");
        app.add_option("-e,--expr", a->expr, "a closure expression instead of a file");
        app.add_option("-o,--output", a->output, "write to this file (atomically) instead of stdout");
        app.add_option("-I", a->include_dirs, "include folder (repeatable); default: the corpus layout rule");
        app.add_flag("--no-bind", a->no_bind, "keep parameters as free Param terms instead of their defaults");
        return [a] { return run_fmt(*a); };
    }}};

}  // namespace

}  // namespace cl::cli
