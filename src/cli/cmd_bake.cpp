// closure-lod bake FILE|-e EXPR --bake DIR: partial evaluation and baking of a
// material's closure arguments to EXR textures, then the baked material as OSL.
// (`simplify --bake` does the same after rewriting; both go through bake_options.h.)
#include <fmt/format.h>

#include <cstdio>
#include <memory>

#include "cli/bake_options.h"
#include "cli/command.h"
#include "core/atomic_file.h"
#include "emit/emit_osl.h"
#include "frontend/frontend.h"

namespace cl::cli {

namespace {

struct BakeArgs {
    std::string file, expr, out;
    BakeCliArgs bake;
};

int run_bake(const BakeArgs& a) {
    if (a.file.empty() == a.expr.empty()) {
        std::fprintf(stderr, "closure-lod bake: error: give exactly one of FILE or -e EXPR\n");
        return kExitBadInput;
    }
    SourceManager sm;
    Diagnostics diag(sm);
    std::unique_ptr<Material> m = a.file.empty() ? load_expression(a.expr, sm, diag) : load_shader_file(a.file, sm, diag);
    diag.print(stderr);
    if (!m) return kExitBadInput;
    if (m->root == kNoTerm) {
        std::fprintf(stderr, "%s: error: the shader produces no closure (no Ci or output closure)\n",
                     m->source_path.c_str());
        return kExitBadInput;
    }
    if (int rc = bake_for_cli(*m, sm, a.file, a.bake, "bake"); rc != kExitOk || a.bake.list) return rc;
    std::string osl = emit_osl(*m);
    if (a.out.empty()) {
        std::fwrite(osl.data(), 1, osl.size(), stdout);
    } else if (std::string err = write_file_atomic(a.out, osl); !err.empty()) {
        std::fprintf(stderr, "%s: error: %s\n", a.out.c_str(), err.c_str());
        return kExitFailure;
    }
    return kExitOk;
}

const Registration reg{Command{
    "bake", "Fold constants and bake a material's varying closure arguments to EXR textures",
    [](CLI::App& app) -> std::function<int()> {
        auto a = std::make_shared<BakeArgs>();
        app.add_option("file", a->file, "OSL shader file");
        app.add_option("-e,--expr", a->expr, "A closure expression instead of a file");
        app.add_option("-o,--output", a->out, "Write the baked material's OSL here (default: stdout)");
        add_bake_options(app, a->bake, true);
        return [a] { return run_bake(*a); };
    }}};

}  // namespace

}  // namespace cl::cli
