#include "render/integrator.h"

#include <cmath>
#include <limits>

#include "render/sampling.h"

namespace cl::render {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Offset scale for spawned rays: relative to the point's magnitude (float spacing).
inline float ray_epsilon(Vec3 p) { return 1e-4f * (1.0f + max_comp(Vec3(std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)))); }

inline Vec3 offset_origin(const ShadingPoint& sp, Vec3 dir) {
    float e = ray_epsilon(sp.P);
    return sp.P + sp.Ng * (dot(dir, sp.Ng) > 0 ? e : -e);
}

// A path crossing more transparent surfaces than this in a row is cut (a safeguard
// against stacks of coplanar cutouts; each crossing is one ray).
constexpr int kMaxPassThrough = 64;

}  // namespace

Rgb shadow_transmittance(const World& world, Vec3 o, Vec3 d, float tmax, TraceContext& ctx, MediumStack media) {
    ++ctx.rays;
    if (!world.has_pass_through() && !world.has_media())
        return world.occluded(o, d, tmax) ? Rgb(0.0f) : Rgb(1.0f);
    Rgb T(1.0f);
    for (int k = 0; k < kMaxPassThrough; ++k) {
        Hit hit;
        bool found = world.intersect(o, d, tmax, hit);
        if (!media.empty()) T = T * world.medium(media.innermost()).transmittance(found ? hit.t : tmax);
        if (!found) return T;
        const ClosurePlan& plan = world.plan(hit.object);
        const bool boundary = world.has_media() && world.has_medium(hit.object);
        if (!plan.may_pass() && !boundary) return Rgb(0.0f);
        ShadingPoint sp = world.shading_point(hit, d);
        // A boundary without surface closures is index-matched whatever the hit: no shading.
        if (!(boundary && !plan.may_scatter())) {
            plan.shade(sp, ctx.scratch, ctx.shadow_bsdf);
            if (!(boundary && ctx.shadow_bsdf.empty())) {  // not an index-matched boundary
                if (!plan.may_pass()) return Rgb(0.0f);
                T = T * ctx.shadow_bsdf.transmittance();
            }
        }
        if (is_black(T)) return T;
        if (boundary) media.cross(hit.object, d, sp.Ng);
        o = offset_origin(sp, d);
        tmax -= hit.t;
        if (!(tmax > 0)) return T;
        ++ctx.rays;
    }
    return Rgb(0.0f);
}

