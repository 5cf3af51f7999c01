// closure-lod bake FILE|-e EXPR --bake DIR: partial evaluation and baking of a
// material's closure arguments to EXR textures, then the baked material as OSL.
// (`simplify --bake` does the same after rewriting, through bake/baker.h.)
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "bake/baker.h"
#include "bake/targets.h"
#include "cli/command.h"
#include "core/atomic_file.h"
#include "emit/emit_osl.h"
#include "eval/color.h"
#include "frontend/frontend.h"

namespace cl::cli {

namespace {

struct BakeArgs {
    std::string file, expr, out_dir, mesh, out, ocio, compression = "zip", format = "auto", name;
    int res = 0, screen = 0, spp = 1, max_res = 8192, threads = 0, padding = 4;
    double density = 0;
    bool planar = false, mipmap = false, list = false;
    std::vector<std::string> roots, only;
};

int run_bake(const BakeArgs& a) {
    if (a.file.empty() == a.expr.empty()) {
        std::fprintf(stderr, "closure-lod bake: error: give exactly one of FILE or -e EXPR\n");
        return kExitBadInput;
    }
    bake::BakeOptions o;
    if (!bake::compression_from_name(a.compression, o.compression)) {
        std::fprintf(stderr, "closure-lod bake: error: --compression must be zip, piz or none (got '%s')\n",
                     a.compression.c_str());
        return kExitBadInput;
    }
    if (!bake::format_from_name(a.format, o.format)) {
        std::fprintf(stderr, "closure-lod bake: error: --format must be auto, half or float (got '%s')\n",
                     a.format.c_str());
        return kExitBadInput;
    }
    int given = (a.res > 0) + (a.density > 0) + (a.screen > 0);
    if (given > 1) {
        std::fprintf(stderr, "closure-lod bake: error: give one of --res, --texel-density, --screen-size\n");
        return kExitBadInput;
    }
    if (!a.ocio.empty()) {
        try {
            eval::ColorConfig::set_process(eval::ColorConfig::load(a.ocio));
        } catch (const std::exception& e) {
            std::fprintf(stderr, "%s\n", e.what());
            return kExitBadInput;
        }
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
    std::vector<bake::BakeTarget> targets = bake::closure_argument_targets(*m, m->root);
    if (!a.only.empty()) {
        std::vector<bake::BakeTarget> keep;
        for (const auto& t : targets)
            if (std::find(a.only.begin(), a.only.end(), t.name) != a.only.end()) keep.push_back(t);
        for (const std::string& n : a.only)
            if (std::none_of(keep.begin(), keep.end(), [&](const auto& t) { return t.name == n; })) {
                std::fprintf(stderr, "closure-lod bake: error: no closure argument named '%s' (see --list)\n", n.c_str());
                return kExitBadInput;
            }
        targets = keep;
    }
    if (a.list) {
        for (const auto& t : targets) std::printf("%s\n", t.name.c_str());
        return kExitOk;
    }
    o.out_dir = a.out_dir;
    o.material_name = !a.name.empty() ? a.name : (m->name.empty() ? std::string("material") : m->name);
    o.source_label = m->source_path;
    o.mesh_path = a.mesh;
    o.planar = a.planar;
    o.resolution = a.res;
    o.texel_density = a.density;
    o.screen_size = a.screen;
    o.max_resolution = a.max_res;
    o.spp = a.spp;
    o.padding = a.padding;
    o.mipmap = a.mipmap;
    o.threads = a.threads;
    o.compile.sources = &sm;
    o.compile.texture_roots = a.roots;
    if (o.compile.texture_roots.empty() && !a.file.empty()) {
        std::string dir = std::filesystem::path(a.file).parent_path().string();
        o.compile.texture_roots = {dir.empty() ? "." : dir, "."};
    }
    bake::BakeResult r;
    try {
        r = bake::bake(*m, targets, o);
    } catch (const bake::BakeError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return e.io() ? kExitFailure : kExitBadInput;
    } catch (const std::runtime_error& e) {  // a texture that fails while baking
        std::fprintf(stderr, "%s\n", e.what());
        return kExitFailure;
    }
    std::fputs(r.summary.report().c_str(), stderr);
    bake::apply_substitutions(*m, r);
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
        app.add_option("--bake", a->out_dir, "Folder for the baked textures")->required();
        app.add_option("-o,--output", a->out, "Write the baked material's OSL here (default: stdout)");
        app.add_option("--mesh", a->mesh, "OBJ mesh: UDIM tiles, P and N per texel, texel density");
        app.add_flag("--planar", a->planar, "Without a mesh, bake P/N-dependent arguments on the plane P = (u, v, 0)");
        app.add_option("--res", a->res, "Texture resolution (square)");
        app.add_option("--texel-density", a->density, "Texels per world unit (needs --mesh); power of two");
        app.add_option("--screen-size", a->screen, "Pixels across the object on screen; power of two");
        app.add_option("--max-res", a->max_res, "Refuse resolutions above this (default 8192)");
        app.add_option("--spp", a->spp, "Samples per texel, stratified (rounded to a square)");
        app.add_option("--padding", a->padding, "Texels of chart dilation for mesh bakes (default 4)");
        app.add_option("--compression", a->compression, "EXR compression: zip (default), piz, none");
        app.add_option("--format", a->format, "Pixel format: auto (half unless the range needs float), half, float");
        app.add_flag("--mipmap", a->mipmap, "Write tiled, MIP-mapped textures (OIIO make_texture)");
        app.add_option("--ocio", a->ocio, "OpenColorIO config (default: $OCIO, else the built-in config)");
        app.add_option("--texture-root", a->roots, "Folder texture() names may resolve in (repeatable; no ../ escape)");
        app.add_option("--threads", a->threads, "Worker threads (default: all cores)");
        app.add_option("--name", a->name, "File prefix (default: the shader name)");
        app.add_option("--only", a->only, "Bake only these arguments (names as --list prints them)");
        app.add_flag("--list", a->list, "List the bakeable closure arguments and exit");
        return [a] { return run_bake(*a); };
    }}};

}  // namespace

}  // namespace cl::cli
