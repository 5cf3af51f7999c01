#pragma once
// Unidirectional path tracing with next-event estimation and BSDF sampling combined
// by the power heuristic, and Russian roulette: the integrator of the reference
// README 1.7 (Mitsuba's "path").
//  - max_depth = the maximum number of path segments from the camera: emission found
//    by segment k counts iff k <= max_depth; light sampled at the vertex ending
//    segment k counts iff k + 1 <= max_depth.
//  - One light sample per vertex (emitter chosen uniformly; area lights by area, the
//    environment by its importance map); none when only delta lobes can be chosen.
//  - Russian roulette from the rr_depth-th interaction on, continuation probability
//    min(0.95, max_rgb(throughput) * eta^2).
//  - Emitters are visible to camera rays. Rays leave a surface offset along its
//    geometric normal, on the side they travel to.
//  - Transparent lobes (cutouts, opacity) are no scattering vertex: a shadow ray passes
//    such surfaces with their transparent weight, and a path sampled through one keeps
//    the MIS state (pdf, distance) of the vertex before it.
#include <cstdint>

#include "render/bsdf.h"
#include "render/closure_plan.h"
#include "render/rng.h"
#include "render/world.h"

namespace cl::render {

// Per-thread state of the integrator: shading scratch and counters.
struct TraceContext {
    ShadeScratch scratch;
    Bsdf bsdf, light_bsdf, shadow_bsdf;
    uint64_t rays = 0;
    uint64_t lobe_evals = 0;  // lobes evaluated by Bsdf::eval and Bsdf::sample (each visits every lobe)
    uint64_t guarded = 0;  // NaN / Inf / negative sample values replaced by 0
};

struct IntegratorSettings {
    int max_depth = 64;
    int rr_depth = 5;
};

// What reaches o + tmax d from o: 1 if nothing is hit, 0 at an opaque surface, the
// product of the transparent weights of the surfaces passed otherwise.
Rgb shadow_transmittance(const World& world, Vec3 o, Vec3 d, float tmax, TraceContext& ctx);

// Radiance arriving at `origin` from direction `dir` (one path sample).
Rgb trace_path(const World& world, const IntegratorSettings& settings, Vec3 origin, Vec3 dir, Rng& rng,
               TraceContext& ctx);

}  // namespace cl::render
