// Rough reflection and transmission on GGX / Beckmann microfacets (Walter et al. 2007),
// with the separable Smith G of microfacet.h and no energy compensation (as Mitsuba).
#include <cmath>

#include "render/albedo_table.h"
#include "render/lobe.h"

namespace cl::render {
namespace {

// Mirror across the tangent plane: a ray from below is handled as one from above with
// the inverse IOR. D and G are symmetric under this, so nothing else changes.
inline Vec3 flip_z(Vec3 v) { return {v.x, v.y, -v.z}; }

// IOR that reproduces a normal-incidence reflectance f0 (Schlick refraction).
inline float ior_from_f0(float f0) {
    float s = std::sqrt(std::min(std::max(f0, 0.0f), 0.999f));
    return (1.0f + s) / (1.0f - s);
}

}  // namespace

// Schlick derives the refraction IOR from f0 (MaterialX).
float FresnelParams::refraction_eta() const {
    if (mode == FresnelMode::Schlick) return ior_from_f0(average(f0));
    return eta > 0 ? eta : 1.0f;
}

Rgb FresnelParams::split(Vec3 wi, bool reflect, bool transmit, Rgb rt, Rgb tt) const {
    float eta = refraction_eta();
    float c = wi.z;
    if (c < 0) {
        if (!transmit) return Rgb(0.0f);
        c = -c;
        eta = 1.0f / eta;
    }
    if (c <= 0) return Rgb(0.0f);
    Rgb F = eval(c, eta);
    Rgb a(0.0f);
    if (reflect) a += rt * F;
    if (transmit) a += tt * (Rgb(1.0f) - F);
    return a;
}

float MicrofacetLobe::reflect_prob(Rgb F) const {
    if (!transmit) return reflect ? 1.0f : 0.0f;
    if (!reflect) return 0.0f;
    float r = average(F * refl_tint), t = average((Rgb(1.0f) - F) * trans_tint);
    if (!(r + t > 0)) return 0.5f;
    return r / (r + t);
}

// f |cos_o| and the sampling density at once: the half vector, D, G1(wi) and F serve
// both, and eval() and pdf() below are this function, so the mixture's NEE value and
// the lobe's own are the same numbers. Reflection: density D_wi(h) / (4 wo.h) =
// G1(wi) D / (4 wi.z) (wi.h = wo.h), and f |cos_o| = F D G1(wi) G1(wo) / (4 wi.z) is
// that density times F G1(wo). Transmission: Walter's form in radiance (the eta^2 of
// the numerator cancels the 1/eta^2 radiance scaling), density D_wi(h) eta^2 |wo.h| /
// denom^2, and f |cos_o| is that density times (1 - F) G1(wo) / eta^2.
// sample() uses the same factorisation at the sampled normal (weight = the factor).
Rgb MicrofacetLobe::eval_pdf(Vec3 wi, Vec3 wo, float* pdf) const {
    *pdf = 0;
    float eta = fresnel.refraction_eta();
    if (wi.z < 0) {
        if (!transmit) return Rgb(0.0f);
        wi = flip_z(wi);
        wo = flip_z(wo);
        eta = 1.0f / eta;
    }
    if (wi.z <= 0 || wo.z == 0) return Rgb(0.0f);
    if (wo.z > 0) {
        if (!reflect) return Rgb(0.0f);
        Vec3 h = normalize(wi + wo);
        float wih = dot(wi, h);
        if (!(wih > 0)) return Rgb(0.0f);  // wo = -wi: no half vector
        Rgb F = fresnel.eval(wih, eta);
        float pr = transmit ? reflect_prob(F) : 1.0f;
        float density = mf.D(h) * mf.G1(wi, h) / (4.0f * wi.z);
        float v = density * mf.G1(wo, h);
        float p = pr * density;
        *pdf = std::isfinite(p) ? p : 0.0f;
        return std::isfinite(v) ? refl_tint * F * v : Rgb(0.0f);
    }
    if (!transmit || eta == 1.0f) return Rgb(0.0f);
    Vec3 h = normalize(wi + wo * eta);
    if (h.z < 0) h = -h;
    float wih = dot(wi, h), woh = dot(wo, h);
    if (wih * woh >= 0) return Rgb(0.0f);
    Rgb F = fresnel.eval(wih, eta);
    float denom = wih + eta * woh;
    float d = mf.D(h), g1i = mf.G1(wi, h);
    float v = d * (g1i * mf.G1(wo, h)) * std::fabs(wih * woh) / (wi.z * denom * denom);
    if (wih > 0) {
        float jac = eta * eta * std::fabs(woh) / (denom * denom);
        float pt = reflect ? 1.0f - reflect_prob(F) : 1.0f;
        float p = pt * (g1i * wih * d / wi.z) * jac;
        *pdf = std::isfinite(p) ? p : 0.0f;
    }
    if (!std::isfinite(v)) return Rgb(0.0f);
    return trans_tint * (Rgb(1.0f) - F) * v;
}

// The visible normal m is the half vector of the sampled pair, so the density and the
// weight follow from D(m), G1(wi, m), G1(wo, m) and F(wi.m) alone (see eval_pdf): no
// second half vector and no second Fresnel term.
bool MicrofacetLobe::sample(Vec3 wi, Vec3 u, LobeSample& s) const {
    float eta = fresnel.refraction_eta();
    bool flipped = wi.z < 0;
    if (flipped) {
        if (!transmit) return false;
        wi = flip_z(wi);
        eta = 1.0f / eta;
    }
    if (wi.z <= 0) return false;
    Vec3 m = mf.sample_visible(wi, u.x, u.y);
    float wim = dot(wi, m);
    if (wim <= 0) return false;
    // A dielectric's F comes with the refracted cosine: one evaluation serves both.
    float ct = -1.0f;  // not computed yet
    Rgb F = fresnel.mode == FresnelMode::Dielectric ? Rgb(fresnel_dielectric(wim, eta, &ct)) : fresnel.eval(wim, eta);
    float pr = transmit ? reflect_prob(F) : (reflect ? 1.0f : 0.0f);
    // D_wi(m) = G1(wi, m) wi.m D(m) / wi.z, the density of m.
    float d = mf.D(m), g1i = mf.G1(wi, m);
    Vec3 wo;
    Rgb weight;
    float pdf;
    if (u.z < pr) {
        wo = cl::render::reflect(wi, m);
        if (wo.z <= 0) return false;
        pdf = pr * (g1i * d / (4.0f * wi.z));
        weight = refl_tint * F * (mf.G1(wo, m) / pr);
        s.eta = 1;
    } else {
        if (eta == 1.0f) return false;  // straight through: no density (eval_pdf's 0)
        if (ct < 0 ? fresnel_dielectric(wim, eta, &ct) >= 1.0f : F.x >= 1.0f) return false;  // total internal reflection
        wo = normalize(-wi * (1.0f / eta) + (wim / eta - ct) * m);
        if (wo.z >= 0) return false;
        float wom = dot(wo, m);
        if (wom >= 0) return false;
        float denom = wim + eta * wom;
        float pt = 1.0f - pr;
        pdf = pt * (g1i * wim * d / wi.z) * (eta * eta * std::fabs(wom) / (denom * denom));
        weight = trans_tint * (Rgb(1.0f) - F) * (mf.G1(wo, m) / (pt * eta * eta));
        s.eta = eta;
    }
    if (!(pdf > 0) || !std::isfinite(pdf)) return false;
    s.wo = flipped ? flip_z(wo) : wo;
    s.pdf = pdf;
    s.weight = weight;
    s.delta = false;
    return is_finite(s.weight);
}

Rgb MicrofacetLobe::albedo(Vec3 wi) const {
    float c = std::fabs(wi.z);
    if (c <= 0) return Rgb(0.0f);
    AlbedoTableId id = mf.kind == MicrofacetKind::GGX ? AlbedoTableId::GGX : AlbedoTableId::Beckmann;
    // Single-scattering energy of the F = 1 lobe, times the Fresnel split at cos_i.
    float e = tabulated_albedo(id, c, std::sqrt(clamp01(std::sqrt(mf.ax * mf.ay))));
    return fresnel.split(wi, reflect, transmit, refl_tint, trans_tint) * e;
}

}  // namespace cl::render
