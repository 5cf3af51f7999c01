// closure-lod render SCENE.json -o OUT.exr [--spp N] [--width W --height H] [--threads N] [--png P]
#include <fmt/format.h>

#include <cstdio>

#include "cli/command.h"
#include "render/material_loader.h"
#include "render/renderer.h"
#include "render/scene.h"

namespace cl::cli {
namespace {

struct RenderArgs {
    std::string scene, out, png;
    int spp = 0, width = 0, height = 0, threads = 0;
    uint64_t seed = 0;
};

int run_render(const RenderArgs& a) {
    SourceManager sm;
    Diagnostics diag(sm);
    auto scene = render::load_scene(a.scene, render::load_material_with_frontend, sm, diag);
    diag.print(stderr);
    if (!scene) return kExitBadInput;
    for (size_t i = 0; i < scene->objects.size(); ++i)
        for (const std::string& n : scene->objects[i].material->notes)
            std::fprintf(stderr, "%s: note: object '%s': %s\n", a.scene.c_str(), scene->objects[i].name.c_str(), n.c_str());
    render::RenderOptions opt;
    opt.spp = a.spp;
    opt.threads = a.threads;
    opt.seed = a.seed;
    // One of --width / --height keeps the film's aspect ratio.
    opt.width = a.width;
    opt.height = a.height;
    if (a.width > 0 && a.height == 0) opt.height = std::max(1, int(std::lround(double(a.width) * scene->film.height / scene->film.width)));
    if (a.height > 0 && a.width == 0) opt.width = std::max(1, int(std::lround(double(a.height) * scene->film.width / scene->film.height)));
    std::unique_ptr<render::World> world;
    try {
        world = std::make_unique<render::World>(*scene, eval::CompileOptions{});
    } catch (const render::MaterialError& e) {
        // The error is located in the material's source (an inline expression is "<expr>");
        // the note says which object of the scene file it belongs to.
        std::fprintf(stderr, "%s\n", e.what());
        diag.clear();  // the load diagnostics are printed already
        diag.note(e.material_loc, "in the material of object '{}'", e.object_name);
        diag.print(stderr);
        return kExitBadInput;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: error: %s\n", a.scene.c_str(), e.what());
        return kExitBadInput;
    }
    for (size_t i = 0; i < scene->objects.size(); ++i)
        for (const std::string& n : world->plan(uint32_t(i)).notes())
            std::fprintf(stderr, "%s: note: object '%s': %s\n", a.scene.c_str(), scene->objects[i].name.c_str(), n.c_str());
    render::RenderStats stats;
    render::ImageRgb img = render::render(*world, opt, &stats);
    std::string err = render::write_exr(a.out, img);
    if (!err.empty()) {
        std::fprintf(stderr, "closure-lod: error: %s\n", err.c_str());
        return kExitFailure;
    }
    if (!a.png.empty()) {
        err = render::write_png_preview(a.png, img);
        if (!err.empty()) {
            std::fprintf(stderr, "closure-lod: error: %s\n", err.c_str());
            return kExitFailure;
        }
    }
    std::printf("%s: %dx%d, %llu samples in %.2f s on %d threads: %.2f M samples/s, %.2f M rays/s\n", a.out.c_str(),
                img.width, img.height, (unsigned long long)stats.samples, stats.seconds, stats.threads,
                stats.samples / stats.seconds * 1e-6, stats.rays / stats.seconds * 1e-6);
    if (stats.guarded || stats.nonfinite_args)
        std::printf("guarded: %llu sample values (NaN/Inf/negative), %zu non-finite material values\n",
                    (unsigned long long)stats.guarded, stats.nonfinite_args);
    return kExitOk;
}

Registration reg{Command{
    "render", "Render a scene file (JSON) to a float EXR with the reference path tracer",
    [](CLI::App& app) -> std::function<int()> {
        auto a = std::make_shared<RenderArgs>();
        app.add_option("scene", a->scene, "Scene file (JSON)")->required();
        app.add_option("-o,--output", a->out, "Output EXR (float RGB)")->required();
        app.add_option("--spp", a->spp, "Samples per pixel (default: the scene's film)")->check(CLI::Range(1, 1 << 24));
        app.add_option("--width", a->width, "Film width (default: the scene's)")->check(CLI::Range(1, 65536));
        app.add_option("--height", a->height, "Film height (default: the scene's)")->check(CLI::Range(1, 65536));
        app.add_option("--threads", a->threads, "Threads (default: all cores)")->check(CLI::Range(1, 1024));
        app.add_option("--seed", a->seed, "Seed mixed into the per-pixel random streams");
        app.add_option("--png", a->png, "Also write an sRGB PNG preview (OCIO display transform)");
        return [a] { return run_render(*a); };
    }}};

}  // namespace
}  // namespace cl::cli