namespace {

// The two kinds of path vertex, as next-event estimation sees them: where the shadow
// ray starts, the scattering towards the light, and the media the shadow ray starts in.
struct SurfaceVertex {
    const ShadingPoint& sp;
    Vec3 wi;
    uint32_t object;
    Vec3 P() const { return sp.P; }
    Vec3 origin(Vec3 w) const { return offset_origin(sp, w); }
    Rgb eval(TraceContext& ctx, Vec3 wl, float* pdf) const {
        Rgb f = ctx.bsdf.eval(wi, wl, pdf);
        ctx.lobe_evals += ctx.bsdf.size();
        return f;
    }
    MediumStack media(const World& world, const PathState& p, Vec3 wl) const {
        MediumStack m = p.media;
        if (world.has_media() && world.has_medium(object)) m.cross(object, wl, sp.Ng);
        return m;
    }
};

struct MediumVertex {
    Vec3 point, travel;
    const Medium& medium;
    Vec3 P() const { return point; }
    Vec3 origin(Vec3) const { return point; }
    Rgb eval(TraceContext&, Vec3 wl, float* pdf) const { return medium.eval_phase(travel, wl, pdf); }
    MediumStack media(const World&, const PathState& p, Vec3) const { return p.media; }
};

// Next-event estimation at a vertex: one emitter, chosen uniformly. With transparent
// surfaces or media in the scene the shadow ray is traced here; otherwise it is left in
// p.shadow_* to be traced with those of other paths.
template <class Vertex>
void sample_light(const World& world, PathState& p, const Vertex& v, Rng& rng, TraceContext& ctx) {
    const Environment& env = world.environment();
    const size_t n_emitters = world.emitter_count(), n_area = world.area_light_count();
    const float select_prob = world.emitter_select_prob();
    float ue = rng.next();
    // Through int: the same values for any count below 2^31 (the product is below the
    // count), and a size_t's conversions to and from float are a dozen instructions each.
    size_t e = size_t(std::min(int(ue * float(int(n_emitters))), int(n_emitters) - 1));
    float u1 = rng.next(), u2 = rng.next(), u3 = rng.next();
    Vec3 wl, light_p;
    Rgb le(0.0f);
    float pdf_light = 0;
    bool area = e < n_area;
    if (area) {
        LightSample ls;
        world.sample_area_light(e, u1, u2, u3, ls);
        Vec3 to = ls.P - v.P();
        float d2 = dot(to, to);
        if (d2 > 0) {
            float dist = std::sqrt(d2);
            light_p = ls.P;
            wl = to * (1.0f / dist);
            float cos_l = std::fabs(dot(wl, ls.Ng));
            if (dot(wl, ls.N) < 0 && cos_l > 0) {
                if (const Rgb* fixed = world.fixed_light_emission(e)) {
                    le = *fixed;  // the same at every point: no shading
                } else {
                    uint32_t obj = world.area_light_object(e);
                    world.plan(obj).shade(world.light_point(ls, obj, wl), ctx.scratch, ctx.light_bsdf);
                    le = ctx.light_bsdf.emission;
                }
                pdf_light = select_prob * ls.pdf_area * d2 / cos_l;
            }
        }
    } else {
        le = env.sample(u1, u2, &wl, &pdf_light);
        pdf_light *= select_prob;
    }
    if (!(pdf_light > 0) || is_black(le)) return;
    float pdf_scatter;
    Rgb f = v.eval(ctx, wl, &pdf_scatter);
    if (is_black(f)) return;
    Vec3 o = v.origin(wl), shadow_dir = wl;
    float tmax = kInf;
    if (area) {
        // Aim from the offset origin at the light point itself: a ray parallel to wl
        // from the moved origin would reach the light's plane early at grazing angles
        // and hit the light itself.
        Vec3 to = light_p - o;
        float len = std::sqrt(dot(to, to));
        if (!(len > 0)) return;
        shadow_dir = to * (1.0f / std::max(len, 1e-30f));
        tmax = len * (1.0f - 1e-4f);
    }
    float w = power_heuristic(pdf_light, pdf_scatter);
    if (world.has_pass_through() || world.has_media()) {
        Rgb T = shadow_transmittance(world, o, shadow_dir, tmax, ctx, v.media(world, p, shadow_dir));
        if (!is_black(T)) p.L += p.beta * T * f * le * (w / pdf_light);
        return;
    }
    ++ctx.rays;
    p.shadow_pending = true;
    p.shadow_origin = o;
    p.shadow_dir = shadow_dir;
    p.shadow_tmax = tmax;
    p.shadow_contribution = p.beta * f * le * (w / pdf_light);  // T = 1 when the ray is free
}

// An index-matched medium boundary: the path goes straight on, with no vertex.
bool pass_boundary(PathState& p, const Hit& hit, const ShadingPoint& sp, Vec3 dir) {
    if (++p.passes > kMaxPassThrough) return false;
    p.media.cross(hit.object, dir, sp.Ng);
    p.passed_t += hit.t;
    p.origin = offset_origin(sp, dir);
    return true;
}

// The next random number if it is read, else 0 with the stream moved past it.
inline float draw_if(Rng& rng, bool read) {
    if (read) return rng.next();
    rng.skip<1>();
    return 0.0f;
}

// Russian roulette from the rr_depth-th interaction on; false when the path ends.
// Inline: it runs at every surface vertex, and before rr_depth it is one compare.
inline bool survives_roulette(const IntegratorSettings& settings, PathState& p, Rng& rng) {
    if (p.depth + 1 >= settings.rr_depth) {
        float q = std::min(0.95f, max_comp(p.beta) * p.eta_path * p.eta_path);
        if (!(rng.next() < q)) return false;
        p.beta = p.beta * (1.0f / q);
    }
    return true;
}

// A scattering point at distance ff.t along the path's ray inside `medium`: the
// vertex that ends segment depth + 1.
bool scatter_in_medium(const World& world, const IntegratorSettings& settings, PathState& p, const Medium& medium,
                       const Medium::FreeFlight& ff, Rng& rng, TraceContext& ctx) {
    p.beta *= ff.weight;
    if (is_black(p.beta) || p.depth + 1 >= settings.max_depth || !medium.scatters()) return false;
    const MediumVertex v{p.origin + p.dir * ff.t, p.dir, medium};
    if (world.emitter_count() > 0) sample_light(world, p, v, rng, ctx);
    float us = rng.next(), u1 = rng.next(), u2 = rng.next();
    Vec3 wo;
    Rgb weight;
    float pdf;
    if (!medium.sample_phase(p.dir, us, u1, u2, &wo, &weight, &pdf)) return false;
    p.beta *= weight;
    p.passes = 0;
    p.passed_t = 0;
    p.prev_delta = false;
    p.prev_pdf = pdf;
    p.origin = v.point;
    p.dir = wo;
    if (is_black(p.beta) || !survives_roulette(settings, p, rng)) return false;
    ++p.depth;
    return true;
}

// Free flight through the path's innermost medium up to the surface found (or none):
// 1 or 0 when it scattered in the medium (advance_path's result), -1 when it reached
// the surface with its throughput updated. Out of line: scenes without media never
// call it, and their hot loop stays as it was.
[[gnu::noinline]] int free_flight(const World& world, const IntegratorSettings& settings, PathState& p, const Hit& hit,
                                  Rng& rng, TraceContext& ctx) {
    const Medium& medium = world.medium(p.media.innermost());
    const float t_surface = hit.object == Hit::kMiss ? kInf : hit.t;
    float uc = rng.next(), ud = rng.next();
    Medium::FreeFlight ff = medium.sample_distance(t_surface, uc, ud);
    if (ff.scattered) return scatter_in_medium(world, settings, p, medium, ff, rng, ctx) ? 1 : 0;
    p.beta *= ff.weight;
    return is_black(p.beta) ? 0 : -1;
}

}  // namespace

