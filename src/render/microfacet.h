#pragma once
// Microfacet distributions (GGX and Beckmann, anisotropic) in the local frame (+z =
// normal), with visible-normal sampling.
//
// Masking-shadowing: the SEPARABLE (uncorrelated) Smith form G(wi, wo, m) =
// G1(wi, m) G1(wo, m), each G1 = 1 / (1 + Lambda) with the distribution's own Lambda,
// and no multiple-scattering energy compensation. This is what Mitsuba 3 uses, so the
// rough-conductor and rough-glass references match (reference README 1.6 and note 5).
#include "render/math.h"

namespace cl::render {

enum class MicrofacetKind : uint8_t { GGX, Beckmann };

// Below this alpha a microfacet lobe is traced as its smooth (delta) limit: the D peak
// exceeds float range soon after and the two agree to within noise.
constexpr float kDeltaAlpha = 1e-4f;

struct Microfacet {
    MicrofacetKind kind = MicrofacetKind::GGX;
    float ax = 0.5f, ay = 0.5f;  // read-only after construction: the terms below follow them

    Microfacet() : Microfacet(MicrofacetKind::GGX, 0.5f, 0.5f) {}
    Microfacet(MicrofacetKind k, float alpha_x, float alpha_y);
    // D(m) for a local unit m; 0 below the horizon.
    float D(Vec3 m) const;
    // Smith Lambda(v) for a local unit v.
    float lambda(Vec3 v) const;
    // G1 = 1/(1+Lambda) if v and m are on the same side of the macro and micro surfaces.
    // GGX in the closed form 2|v.z| / (|v.z| + sqrt(v.z^2 + ax^2 v.x^2 + ay^2 v.y^2)):
    // one square root and one division, the same value as 1/(1+Lambda).
    float G1(Vec3 v, Vec3 m) const;
    float G(Vec3 wi, Vec3 wo, Vec3 m) const { return G1(wi, m) * G1(wo, m); }
    // Visible normal for the local direction wi (wi.z > 0): density D_wi(m) = G1(wi,m)
    // max(0, wi.m) D(m) / wi.z, i.e. pdf() below.
    Vec3 sample_visible(Vec3 wi, float u1, float u2) const;
    float pdf_visible(Vec3 wi, Vec3 m) const;

private:
    // Per-lobe constants of D and G1, so the hot calls multiply instead of divide.
    float ax2_ = 0.25f, ay2_ = 0.25f, inv_ax2_ = 4.0f, inv_ay2_ = 4.0f, inv_pi_axay_ = 4.0f * kInvPi;
};

}  // namespace cl::render
