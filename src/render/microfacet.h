#pragma once
// Microfacet distributions (GGX and Beckmann, anisotropic) in the local frame (+z =
// normal), with visible-normal sampling.
//
// Masking-shadowing: the SEPARABLE (uncorrelated) Smith form G(wi, wo, m) =
// G1(wi, m) G1(wo, m), each G1 = 1 / (1 + Lambda) with the distribution's own Lambda,
// and no multiple-scattering energy compensation. This is what Mitsuba 3 uses, so the
// rough-conductor and rough-glass references match (reference README 1.6 and note 5).
#include "render/math.h"
#include "render/sampling.h"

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
    // Beckmann's parts, out of line; GGX's are inline below (the lobes' hot path).
    float D_beckmann(Vec3 m) const;
    Vec3 sample_visible_beckmann(Vec3 v, float u1, float u2) const;
    // Per-lobe constants of D and G1, so the hot calls multiply instead of divide.
    float ax2_ = 0.25f, ay2_ = 0.25f, inv_ax2_ = 4.0f, inv_ay2_ = 4.0f, inv_pi_axay_ = 4.0f * kInvPi;
};

// D, G1 and the visible-normal sampling run once or twice per microfacet vertex each,
// from another file than this one's: inline, so the lobe's code keeps its values in
// registers instead of passing them through the vector ABI (same operations, same bits).
inline float Microfacet::D(Vec3 m) const {
    if (m.z <= 0) return 0.0f;
    if (kind != MicrofacetKind::GGX) return D_beckmann(m);
    float c2 = m.z * m.z;
    float ex = m.x * m.x * inv_ax2_, ey = m.y * m.y * inv_ay2_;
    float t = ex + ey + c2;
    float d = inv_pi_axay_ / (t * t);
    // Tiny alphas overflow the peak; the caller treats those as delta lobes.
    return std::isfinite(d) ? d : 0.0f;
}

inline float Microfacet::G1(Vec3 v, Vec3 m) const {
    if (dot(v, m) * v.z <= 0) return 0.0f;
    if (kind == MicrofacetKind::GGX) {
        // 1/(1+Lambda) with Lambda = (sqrt(1 + (ax^2 vx^2 + ay^2 vy^2) / vz^2) - 1) / 2.
        const float c = std::fabs(v.z);
        return 2.0f * c / (c + std::sqrt(v.z * v.z + v.x * v.x * ax2_ + v.y * v.y * ay2_));
    }
    return 1.0f / (1.0f + lambda(v));
}

inline Vec3 Microfacet::sample_visible(Vec3 wi, float u1, float u2) const {
    // Stretch to the unit-roughness configuration.
    Vec3 v = normalize(Vec3(ax * wi.x, ay * wi.y, wi.z));
    if (kind != MicrofacetKind::GGX) return sample_visible_beckmann(v, u1, u2);
    // Dupuy and Benyoub 2023: the visible normals of the unit-roughness view v are the
    // directions of v + c for c uniform on the spherical cap z > -v.z of the unit
    // sphere (nh below, unnormalised: the normalisation after unstretching does it).
    // The same density as Heitz 2018's projected hemisphere, with one square root and
    // no tangent frame.
    float z = (1.0f - u1) * (1.0f + v.z) - v.z, sp, cp;
    sincos_turns(u2, &sp, &cp);
    const float sin_theta = safe_sqrt(1.0f - z * z);
    const Vec3 nh(sin_theta * cp + v.x, sin_theta * sp + v.y, z + v.z);
    return normalize(Vec3(ax * nh.x, ay * nh.y, std::max(1e-7f, nh.z)));
}

}  // namespace cl::render