bool advance_path(const World& world, const IntegratorSettings& settings, PathState& p, const Hit& hit, Rng& rng,
                  TraceContext& ctx) {
    ShadingPoint sp;
    if (hit.object != Hit::kMiss) sp = world.shading_point(hit, p.dir);
    return advance_path(world, settings, p, hit, sp, nullptr, rng, ctx);
}

// The environment's radiance, MIS-weighted against the light sample of the last
// vertex unless that vertex was delta.
void escape_path(const World& world, PathState& p) {
    const Environment& env = world.environment();
    if (!env.present()) return;
    if (p.prev_delta) {
        p.L += p.beta * env.eval(p.dir);
    } else {
        float pdf_env;
        Rgb le = env.eval(p.dir, &pdf_env);
        p.L += p.beta * le * power_heuristic(p.prev_pdf, world.emitter_select_prob() * pdf_env);
    }
}

bool scatter_at_surface(const World& world, const IntegratorSettings& settings, PathState& p, const Hit& hit,
                        const ShadingPoint& sp, const float* roots, Rng& rng, TraceContext& ctx) {
    const size_t n_emitters = world.emitter_count();
    const float select_prob = world.emitter_select_prob();
    const Vec3 dir = p.dir;
    Bsdf& bsdf = ctx.bsdf;
    const ClosurePlan& plan = world.plan(hit.object);
    // has_media() first: scenes without media then read no per-object entry per hit.
    const bool boundary = world.has_media() && world.has_medium(hit.object);
    if (boundary && !plan.may_scatter() && !plan.may_emit()) return pass_boundary(p, hit, sp, dir);
    plan.shade(sp, ctx.scratch, bsdf, roots);

    // Emission towards the ray origin (one-sided, shading normal).
    if (!is_black(bsdf.emission) && dot(dir, sp.N) < 0) {
        float w = 1.0f;
        if (!p.prev_delta) {
            float cos_l = std::fabs(dot(dir, sp.Ng));
            float t = p.passed_t + hit.t;
            float pdf_light = cos_l > 0 ? select_prob * world.area_pdf(hit.object) * t * t / cos_l : 0.0f;
            w = power_heuristic(p.prev_pdf, pdf_light);
        }
        p.L += p.beta * bsdf.emission * w;
    }
    if (boundary && bsdf.empty()) return pass_boundary(p, hit, sp, dir);
    // Crossing a transparent surface is no new segment (its own cap is kMaxPassThrough),
    // as in production tracers' separate transparent-bounce limits.
    if (p.depth + 1 >= settings.max_depth) {
        // No scattering segment is left, but a transparent part still lets the ray on.
        Rgb T = bsdf.transmittance();
        if (is_black(T) || ++p.passes > kMaxPassThrough) return false;
        p.beta *= T;
        p.passed_t += hit.t;
        if (boundary) p.media.cross(hit.object, dir, sp.Ng);
        p.origin = offset_origin(sp, dir);
        return true;
    }
    if (bsdf.empty()) return false;
    Vec3 wi = -dir;
    if (bsdf.has_smooth() && n_emitters > 0) sample_light(world, p, SurfaceVertex{sp, wi, hit.object}, rng, ctx);

    // BSDF sampling. The stream's order is us, u.z, u.y, u.x (GCC evaluated the former
    // Vec3(next(), next(), next()) right to left); a number the BSDF cannot read is
    // skipped, not drawn: the same stream for the draws after it.
    BsdfSample bs;
    const uint8_t reads = bsdf.sample_reads();
    float us = 0;
    Vec3 u;
    if (reads == 0) {
        rng.skip<4>();  // a mirror: one jump
    } else {
        us = draw_if(rng, reads & Bsdf::kReadsSelect);
        u.z = draw_if(rng, reads & Bsdf::kReadsUz);
        u.y = draw_if(rng, reads & Bsdf::kReadsUy);
        u.x = draw_if(rng, reads & Bsdf::kReadsUx);
    }
    ctx.lobe_evals += bsdf.size();
    if (!bsdf.sample(wi, us, u, bs)) return false;
    p.beta *= bs.weight;
    p.eta_path *= bs.eta;
    if (bs.pass_through) {
        if (++p.passes > kMaxPassThrough) return false;
        p.passed_t += hit.t;
    } else {
        p.passes = 0;
        p.passed_t = 0;
        p.prev_delta = bs.delta;
        p.prev_pdf = bs.pdf;
    }
    if (boundary) p.media.cross(hit.object, bs.wo, sp.Ng);
    p.origin = offset_origin(sp, bs.wo);
    p.dir = bs.wo;
    if (is_black(p.beta)) return false;

    if (bs.pass_through) return true;
    if (!survives_roulette(settings, p, rng)) return false;
    ++p.depth;
    return true;
}

