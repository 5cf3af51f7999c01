// Fuzzes the scene loader (JSON, shapes, materials, lights, environment) and a tiny
// render of whatever loads. Any crash, hang or sanitizer report is a bug; diagnostics
// and the located errors World throws for bad materials are the expected outcome for
// garbage, and no pixel of an image may be NaN, Inf or negative.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <exception>

#include "eval/texture.h"
#include "fuzz_input.h"
#include "render/material_loader.h"
#include "render/renderer.h"

// OpenImageIO 2.4's TextureSystem::destroy deletes its implementation (184 bytes) through
// the interface type (1 byte), which ASan reports as new-delete-type-mismatch when the
// process-wide texture cache is destroyed at exit: a bug of the library, not of a run.
// The cache is made first and an exit handler registered after it, so the handler runs
// before the cache's destructor and ends the process there; every run is still checked.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
    cl::eval::TextureCache::process();
    std::atexit([] { std::_Exit(0); });
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    cl::SourceManager sm;
    cl::Diagnostics diag(sm);
    auto scene = cl::render::load_scene(fuzz_input_file(data, size, ".json"), cl::render::load_material_with_frontend,
                                        sm, diag);
    if (!scene) return 0;
    std::unique_ptr<cl::render::World> world;
    try {
        world = std::make_unique<cl::render::World>(*scene, cl::eval::CompileOptions{});
    } catch (const std::exception&) {
        return 0;  // a located material error, as closure-lod render reports it
    }
    // A few pixels and samples: the paths, not the film, are what is tested.
    cl::render::RenderOptions opt;
    opt.width = 4;
    opt.height = 3;
    opt.spp = 2;
    opt.threads = 1;
    opt.progress = false;
    const cl::render::ImageRgb img = cl::render::render(*world, opt);
    for (float v : img.data)
        if (!(v >= 0) || !std::isfinite(v)) __builtin_trap();
    return 0;
}
