#include "render/renderer.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <xmmintrin.h>
#include <pmmintrin.h>

#include <chrono>

#include "core/progress.h"
#include "render/camera.h"

namespace cl::render {

ImageRgb render(const World& world, const RenderOptions& opt, RenderStats* stats) {
    const Scene& scene = world.scene();
    const int width = opt.width > 0 ? opt.width : scene.film.width;
    const int height = opt.height > 0 ? opt.height : scene.film.height;
    const int spp = opt.spp > 0 ? opt.spp : scene.film.spp;
    const int threads = opt.threads > 0 ? opt.threads : tbb::info::default_concurrency();
    const uint64_t seed = mix64(scene.integrator.seed * 0x632be59bd9b4e019ull + opt.seed);
    int x0 = 0, y0 = 0, x1 = width, y1 = height;
    if (opt.crop_x1 > 0) {
        x0 = std::clamp(opt.crop_x0, 0, width);
        x1 = std::clamp(opt.crop_x1, x0, width);
        y0 = std::clamp(opt.crop_y0, 0, height);
        y1 = std::clamp(opt.crop_y1, y0, height);
    }
    Camera camera(scene.camera, width, height);
    IntegratorSettings settings{scene.integrator.max_depth, scene.integrator.rr_depth};

    constexpr int kTile = 16;
    const int tiles_x = (x1 - x0 + kTile - 1) / kTile, tiles_y = (y1 - y0 + kTile - 1) / kTile;
    ImageRgb img(width, height);
    tbb::enumerable_thread_specific<TraceContext> contexts;
    Progress progress("render", size_t(tiles_x) * size_t(tiles_y));
    auto start = std::chrono::steady_clock::now();

    tbb::task_arena arena(threads);
    arena.execute([&] {
        tbb::parallel_for(0, tiles_x * tiles_y, [&](int tile) {
            // Denormals are flushed in every thread that traces (Embree's advice).
            _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
            _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
            TraceContext& ctx = contexts.local();
            int tx = x0 + (tile % tiles_x) * kTile, ty = y0 + (tile / tiles_x) * kTile;
            for (int y = ty; y < std::min(ty + kTile, y1); ++y)
                for (int x = tx; x < std::min(tx + kTile, x1); ++x) {
                    Rng rng = Rng::for_pixel(seed, uint64_t(y) * uint64_t(width) + uint64_t(x));
                    double acc[3] = {0, 0, 0};
                    for (int s = 0; s < spp; ++s) {
                        float fx = float(x) + rng.next(), fy = float(y) + rng.next();
                        Rgb l = trace_path(world, settings, camera.eye(), camera.direction(fx, fy), rng, ctx);
                        acc[0] += l.x;
                        acc[1] += l.y;
                        acc[2] += l.z;
                    }
                    img.set(x, y, Rgb(float(acc[0] / spp), float(acc[1] / spp), float(acc[2] / spp)));
                }
            if (opt.progress) progress.advance();
        });
    });
    progress.finish();
    if (stats) {
        *stats = RenderStats{};
        stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        stats->samples = uint64_t(x1 - x0) * uint64_t(y1 - y0) * uint64_t(spp);
        for (const TraceContext& c : contexts) {
            stats->rays += c.rays;
            stats->lobe_evals += c.lobe_evals;
            stats->guarded += c.guarded;
        }
        for (size_t i = 0; i < scene.objects.size(); ++i) stats->nonfinite_args += world.plan(uint32_t(i)).nonfinite_count();
        stats->threads = threads;
    }
    return img;
}

}  // namespace cl::render
