#include "render/renderer.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <xmmintrin.h>
#include <pmmintrin.h>

#include <algorithm>
#include <chrono>

#include "core/progress.h"
#include "render/camera.h"

namespace cl::render {
namespace {

// A block of kBlock x kBlock pixels runs one path per pixel at a time, in lock step,
// so that each step's rays go to Embree as full packets: the camera rays of the pixels
// that start a sample as coherent packets, then the other rays, then the shadow rays.
// Eight packets' worth of pixels keep the packets full while paths end at different
// steps. A pixel starts its next sample when its path ends. Each step runs as stages
// over the block's lanes: the rays are traced, the hits become shading points, the
// roots of the plans that vary are evaluated in one batch per object hit (one
// evaluator run over those lanes), each path takes its hit (emission, light sample,
// BSDF sample), the shadow rays are traced, and the paths that ended start their next
// samples, whose camera rays are made over SIMD lanes. Each pixel keeps its
// own RNG stream, drawn in the order of a pixel-by-pixel loop (jitter, then the path,
// sample after sample), and sums its samples in order: the image does not depend on
// how pixels are grouped or spread over threads.
constexpr int kBlock = 8;
constexpr int kLanes = kBlock * kBlock;
constexpr int kPacket = World::kPacketSize;

struct BlockJob {
    const World& world;
    const IntegratorSettings& settings;
    const Camera& camera;
    uint64_t seed;
    int width, spp;
};

struct Lane {
    PathState path;
    Rng rng;
    int x = 0, y = 0, samples = 0;  // samples started
    double acc[3] = {0, 0, 0};
    bool camera = true;  // the path's next ray is a camera ray
    bool done = false;   // all samples taken
};

// The next sample of lanes[list[k]], k < n: each lane draws its jitter, then the camera
// rays are made together (Camera::directions).
void start_samples(const BlockJob& job, Lane* lanes, const int* list, int n) {
    alignas(64) float fx[kLanes] = {}, fy[kLanes] = {};  // zeroed: GCC cannot see that directions() reads only [0, n)
    Vec3 dirs[kLanes];
    for (int k = 0; k < n; ++k) {
        Lane& l = lanes[list[k]];
        fx[k] = float(l.x) + l.rng.next();
        fy[k] = float(l.y) + l.rng.next();
    }
    job.camera.directions(fx, fy, n, dirs);
    for (int k = 0; k < n; ++k) {
        Lane& l = lanes[list[k]];
        start_path(l.path, job.camera.eye(), dirs[k]);
        l.camera = true;
        ++l.samples;
    }
}

// The roots of every hit whose plan varies: the hits of one object are evaluated in
// one batch (ClosurePlan::evaluate_roots), into ctx.lane_roots. roots[k] is hit k's
// (of hits and sps); null where the plan needs none.
void evaluate_lane_roots(const World& world, int n_hit, const Hit* hits, const ShadingPoint* sps,
                         const float** roots, TraceContext& ctx) {
    if (!world.has_varying_plan()) {  // no plan needs roots: skip the per-hit look-ups
        std::fill(roots, roots + n_hit, nullptr);
        return;
    }
    // order[]: the hits to evaluate, sorted by object; object_of[j] is order[j]'s object
    // (kept beside it, so the sort and the grouping read no Hit).
    int order[kLanes], n_var = 0;
    uint32_t object_of[kLanes];
    size_t total = 0;
    // The last object's root_floats() (a call): a step's hits are mostly on few objects.
    uint32_t last_object = Hit::kMiss;
    size_t last_floats = 0;
    for (int k = 0; k < n_hit; ++k) {
        roots[k] = nullptr;
        const uint32_t object = hits[k].object;
        if (object != last_object) {
            last_object = object;
            last_floats = world.plan(last_object).root_floats();
        }
        const size_t floats = last_floats;
        if (floats == 0) continue;
        total += floats;
        // Insertion by object, stable: hits of one object stay in step order.
        int j = n_var++;
        for (; j > 0 && object_of[j - 1] > object; --j) order[j] = order[j - 1], object_of[j] = object_of[j - 1];
        order[j] = k;
        object_of[j] = object;
    }
    if (n_var == 0) return;
    if (ctx.lane_roots.size() < total) ctx.lane_roots.resize(total);
    float* out = ctx.lane_roots.data();
    const ShadingPoint* points[kLanes];
    for (int begin = 0; begin < n_var;) {
        const uint32_t object = object_of[begin];
        int end = begin;
        while (end < n_var && object_of[end] == object) ++end;
        const ClosurePlan& plan = world.plan(object);
        const size_t stride = plan.root_floats();
        for (int k = begin; k < end; ++k) {
            points[k - begin] = &sps[order[k]];
            roots[order[k]] = out + size_t(k - begin) * stride;
        }
        plan.evaluate_roots(points, size_t(end - begin), ctx.scratch, out);
        out += size_t(end - begin) * stride;
        begin = end;
    }
}

void render_block(const BlockJob& job, int bx0, int by0, int bx1, int by1, TraceContext& ctx, ImageRgb& img) {
    const World& world = job.world;
    const int bw = bx1 - bx0, n = bw * (by1 - by0);
    Lane lanes[kLanes];
    int active[kLanes], n_active = 0;
    for (int i = 0; i < n; ++i) {
        Lane& l = lanes[i];
        l.x = bx0 + i % bw;
        l.y = by0 + i / bw;
        l.rng = Rng::for_pixel(job.seed, uint64_t(l.y) * uint64_t(job.width) + uint64_t(l.x));
        if (job.spp > 0) active[n_active++] = i;
    }
    start_samples(job, lanes, active, n_active);
    // The rays of one step, compacted into slots: the camera rays (one origin) in
    // [0, n_camera), the others in [kLanes, kLanes + n_other); slot k is lane[k]'s and
    // found[k] its hit. The stages after the trace run over the slots in that order
    // (each path's result does not depend on the order), so the hits are not copied
    // back into lane order.
    Vec3 origins[2 * kLanes], dirs[2 * kLanes];
    float tmax[kLanes];
    Hit found[2 * kLanes];
    bool blocked[kLanes];
    int lane[2 * kLanes], index[kLanes], ended[kLanes];
    // The step's hits in slot order (misses left out), their shading points and root values.
    Hit hit_list[kLanes];
    ShadingPoint sps[kLanes];
    const float* roots[kLanes];
    const ShadingPoint no_point;  // what a miss passes (unread)
    while (n_active > 0) {
        // One pass over the lanes sorts their rays, each group in lane order.
        int n_camera = 0, n_other = 0;
        for (int a = 0; a < n_active; ++a) {
            const int i = active[a];
            Lane& l = lanes[i];
            if (l.camera) {
                l.camera = false;
                lane[n_camera] = i;
                dirs[n_camera++] = l.path.dir;
            } else {
                lane[kLanes + n_other] = i;
                origins[kLanes + n_other] = l.path.origin;
                dirs[kLanes + n_other++] = l.path.dir;
            }
        }
        for (int k = 0; k < n_camera; k += kPacket)
            world.intersect_coherent(job.camera.eye(), dirs + k, std::min(kPacket, n_camera - k), found + k);
        for (int k = kLanes; k < kLanes + n_other; k += kPacket)
            world.intersect_packet(origins + k, dirs + k, std::min(kPacket, kLanes + n_other - k), found + k);
        // Both slot ranges, in order, through f(slot).
        auto for_each_slot = [&](auto&& f) {
            for (int k = 0; k < n_camera; ++k) f(k);
            for (int k = kLanes; k < kLanes + n_other; ++k) f(k);
        };
        // The hits' shading points, then the roots of the varying plans, object by
        // object in one batch each; then each path takes its hit.
        // (Shading points over SIMD lanes were tried: gathering the triangle data into
        // lane arrays cost more than the arithmetic it saves.)
        int n_hit = 0;
        for_each_slot([&](int k) {
            if (found[k].object == Hit::kMiss) return;
            hit_list[n_hit] = found[k];
            world.shading_point(found[k], dirs[k], sps[n_hit++]);
        });
        evaluate_lane_roots(world, n_hit, hit_list, sps, roots, ctx);
        int m = 0, n_ended = 0, h = 0;
        for_each_slot([&](int k) {
            const int i = lane[k];
            Lane& l = lanes[i];
            const bool hit = found[k].object != Hit::kMiss;
            const ShadingPoint& sp = hit ? sps[h] : no_point;
            const float* r = hit ? roots[h] : nullptr;
            h += hit;
            if (!advance_path(world, job.settings, l.path, found[k], sp, r, l.rng, ctx)) ended[n_ended++] = i;
            if (!l.path.shadow_pending) return;
            index[m] = i;
            origins[m] = l.path.shadow_origin;
            dirs[m] = l.path.shadow_dir;
            tmax[m++] = l.path.shadow_tmax;
        });
        for (int k = 0; k < m; k += kPacket)
            world.occluded_packet(origins + k, dirs + k, tmax + k, std::min(kPacket, m - k), blocked + k);
        for (int k = 0; k < m; ++k) resolve_shadow(lanes[index[k]].path, blocked[k]);
        // The paths that ended add their radiance and start their next samples; a lane
        // with all its samples done leaves the active list.
        int n_new = 0, n_done = 0;
        for (int e = 0; e < n_ended; ++e) {
            const int i = ended[e];
            Lane& l = lanes[i];
            Rgb L = finish_path(l.path, ctx);
            l.acc[0] += L.x;
            l.acc[1] += L.y;
            l.acc[2] += L.z;
            if (l.samples == job.spp) {
                l.done = true;
                ++n_done;
            } else {
                index[n_new++] = i;
            }
        }
        if (n_done > 0) {
            int still = 0;
            for (int a = 0; a < n_active; ++a)
                if (!lanes[active[a]].done) active[still++] = active[a];
            n_active = still;
        }
        start_samples(job, lanes, index, n_new);
    }
    for (int i = 0; i < n; ++i) {
        const Lane& l = lanes[i];
        double count = double(std::max(job.spp, 1));
        img.set(l.x, l.y, Rgb(float(l.acc[0] / count), float(l.acc[1] / count), float(l.acc[2] / count)));
    }
}

// The same pixel, ray by ray.
void render_pixel(const BlockJob& job, int x, int y, TraceContext& ctx, ImageRgb& img) {
    Rng rng = Rng::for_pixel(job.seed, uint64_t(y) * uint64_t(job.width) + uint64_t(x));
    double acc[3] = {0, 0, 0};
    for (int s = 0; s < job.spp; ++s) {
        float fx = float(x) + rng.next(), fy = float(y) + rng.next();
        Rgb l = trace_path(job.world, job.settings, job.camera.eye(), job.camera.direction(fx, fy), rng, ctx);
        acc[0] += l.x;
        acc[1] += l.y;
        acc[2] += l.z;
    }
    double count = double(std::max(job.spp, 1));
    img.set(x, y, Rgb(float(acc[0] / count), float(acc[1] / count), float(acc[2] / count)));
}

}  // namespace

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
    const BlockJob block{world, settings, camera, seed, width, spp};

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
            int tx1 = std::min(tx + kTile, x1), ty1 = std::min(ty + kTile, y1);
            if (opt.ray_by_ray) {
                for (int y = ty; y < ty1; ++y)
                    for (int x = tx; x < tx1; ++x) render_pixel(block, x, y, ctx, img);
            } else {
                for (int by = ty; by < ty1; by += kBlock)
                    for (int bx = tx; bx < tx1; bx += kBlock)
                        render_block(block, bx, by, std::min(bx + kBlock, tx1), std::min(by + kBlock, ty1), ctx, img);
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
