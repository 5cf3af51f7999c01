#pragma once
// Hair fibre lobes, in a fibre frame: local x = s = the fibre tangent, z = n = the
// surface normal made orthogonal to it, y = t = n x s (hair_closures.h builds it).
// The longitudinal angle theta of a direction is asin(w.x); its azimuth about the
// fibre is phi = atan2(w.z, w.y). Same operations as every lobe (lobe.h).
//
// The offset h across the fibre: a ray hitting a cylinder at offset h sees the surface
// normal at the angle gamma = asin(h) from its own direction, in the plane across the
// fibre. On a surface the shading normal plays the fibre's normal, so h follows from
// the viewer alone: h = sin(phi_view - phi_normal), with the normal on the viewer's
// side (+z or -z). This is Cycles' choice on non-curve geometry (h = dot(Ng x T, Z) for
// Z the view direction across the fibre), and gives h = 0 seen head-on, +-1 at grazing.
// None of the hair models is reciprocal: their attenuation and h follow the viewer.
// Included by lobe.h, which defines CL_FUSED_SMOOTH_LOBE_OPERATIONS.
#include "render/math.h"

namespace cl::render {

struct LobeSample;

// Chiang et al. 2016, "A Practical and Controllable Hair and Fur Model for Production
// Path Tracing" (the model of pbrt-v3's HairBSDF): a dielectric cylinder with
// absorption, summed over p = 0 (R), 1 (TT), 2 (TRT) and a residual p >= 3 term,
//   f |cos| = sum_p tint_p Mp(theta_i, theta_o) Ap(theta_o, h) Np(phi),
// Mp the d'Eon et al. 2011 longitudinal lobe (variance v_p, tilted by the cuticle
// scales), Ap the Fresnel / absorption attenuation, Np a trimmed logistic around the
// exit azimuth of path p (scale s_p); the residual is isotropic in phi. Each Mp and Np
// is normalised, so the directional albedo is exactly sum_p tint_p Ap.
struct ChiangHairLobe {
    Rgb tint[3] = {Rgb(1.0f), Rgb(1.0f), Rgb(1.0f)};  // R, TT, TRT (TRT also tints p >= 3)
    Rgb sigma_a;                                       // absorption per fibre diameter
    float v[3] = {0.1f, 0.025f, 0.4f};                 // longitudinal variance per lobe
    float s[3] = {0.3f, 0.3f, 0.3f};                   // azimuthal logistic scale per lobe
    float eta = 1.55f;                                 // fibre IOR (>= 1)
    float sin_tilt[3] = {0, 0, 0}, cos_tilt[3] = {1, 1, 1};  // of alpha, 2 alpha, 4 alpha

    // Cuticle scale tilt alpha in radians: R shifts by -2 alpha, TT by alpha, TRT by 4 alpha.
    void set_tilt(float alpha);

    CL_FUSED_SMOOTH_LOBE_OPERATIONS;
};

// Cycles' hair_reflection / hair_transmission (the Kajiya-Kay-like HairBsdf of
// bsdf_hair.h): a Cauchy lobe in the half angle theta_h = (theta_i + theta_r) / 2
// around the cuticle offset (width roughness1), times an azimuthal lobe of width
// roughness2: cos(phi / (2 r2)) around the viewer's side for reflection, a Cauchy
// around phi = pi for transmission. f |cos| equals the sampling density, so every
// sample has weight 1. Where Cycles' sampler and evaluator disagree (the reflection's
// phi density, transmission evaluated on the viewer's side) the evaluator's density is
// kept and the other side is 0, so sample() and pdf() agree.
struct CyclesHairLobe {
    float roughness1 = 0.1f, roughness2 = 1.0f;  // clamped to [1e-3, 1] as Cycles does
    float offset = 0;                            // radians
    bool transmit = false;

    CL_FUSED_SMOOTH_LOBE_OPERATIONS;
};

}  // namespace cl::render
