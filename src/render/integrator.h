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
//  - Participating media (medium.h, medium_stack.h): a path tracks the media it is in.
//    In a medium, the distance to the next scattering is sampled by the single-sample
//    MIS over channels before the surface the ray found is taken; a scattering point is
//    a vertex like a surface hit (light sample with shadow rays that multiply the
//    transmittance of the media they cross, phase sampling, power-heuristic MIS, max
//    depth and Russian roulette as above). The boundary of a medium whose surface
//    closures give no lobe is index-matched: rays pass it straight, as a transparent
//    surface, with no vertex (Mitsuba's "null" BSDF).
#include <cstdint>
#include <vector>

#include "render/bsdf.h"
#include "render/closure_plan.h"
#include "render/medium_stack.h"
#include "render/rng.h"
#include "render/world.h"

namespace cl::render {

// Per-thread state of the integrator: shading scratch and counters.
struct TraceContext {
    ShadeScratch scratch;
    Bsdf bsdf, light_bsdf, shadow_bsdf;
    std::vector<float> lane_roots;  // the block renderer's root values of its lanes' hits
    uint64_t rays = 0;
    uint64_t lobe_evals = 0;  // lobes evaluated by Bsdf::eval and Bsdf::sample (each visits every lobe)
    uint64_t guarded = 0;  // NaN / Inf / negative sample values replaced by 0
};

struct IntegratorSettings {
    int max_depth = 64;
    int rr_depth = 5;
};

// What reaches o + tmax d from o: 1 if nothing is hit, 0 at an opaque surface, the
// product of the transparent weights of the surfaces passed otherwise, times the
// transmittance of the media crossed (the ray starts inside `media`; index-matched
// medium boundaries let it pass).
Rgb shadow_transmittance(const World& world, Vec3 o, Vec3 d, float tmax, TraceContext& ctx,
                         MediumStack media = {});

// One path in flight: what the integrator keeps between two ray queries, so that the
// rays of many paths can be traced together (the renderer traces the paths of a pixel
// block as packets). The path's random numbers come from its own Rng, so how paths are
// interleaved does not change any path.
struct PathState {  // start_path resets it field by field: a new field goes there too
    Vec3 origin, dir;  // the ray to trace next (no distance limit)
    Rgb L{0.0f}, beta{1.0f};
    float eta_path = 1, prev_pdf = 0;
    float passed_t = 0;  // distance from the last scattering vertex to the ray origin
    int depth = 0;       // scattering segments so far (segment k = depth + 1)
    int passes = 0;      // transparent surfaces (and index-matched boundaries) crossed in a row
    MediumStack media;   // the media the ray starts in
    bool prev_delta = true;  // the camera ray: emission counts in full
    // The last vertex's light sample when only its visibility is left to test (scenes
    // without transparent surfaces): it adds shadow_contribution iff the ray is free.
    bool shadow_pending = false;
    Vec3 shadow_origin, shadow_dir;
    float shadow_tmax = 0;
    Rgb shadow_contribution;
};

// Starts a path along the ray (origin, dir). Inline: it runs once per sample.
inline void start_path(PathState& p, Vec3 origin, Vec3 dir) {
    // Field by field, not p = PathState{}: that zeroes and copies the whole state, the
    // media stack's slots included, which was 5 % of a cheap sample's instructions. The
    // shadow_* fields are written whenever shadow_pending is set, so they need no reset;
    // a new field of PathState must be reset here.
    p.origin = origin, p.dir = dir;
    p.L = Rgb(0.0f), p.beta = Rgb(1.0f);
    p.eta_path = 1, p.prev_pdf = 0, p.passed_t = 0;
    p.depth = 0, p.passes = 0;
    p.media.count = 0;
    p.prev_delta = true;
    p.shadow_pending = false;
}
// Takes what the path's ray found (hit.object == Hit::kMiss: nothing): emission, the
// light sample and the BSDF sample at the hit. Returns false when the path has ended,
// else (p.origin, p.dir) is its next ray. Either way p.shadow_pending may be set: call
// resolve_shadow before the next advance_path or finish_path.
bool advance_path(const World& world, const IntegratorSettings& settings, PathState& p, const Hit& hit, Rng& rng,
                  TraceContext& ctx);
// The same with the hit's shading point and root values computed beforehand (the block
// renderer's stages compute those of many paths at once): sp is
// world.shading_point(hit, p.dir) (unread for a miss), roots what the hit object's
// plan.evaluate_roots gives at sp, or null to let shade() evaluate them.
// Inline: the block renderer calls it for every ray, and an escaping ray (every path's
// last) then costs the environment's lookup and no call with eight arguments.
inline bool advance_path(const World& world, const IntegratorSettings& settings, PathState& p, const Hit& hit,
                         const ShadingPoint& sp, const float* roots, Rng& rng, TraceContext& ctx);
// The parts of advance_path: the path in a medium (free flight first), the ray that
// escaped (the environment's radiance), the surface hit.
bool advance_path_in_medium(const World& world, const IntegratorSettings& settings, PathState& p, const Hit& hit,
                            const ShadingPoint& sp, const float* roots, Rng& rng, TraceContext& ctx);
void escape_path(const World& world, PathState& p);
bool scatter_at_surface(const World& world, const IntegratorSettings& settings, PathState& p, const Hit& hit,
                        const ShadingPoint& sp, const float* roots, Rng& rng, TraceContext& ctx);
inline bool advance_path(const World& world, const IntegratorSettings& settings, PathState& p, const Hit& hit,
                         const ShadingPoint& sp, const float* roots, Rng& rng, TraceContext& ctx) {
    if (!p.media.empty()) [[unlikely]]
        return advance_path_in_medium(world, settings, p, hit, sp, roots, rng, ctx);
    ++ctx.rays;
    if (hit.object == Hit::kMiss) {
        escape_path(world, p);
        return false;
    }
    return scatter_at_surface(world, settings, p, hit, sp, roots, rng, ctx);
}
inline void resolve_shadow(PathState& p, bool occluded) {
    if (!occluded) p.L += p.shadow_contribution;
    p.shadow_pending = false;
}
// L with its NaN, Inf and negative channels set to 0, counted in ctx.guarded.
Rgb guard_radiance(Rgb L, TraceContext& ctx);
// The path's radiance; NaN, Inf and negative channels become 0 (counted in ctx.guarded).
// Inline, the rare repair out of line: it runs once per sample.
inline Rgb finish_path(const PathState& p, TraceContext& ctx) {
    const Rgb L = p.L;
    if (!is_finite(L) || L.x < 0 || L.y < 0 || L.z < 0) [[unlikely]]
        return guard_radiance(L, ctx);
    return L;
}

// Radiance arriving at `origin` from direction `dir` (one path sample, ray by ray).
Rgb trace_path(const World& world, const IntegratorSettings& settings, Vec3 origin, Vec3 dir, Rng& rng,
               TraceContext& ctx);

}  // namespace cl::render
