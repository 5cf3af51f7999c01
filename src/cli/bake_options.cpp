#include "cli/bake_options.h"

#include <cstdio>
#include <filesystem>

#include "bake/material_bake.h"
#include "eval/color.h"

namespace cl::cli {

void add_bake_options(CLI::App& app, BakeCliArgs& a, bool bake_required) {
    auto* bake = app.add_option("--bake", a.out_dir, "Folder for the baked textures");
    if (bake_required) bake->required();
    app.add_option("--mesh", a.mesh, "OBJ mesh: UDIM tiles, P and N per texel, texel density");
    app.add_flag("--planar", a.planar, "Without a mesh, bake P/N-dependent arguments on the plane P = (u, v, 0)");
    app.add_option("--res", a.res, "Texture resolution (square)");
    app.add_option("--texel-density", a.density, "Texels per world unit (needs --mesh); power of two");
    app.add_option("--screen-size", a.screen, "Pixels across the object on screen; power of two");
    app.add_option("--max-res", a.max_res, "Refuse resolutions above this (default 8192)");
    app.add_option("--spp", a.spp, "Samples per texel, stratified (rounded to a square)");
    app.add_option("--padding", a.padding, "Texels of chart dilation for mesh bakes (default 4)");
    app.add_option("--compression", a.compression, "EXR compression: zip (default), piz, none");
    app.add_option("--format", a.format, "Pixel format: auto (half unless the range needs float), half, float");
    app.add_flag("--mipmap", a.mipmap, "Write tiled, MIP-mapped textures (OIIO make_texture)");
    app.add_option("--ocio", a.ocio, "OpenColorIO config (default: $OCIO, else the built-in config)");
    app.add_option("--texture-root", a.roots, "Folder texture() names may resolve in (repeatable; no ../ escape)");
    app.add_option("--threads", a.threads, "Worker threads (default: all cores)");
    app.add_option("--name", a.name, "File prefix (default: the shader name)");
    app.add_option("--only", a.only, "Bake only these arguments (names as --list prints them)");
    app.add_flag("--list", a.list, "List the bakeable closure arguments and exit");
}

int make_bake_options(const Material& m, const SourceManager& sm, const std::string& file, const BakeCliArgs& a,
                      const char* command, bake::BakeOptions& o) {
    if (!bake::compression_from_name(a.compression, o.compression)) {
        std::fprintf(stderr, "closure-lod %s: error: --compression must be zip, piz or none (got '%s')\n", command,
                     a.compression.c_str());
        return kExitBadInput;
    }
    if (!bake::format_from_name(a.format, o.format)) {
        std::fprintf(stderr, "closure-lod %s: error: --format must be auto, half or float (got '%s')\n", command,
                     a.format.c_str());
        return kExitBadInput;
    }
    if ((a.res > 0) + (a.density > 0) + (a.screen > 0) > 1) {
        std::fprintf(stderr, "closure-lod %s: error: give one of --res, --texel-density, --screen-size\n", command);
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
    o.out_dir = a.out_dir;
    o.material_name = !a.name.empty() ? a.name : (m.name.empty() ? std::string("material") : m.name);
    o.source_label = m.source_path;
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
    if (o.compile.texture_roots.empty() && !file.empty()) {
        std::string dir = std::filesystem::path(file).parent_path().string();
        o.compile.texture_roots = {dir.empty() ? "." : dir, "."};
    }
    return kExitOk;
}

int bake_for_cli(Material& m, const SourceManager& sm, const std::string& file, const BakeCliArgs& a,
                 const char* command) {
    bake::BakeOptions o;
    if (int rc = make_bake_options(m, sm, file, a, command, o); rc != kExitOk) return rc;
    if (a.list) {
        for (const std::string& n : bake::bakeable_arguments(m)) std::printf("%s\n", n.c_str());
        return kExitOk;
    }
    return run_bake_step([&] {
        const bake::BakeResult r = bake::bake_material(m, o, a.only);
        std::fputs(r.summary.report().c_str(), stderr);
    });
}

int run_bake_step(const std::function<void()>& step) {
    try {
        step();
    } catch (const bake::BakeError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return e.io() ? kExitFailure : kExitBadInput;
    } catch (const std::runtime_error& e) {  // a texture that fails while baking
        std::fprintf(stderr, "%s\n", e.what());
        return kExitFailure;
    }
    return kExitOk;
}

nlohmann::ordered_json bake_summary_json(const bake::BakeSummary& b) {
    nlohmann::ordered_json j;
    j["resolution"] = b.resolution;
    j["resolution_reason"] = b.resolution_reason;
    j["nonfinite"] = b.nonfinite;
    j["textures"] = nlohmann::ordered_json::array();
    for (const bake::BakedTexture& t : b.textures)
        j["textures"].push_back({{"name", t.name}, {"path", t.path}, {"files", t.files}, {"width", t.width},
                                 {"height", t.height}, {"channels", t.channels}, {"float", t.is_float},
                                 {"variation", t.variation}});
    j["constants"] = nlohmann::ordered_json::array();
    for (const bake::FoldedConstant& c : b.constants) j["constants"].push_back(c.name);
    j["kept"] = b.kept;
    return j;
}

}  // namespace cl::cli
