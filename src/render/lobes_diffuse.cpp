// Diffuse-like lobes: Lambert, translucent, Oren-Nayar (OSL and MaterialX), Burley, sheen.
#include <cmath>

#include "render/albedo_table.h"
#include "render/lobe.h"
#include "render/sampling.h"

namespace cl::render {
namespace {

// Cosine sampling shared by every reflection lobe of this file: Lambert's (lobe.h).
bool sample_cosine_reflection(Vec3 wi, Vec3 u, LobeSample& s) { return DiffuseLobe{}.sample(wi, u, s); }

float cosine_reflection_pdf(Vec3 wi, Vec3 wo) { return DiffuseLobe{}.pdf(wi, wo); }

template <class L>
bool finish_sample(const L& lobe, Vec3 wi, LobeSample& s) {
    Rgb f = lobe.eval(wi, s.wo);
    s.weight = f * (1.0f / s.pdf);
    return true;
}

}  // namespace

// Lambert is defined inline in lobe.h (the most frequent lobe: inlined into Bsdf).

// ---- translucent ---------------------------------------------------------------------
Rgb TranslucentLobe::eval(Vec3 wi, Vec3 wo) const {
    return Rgb(wi.z * wo.z < 0 ? std::fabs(wo.z) * kInvPi : 0.0f);
}
float TranslucentLobe::pdf(Vec3 wi, Vec3 wo) const {
    return wi.z * wo.z < 0 ? std::fabs(wo.z) * kInvPi : 0.0f;
}
bool TranslucentLobe::sample(Vec3 wi, Vec3 u, LobeSample& s) const {
    if (wi.z == 0) return false;
    s.wo = sample_cosine_hemisphere(u.x, u.y);
    s.pdf = cosine_hemisphere_pdf(s.wo.z);
    if (!(s.pdf > 0)) return false;
    if (wi.z > 0) s.wo.z = -s.wo.z;
    s.weight = Rgb(1.0f);
    s.delta = false;
    s.eta = 1;
    return true;
}
Rgb TranslucentLobe::albedo(Vec3 wi) const { return Rgb(wi.z != 0 ? 1.0f : 0.0f); }

// ---- Oren-Nayar ---------------------------------------------------------------------
Rgb OrenNayarLobe::eval(Vec3 wi, Vec3 wo) const {
    if (wi.z <= 0 || wo.z <= 0) return Rgb(0.0f);
    // s / t is the cosine of the azimuth difference times sin(alpha) tan(beta) in Fujii's form.
    float s = dot(wi, wo) - wi.z * wo.z;
    float stinv = s > 0 ? s / std::max(wi.z, wo.z) : 0.0f;
    float a, b;
    float sg = std::max(0.0f, sigma);
    if (mx) {
        float s2 = sg * sg;
        a = 1.0f - 0.5f * s2 / (s2 + 0.33f);
        b = 0.45f * s2 / (s2 + 0.09f);
    } else {
        a = 1.0f / (1.0f + (kPi / 2 - 2.0f / 3.0f) * sg);
        b = sg * a;
    }
    return Rgb(std::max(0.0f, (a + b * stinv)) * wo.z * kInvPi);
}
float OrenNayarLobe::pdf(Vec3 wi, Vec3 wo) const { return cosine_reflection_pdf(wi, wo); }
bool OrenNayarLobe::sample(Vec3 wi, Vec3 u, LobeSample& s) const {
    return sample_cosine_reflection(wi, u, s) && finish_sample(*this, wi, s);
}
Rgb OrenNayarLobe::albedo(Vec3 wi) const {
    if (wi.z <= 0) return Rgb(0.0f);
    float sg = std::max(0.0f, sigma);
    // OSL sigma is unbounded: tabulate over sigma / (1 + sigma) (MaterialX roughness is in [0,1]).
    return mx ? Rgb(tabulated_albedo(AlbedoTableId::MxOrenNayar, wi.z, sg))
              : Rgb(tabulated_albedo(AlbedoTableId::OrenNayar, wi.z, sg / (1.0f + sg)));
}

// ---- Burley -------------------------------------------------------------------------
Rgb BurleyLobe::eval(Vec3 wi, Vec3 wo) const {
    if (wi.z <= 0 || wo.z <= 0) return Rgb(0.0f);
    Vec3 h = normalize(wi + wo);
    float cd = dot(wo, h);
    float fd90 = 0.5f + 2.0f * clamp01(roughness) * cd * cd;
    auto schlick = [](float c) { float m = clamp01(1.0f - c); return (m * m) * (m * m) * m; };
    float f = (1.0f + (fd90 - 1.0f) * schlick(wo.z)) * (1.0f + (fd90 - 1.0f) * schlick(wi.z));
    return Rgb(std::max(0.0f, f) * wo.z * kInvPi);
}
float BurleyLobe::pdf(Vec3 wi, Vec3 wo) const { return cosine_reflection_pdf(wi, wo); }
bool BurleyLobe::sample(Vec3 wi, Vec3 u, LobeSample& s) const {
    return sample_cosine_reflection(wi, u, s) && finish_sample(*this, wi, s);
}
Rgb BurleyLobe::albedo(Vec3 wi) const {
    if (wi.z <= 0) return Rgb(0.0f);
    return Rgb(tabulated_albedo(AlbedoTableId::Burley, wi.z, clamp01(roughness)));
}

// ---- sheen ----------------------------------------------------------------------------
Rgb SheenLobe::eval(Vec3 wi, Vec3 wo) const {
    if (wi.z <= 0 || wo.z <= 0) return Rgb(0.0f);
    Vec3 h = normalize(wi + wo);
    float r = std::max(clamp01(roughness), 1e-3f);
    float inv_r = 1.0f / r;
    float sin_h = safe_sqrt(1.0f - h.z * h.z);
    float d = (2.0f + inv_r) * std::pow(sin_h, inv_r) * (0.5f * kInvPi);
    float v = 1.0f / (4.0f * (wo.z + wi.z - wo.z * wi.z));
    float f = d * v * wo.z;
    return Rgb(std::isfinite(f) ? std::max(0.0f, f) : 0.0f);
}
float SheenLobe::pdf(Vec3 wi, Vec3 wo) const { return cosine_reflection_pdf(wi, wo); }
bool SheenLobe::sample(Vec3 wi, Vec3 u, LobeSample& s) const {
    return sample_cosine_reflection(wi, u, s) && finish_sample(*this, wi, s);
}
Rgb SheenLobe::albedo(Vec3 wi) const {
    if (wi.z <= 0) return Rgb(0.0f);
    return Rgb(tabulated_albedo(AlbedoTableId::Sheen, wi.z, clamp01(roughness)));
}

}  // namespace cl::render
