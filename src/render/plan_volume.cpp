// The volume closures of a plan as a homogeneous medium: the coefficient conventions of
// medium.h (Cycles' for the phase closures and absorption, MaterialX pbrlib's for
// anisotropic_vdf and medium_vdf).
#include <algorithm>
#include <cfloat>
#include <cmath>

#include "render/closure_plan_impl.h"

namespace cl::render {
namespace {

Rgb clamp_albedo(Rgb a) { return {clamp01(a.x), clamp01(a.y), clamp01(a.z)}; }  // NaN -> 0 by nonneg_rgb first

// medium_vdf's extinction: white light keeps `color` after `depth`, by Beer-Lambert.
// A channel of colour >= 1 or a depth <= 0 does not attenuate; colour 0 is taken at
// FLT_MIN (ln = -87.3), so the coefficient stays finite.
float extinction_from_transmission(float color, float depth) {
    if (!(depth > 0) || !(color < 1)) return 0.0f;
    return -std::log(std::max(color, FLT_MIN)) / depth;
}

}  // namespace

void ClosurePlan::Impl::add_volume(const ClosureItem& ci, Rgb w, const Ctx& x, Medium& medium) const {
    switch (ci.model) {
        case Model::AnisotropicVdf: {
            // anisotropic_vdf(albedo, extinction, anisotropy)
            Rgb albedo = clamp_albedo(nonneg_rgb(getv(ci, 0, x))), sigma_t = w * nonneg_rgb(getv(ci, 1, x));
            medium.add_absorption(sigma_t * (Rgb(1.0f) - albedo));
            medium.add_scattering(sigma_t * albedo, Phase::henyey_greenstein(getf(ci, 2, x)));
            break;
        }
        case Model::MediumVdf: {
            // medium_vdf(albedo, transmission_depth, transmission_color, anisotropy, ior, priority);
            // the ior belongs to the boundary's own closures, and priorities are not modelled.
            Rgb albedo = clamp_albedo(nonneg_rgb(getv(ci, 0, x)));
            float depth = getf(ci, 1, x);
            Vec3 color = getv(ci, 2, x);
            Rgb sigma_t;
            for (int c = 0; c < 3; ++c) sigma_t[c] = extinction_from_transmission(color[c], depth);
            sigma_t = w * sigma_t;
            medium.add_absorption(sigma_t * (Rgb(1.0f) - albedo));
            medium.add_scattering(sigma_t * albedo, Phase::henyey_greenstein(getf(ci, 3, x)));
            break;
        }
        case Model::HenyeyGreenstein: medium.add_scattering(w, Phase::henyey_greenstein(getf(ci, 0, x))); break;
        case Model::FournierForand:
            medium.add_scattering(w, Phase::fournier_forand(getf(ci, 0, x), getf(ci, 1, x)));
            break;
        case Model::Draine: medium.add_scattering(w, Phase::draine(getf(ci, 0, x), getf(ci, 1, x))); break;
        case Model::Rayleigh: medium.add_scattering(w, Phase::rayleigh()); break;
        case Model::Absorption: medium.add_absorption(w); break;
        default: break;
    }
}

void ClosurePlan::Impl::walk_volume(uint32_t node_id, Rgb mult, const Ctx& x, Medium& medium, int depth) const {
    if (depth > 64) return;  // the same guard as walk()
    const Node& n = nodes[node_id];
    for (uint32_t i = 0; i < n.count; ++i) {
        const Item& it = items[n.begin + i];
        Rgb w = it.has_weight ? mult * nonneg_rgb(get(it.weight, x)) : mult;
        if (is_black(w)) continue;
        if (it.is_layer) {
            walk_volume(it.top, w, x, medium, depth + 1);
            walk_volume(it.base, w, x, medium, depth + 1);
        } else if (is_volume(it.c.model)) {
            add_volume(it.c, w, x, medium);
        }
    }
}

}  // namespace cl::render
