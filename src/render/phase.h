#pragma once
// Phase functions of the catalog's volume closures, each normalised over the sphere
// (integral of eval = 1), with eval = pdf and a sampler of the scattering cosine.
//
// cos_theta is the cosine between the propagation direction before scattering and the
// direction after it (g > 0 scatters forward), Cycles' and Mitsuba's convention. The
// functions are azimuthally symmetric: a sampled direction is the cosine plus a uniform
// azimuth around the propagation direction.
//  - Henyey-Greenstein: analytic inversion. |g| is clamped to 1 - 1e-6, where the
//    forward peak still has a finite float density; |g| < 1e-4 is isotropic.
//  - Rayleigh, 3/(16 pi) (1 + cos^2): analytic inversion of the cubic CDF (Cardano).
//  - Draine (2003), HG times (1 + alpha cos^2) / (1 + alpha (1 + 2 g^2) / 3): its CDF is
//    closed-form; it is inverted numerically (Newton steps kept inside a bisection
//    bracket, in double, started from the HG sample). alpha is clamped to >= 0 (the
//    density is negative for alpha < -1), g as HG.
//  - Fournier-Forand (1999) from the backscatter fraction B and the particle IOR as in
//    Cycles (slope from B and delta_90): closed-form CDF in theta, inverted the same
//    numerical way. B is clamped to [1e-3, 0.499] (B -> 0 is a delta), the IOR to
//    [1.001, 1.5] (past ~1.8 the model's delta_90 crosses 1 and the slope is undefined).
#include <cstdint>

#include "render/math.h"

namespace cl::render {

enum class PhaseKind : uint8_t { HenyeyGreenstein, Rayleigh, Draine, FournierForand };

struct Phase {
    PhaseKind kind = PhaseKind::HenyeyGreenstein;
    float g = 0, alpha = 0;        // HG / Draine asymmetry, Draine's alpha (clamped)
    float ff_nu = 0, ff_inv_d = 0;  // Fournier-Forand: nu and 1 / (3 (n - 1)^2 / 4)

    static Phase henyey_greenstein(float g);
    static Phase rayleigh();
    static Phase draine(float g, float alpha);
    static Phase fournier_forand(float backscatter, float ior);

    // Density per steradian of scattering by the angle with this cosine.
    float eval(float cos_theta) const { return float(density(double(cos_theta))); }
    // The same in double (the tests integrate forward peaks finer than float resolves).
    double density(double cos_theta) const;
    // A cosine distributed as eval (u uniform in [0, 1)).
    float sample_cos(float u) const;
};

// The direction at cosine `cos_theta` to `travel` (unit) and azimuth 2 pi u.
Vec3 phase_direction(Vec3 travel, float cos_theta, float u);

}  // namespace cl::render
