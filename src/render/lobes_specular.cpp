// Delta lobes: smooth mirror / refraction (and both, as a smooth dielectric), and
// straight-through transparency.
#include <cfloat>
#include <cmath>

#include "render/lobe.h"

namespace cl::render {

bool SpecularLobe::sample_general(Vec3 wi, Vec3 u, LobeSample& s) const {
    float eta = fresnel.refraction_eta();
    float sign = 1.0f;
    if (wi.z < 0) {
        if (!transmit) return false;
        sign = -1.0f;
        eta = 1.0f / eta;
    }
    float c = wi.z * sign;
    if (c <= 0) return false;
    // A dielectric's F comes with the refracted cosine. Other modes need the dielectric
    // test only where total internal reflection can happen (eta < 1) or transmission
    // needs the cosine: not for a mirror seen from outside.
    float ct = c;
    Rgb F;
    bool tir = false;
    if (fresnel.mode == FresnelMode::Dielectric) {
        F = Rgb(fresnel_dielectric(c, eta, &ct));
        tir = F.x >= 1.0f && eta != 1.0f;
    } else {
        F = fresnel.eval(c, eta);
        if (transmit || eta < 1.0f) tir = fresnel_dielectric(c, eta, &ct) >= 1.0f && eta != 1.0f;
    }
    if (tir) F = Rgb(1.0f);
    if (!transmit) return sample_mirror(wi, F, s);
    // Choose reflection with probability proportional to its share of the energy.
    float r = reflect ? average(F * refl_tint) : 0.0f;
    float t = (transmit && !tir) ? average((Rgb(1.0f) - F) * trans_tint) : 0.0f;
    if (!(r + t > 0)) return false;
    float pr = r / (r + t);
    s.delta = true;
    s.pdf = 0;
    if (u.z < pr) {
        s.wo = Vec3(-wi.x, -wi.y, wi.z);
        s.weight = refl_tint * F * (1.0f / pr);
        s.eta = 1;
    } else {
        if (eta == 1.0f) {
            s.wo = -wi;
        } else {
            s.wo = Vec3(-wi.x / eta, -wi.y / eta, -sign * ct);
        }
        s.weight = trans_tint * (Rgb(1.0f) - F) * (1.0f / ((1.0f - pr) * eta * eta));
        s.eta = eta;
    }
    return is_finite(s.weight);
}

Rgb SpecularLobe::albedo(Vec3 wi) const { return fresnel.split(wi, reflect, transmit, refl_tint, trans_tint); }

bool TransparentLobe::sample(Vec3 wi, Vec3, LobeSample& s) const {
    s.wo = -wi;
    s.weight = Rgb(1.0f);
    s.pdf = 0;
    s.delta = true;
    s.pass_through = true;
    s.eta = 1;
    return true;
}

}  // namespace cl::render