bool advance_path_in_medium(const World& world, const IntegratorSettings& settings, PathState& p, const Hit& hit,
                            const ShadingPoint& sp, const float* roots, Rng& rng, TraceContext& ctx) {
    ++ctx.rays;
    // Free flight through the medium up to the surface found (or none).
    const int flight = free_flight(world, settings, p, hit, rng, ctx);
    if (flight >= 0) return flight == 1;
    if (hit.object == Hit::kMiss) {
        escape_path(world, p);
        return false;
    }
    return scatter_at_surface(world, settings, p, hit, sp, roots, rng, ctx);
}

Rgb guard_radiance(Rgb L, TraceContext& ctx) {
    ++ctx.guarded;
    for (int c = 0; c < 3; ++c)
        if (!std::isfinite(L[c]) || L[c] < 0) L[c] = 0;
    return L;
}

Rgb trace_path(const World& world, const IntegratorSettings& settings, Vec3 origin, Vec3 dir, Rng& rng,
               TraceContext& ctx) {
    PathState p;
    start_path(p, origin, dir);
    for (bool alive = true, camera = true; alive; camera = false) {
        Hit hit;
        // The camera ray as a coherent packet of one, as the block renderer traces it:
        // Embree's coherent packet intersector and its single-ray one round a hit
        // differently for about one camera ray in 10^6, and this loop must give the
        // block renderer's image bit for bit.
        if (camera) world.intersect_coherent(p.origin, &p.dir, 1, &hit);
        else world.intersect(p.origin, p.dir, kInf, hit);
        alive = advance_path(world, settings, p, hit, rng, ctx);
        if (p.shadow_pending) resolve_shadow(p, world.occluded(p.shadow_origin, p.shadow_dir, p.shadow_tmax));
    }
    return finish_path(p, ctx);
}

}  // namespace cl::render
