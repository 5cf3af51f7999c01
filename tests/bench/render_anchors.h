#pragma once
// The two speed anchors of issue #5, measured on the scene being benchmarked rather than
// quoted: raw Embree on incoherent single rays, and a minimal diffuse path tracer of 3
// segments. Both run on a task arena of the requested thread count and report rates per
// CPU-second times the threads (the rate on an otherwise idle machine), like bench_render.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <xmmintrin.h>
#include <pmmintrin.h>

#include <ctime>
#include <limits>
#include <utility>
#include <vector>

#include "render/camera.h"
#include "render/rng.h"
#include "render/sampling.h"
#include "render/world.h"

namespace cl::bench {

inline double process_cpu_seconds() {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

struct AnchorRate {
    double per_cpu_second = 0;  // rays or paths per CPU-second x threads; 0: not measurable
    double checksum = 0;        // keeps the work observable (and shows it is the same work)
};

// Runs body(chunk) for chunks [0, chunks) on `threads` threads with FTZ/DAZ set, as the
// renderer does; returns the CPU seconds spent.
template <class Body>
double run_on_threads(int threads, int chunks, Body&& body) {
    tbb::task_arena arena(threads);
    double c0 = process_cpu_seconds();
    arena.execute([&] {
        tbb::parallel_for(0, chunks, [&](int c) {
            _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
            _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
            body(c);
        });
    });
    return process_cpu_seconds() - c0;
}

// One path of the minimal diffuse path tracer below: a jittered camera ray through
// film position (fx, fy), then cosine-sampled bounces off every surface as a grey diffuse
// of albedo 0.5, at most 3 segments, escaping rays picking up the scene's environment. No
// light sampling, no materials, no Russian roulette: the least a path tracer does per
// path on this scene. Each traced ray is passed to on_ray(origin, dir) first.
template <class OnRay>
render::Rgb minimal_path(const render::World& world, const render::Camera& camera, float fx, float fy,
                         render::Rng& rng, OnRay&& on_ray) {
    using render::Vec3;
    Vec3 o = camera.eye(), d = camera.direction(fx, fy);
    render::Rgb beta(1.0f), L(0.0f);
    for (int segment = 0; segment < 3; ++segment) {
        on_ray(o, d);
        render::Hit hit;
        if (!world.intersect(o, d, std::numeric_limits<float>::infinity(), hit)) {
            L += beta * world.environment().eval(d);
            break;
        }
        if (segment == 2) break;  // the third segment's hit ends the path
        render::ShadingPoint sp = world.shading_point(hit, d);
        Vec3 n = dot(sp.N, d) < 0 ? sp.N : -sp.N, ng = dot(sp.Ng, d) < 0 ? sp.Ng : -sp.Ng;
        d = render::Frame(n).to_world(render::sample_cosine_hemisphere(rng.next(), rng.next()));
        o = sp.P + ng * 1e-4f;
        beta *= 0.5f;
    }
    return L;
}

// The minimal diffuse path tracer over the scene's film at `spp` samples per pixel.
inline AnchorRate minimal_path_rate(const render::World& world, int threads, int spp) {
    const render::Scene& scene = world.scene();
    const int width = scene.film.width, height = scene.film.height;
    const render::Camera camera(scene.camera, width, height);
    std::vector<double> sums(size_t(height), 0.0);
    double cpu = run_on_threads(threads, height, [&](int y) {
        double sum = 0;
        for (int x = 0; x < width; ++x) {
            render::Rng rng = render::Rng::for_pixel(7, uint64_t(y) * uint64_t(width) + uint64_t(x));
            for (int s = 0; s < spp; ++s) {
                render::Rgb L = minimal_path(world, camera, float(x) + rng.next(), float(y) + rng.next(), rng,
                                             [](render::Vec3, render::Vec3) {});
                sum += double(L.x + L.y + L.z);
            }
        }
        sums[size_t(y)] = sum;
    });
    AnchorRate out;
    for (double s : sums) out.checksum += s;
    out.per_cpu_second = double(width) * double(height) * double(spp) / cpu * threads;
    return out;
}

// Raw Embree on incoherent single rays of this scene: the rays of the minimal path tracer
// (one sample per pixel of the film), recorded before the clock starts and shuffled so
// that consecutive rays are unrelated, then each traced alone (rtcIntersect1, no distance
// limit). Empty scenes (no triangle) give 0.
struct IncoherentRays {
    std::vector<render::Vec3> origins, dirs;
};

inline IncoherentRays record_incoherent_rays(const render::World& world) {
    IncoherentRays rays;
    if (world.triangle_count() == 0) return rays;
    const render::Scene& scene = world.scene();
    const int width = scene.film.width, height = scene.film.height;
    const render::Camera camera(scene.camera, width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            render::Rng rng = render::Rng::for_pixel(11, uint64_t(y) * uint64_t(width) + uint64_t(x));
            minimal_path(world, camera, float(x) + rng.next(), float(y) + rng.next(), rng,
                         [&](render::Vec3 o, render::Vec3 d) {
                             rays.origins.push_back(o);
                             rays.dirs.push_back(d);
                         });
        }
    render::Rng shuffle(3, 5);  // Fisher-Yates with a fixed seed: the same rays every run
    for (size_t i = rays.origins.size(); i > 1; --i) {
        size_t j = size_t(shuffle.next_u32()) % i;
        std::swap(rays.origins[i - 1], rays.origins[j]);
        std::swap(rays.dirs[i - 1], rays.dirs[j]);
    }
    return rays;
}

inline AnchorRate raw_embree_rate(const render::World& world, const IncoherentRays& rays, int threads) {
    const size_t n = rays.origins.size();
    if (n == 0) return {};
    constexpr size_t kChunk = 4096;
    const int chunks = int((n + kChunk - 1) / kChunk);
    std::vector<double> sums(size_t(chunks), 0.0);
    double cpu = run_on_threads(threads, chunks, [&](int c) {
        double sum = 0;
        for (size_t i = size_t(c) * kChunk, end = std::min(n, i + kChunk); i < end; ++i) {
            render::Hit hit;
            if (world.intersect(rays.origins[i], rays.dirs[i], std::numeric_limits<float>::infinity(), hit))
                sum += hit.t;
        }
        sums[size_t(c)] = sum;
    });
    AnchorRate out;
    for (double s : sums) out.checksum += s;
    out.per_cpu_second = double(n) / cpu * threads;
    return out;
}

}  // namespace cl::bench
