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

}  // namespace

Rgb trace_path(const World& world, const IntegratorSettings& settings, Vec3 origin, Vec3 dir, Rng& rng,
               TraceContext& ctx) {
    const Environment& env = world.environment();
    const size_t n_emitters = world.emitter_count();
    const float select_prob = n_emitters ? 1.0f / float(n_emitters) : 0.0f;
    const size_t n_area = world.area_light_count();

    Rgb L(0.0f), beta(1.0f);
    float eta_path = 1.0f;
    bool prev_delta = true;  // the camera ray: emission counts in full
    float prev_pdf = 0;
    Bsdf& bsdf = ctx.bsdf;

    for (int depth = 0;; ++depth) {  // segment k = depth + 1
        Hit hit;
        ++ctx.rays;
        if (!world.intersect(origin, dir, kInf, hit)) {
            if (env.present()) {
                Rgb le = env.eval(dir);
                float w = prev_delta ? 1.0f : power_heuristic(prev_pdf, select_prob * env.pdf(dir));
                L += beta * le * w;
            }
            break;
        }
        ShadingPoint sp = world.shading_point(hit, dir);
        const ClosurePlan& plan = world.plan(hit.object);
        plan.shade(sp, ctx.scratch, bsdf);

        // Emission towards the ray origin (one-sided, shading normal).
        if (!is_black(bsdf.emission) && dot(dir, sp.N) < 0) {
            float w = 1.0f;
            if (!prev_delta) {
                float cos_l = std::fabs(dot(dir, sp.Ng));
                float pdf_light = cos_l > 0 ? select_prob * world.area_pdf(hit.object) * hit.t * hit.t / cos_l : 0.0f;
                w = power_heuristic(prev_pdf, pdf_light);
            }
            L += beta * bsdf.emission * w;
        }
        if (depth + 1 >= settings.max_depth || bsdf.empty()) break;
        Vec3 wi = -dir;

        // Next-event estimation: one emitter, chosen uniformly.
        if (bsdf.has_smooth() && n_emitters > 0) {
            float ue = rng.next();
            size_t e = std::min(size_t(ue * float(n_emitters)), n_emitters - 1);
            float u1 = rng.next(), u2 = rng.next(), u3 = rng.next();
            Vec3 wl;
            Rgb le(0.0f);
            float pdf_light = 0, dist = kInf;
            bool area = e < n_area;
            if (area) {
                LightSample ls;
                world.sample_area_light(e, u1, u2, u3, ls);
                Vec3 to = ls.P - sp.P;
                float d2 = dot(to, to);
                if (d2 > 0) {
                    dist = std::sqrt(d2);
                    wl = to * (1.0f / dist);
                    float cos_l = std::fabs(dot(wl, ls.Ng));
                    if (dot(wl, ls.N) < 0 && cos_l > 0) {
                        uint32_t obj = world.area_light_object(e);
                        ShadingPoint lp = world.light_point(ls, obj, wl);
                        world.plan(obj).shade(lp, ctx.scratch, ctx.light_bsdf);
                        le = ctx.light_bsdf.emission;
                        pdf_light = select_prob * ls.pdf_area * d2 / cos_l;
                    }
                }
            } else {
                le = env.sample(u1, u2, &wl, &pdf_light);
                pdf_light *= select_prob;
            }
            if (pdf_light > 0 && !is_black(le)) {
                float pdf_bsdf;
                Rgb f = bsdf.eval(wi, wl, &pdf_bsdf);
                if (!is_black(f)) {
                    Vec3 o = offset_origin(sp, wl);
                    float tmax = area ? dist * (1.0f - 1e-4f) - ray_epsilon(sp.P) : kInf;
                    ++ctx.rays;
                    if (!world.occluded(o, wl, tmax)) {
                        float w = power_heuristic(pdf_light, pdf_bsdf);
                        L += beta * f * le * (w / pdf_light);
                    }
                }
            }
        }

        // BSDF sampling.
        BsdfSample bs;
        float us = rng.next();
        Vec3 u(rng.next(), rng.next(), rng.next());
        if (!bsdf.sample(wi, us, u, bs)) break;
        beta *= bs.weight;
        eta_path *= bs.eta;
        prev_delta = bs.delta;
        prev_pdf = bs.pdf;
        origin = offset_origin(sp, bs.wo);
        dir = bs.wo;
        if (is_black(beta)) break;

        // Russian roulette from the rr_depth-th interaction on.
        if (depth + 1 >= settings.rr_depth) {
            float q = std::min(0.95f, max_comp(beta) * eta_path * eta_path);
            if (!(rng.next() < q)) break;
            beta = beta * (1.0f / q);
        }
    }
    if (!is_finite(L) || L.x < 0 || L.y < 0 || L.z < 0) {
        ++ctx.guarded;
        for (int c = 0; c < 3; ++c)
            if (!std::isfinite(L[c]) || L[c] < 0) L[c] = 0;
    }
    return L;
}

}  // namespace cl::render
