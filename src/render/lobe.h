#pragma once
// The lobe interface: every BSDF of the catalog as a small value type with the same
// four operations, in the lobe's local frame (+z = its normal):
//   eval(wi, wo)            f(wi, wo) |cos_o|   (the cosine-weighted BSDF value)
//   pdf(wi, wo)             solid-angle density of sample() (0 for delta lobes)
//   sample(wi, u, out)      draws wo; sets out.weight = eval / pdf (or the delta weight)
//   albedo(wi)              directional albedo, for lobe selection and layer() weights
// wi points towards the viewer (previous vertex), wo towards the light (next vertex),
// as in the reference README 1.6. `Lobe` wraps them in a std::variant with the frame:
// no virtual calls and no heap allocation per hit.
#include <cfloat>
#include <type_traits>
#include <variant>

#include "render/fresnel.h"
#include "render/math.h"
#include "render/microfacet.h"
#include "render/sampling.h"

// The four operations of a smooth (non-delta) lobe, declared alike in every model.
#define CL_SMOOTH_LOBE_OPERATIONS                        \
    static constexpr bool kDelta = false;                \
    Rgb eval(Vec3 wi, Vec3 wo) const;                    \
    float pdf(Vec3 wi, Vec3 wo) const;                   \
    bool sample(Vec3 wi, Vec3 u, LobeSample& s) const;   \
    Rgb albedo(Vec3 wi) const

// The same operations for a model whose eval and pdf share their work: it defines
// eval_pdf() (both at once, the same values), and eval() and pdf() forward to it.
#define CL_FUSED_SMOOTH_LOBE_OPERATIONS                                                   \
    static constexpr bool kDelta = false;                                                 \
    Rgb eval_pdf(Vec3 wi, Vec3 wo, float* pdf) const;                                     \
    Rgb eval(Vec3 wi, Vec3 wo) const {                                                    \
        float unused;                                                                     \
        return eval_pdf(wi, wo, &unused);                                                 \
    }                                                                                     \
    float pdf(Vec3 wi, Vec3 wo) const {                                                   \
        float p;                                                                          \
        eval_pdf(wi, wo, &p);                                                             \
        return p;                                                                         \
    }                                                                                     \
    bool sample(Vec3 wi, Vec3 u, LobeSample& s) const;                                    \
    Rgb albedo(Vec3 wi) const

#include "render/lobe_hair.h"  // uses the macros above

namespace cl::render {

struct LobeSample {
    Vec3 wo;
    Rgb weight;       // eval / pdf for smooth lobes; the full throughput factor for delta
    float pdf = 0;    // 0 for delta lobes
    float eta = 1;    // relative IOR crossed (eta_t / eta_i), 1 unless refracted
    bool delta = false;
    bool pass_through = false;  // straight through a transparent lobe: not a scattering vertex
};

// Completes a smooth lobe's sample once s.wo is drawn: pdf, weight = eval / pdf.
template <class L>
bool finish_smooth_sample(const L& lobe, Vec3 wi, LobeSample& s) {
    s.pdf = lobe.pdf(wi, s.wo);
    if (!(s.pdf > 0)) return false;
    s.weight = lobe.eval(wi, s.wo) * (1.0f / s.pdf);
    s.delta = false;
    s.eta = 1;
    return is_finite(s.weight);
}

// Lambertian reflection, f = 1/pi. Also the documented approximation of subsurface.
// Defined here, inline: Bsdf's loops then read only the z of the local directions.
struct DiffuseLobe {
    CL_SMOOTH_LOBE_OPERATIONS;
};
inline Rgb DiffuseLobe::eval(Vec3 wi, Vec3 wo) const { return Rgb((wi.z > 0 && wo.z > 0) ? wo.z * kInvPi : 0.0f); }
inline float DiffuseLobe::pdf(Vec3 wi, Vec3 wo) const { return (wi.z > 0 && wo.z > 0) ? wo.z * kInvPi : 0.0f; }
inline bool DiffuseLobe::sample(Vec3 wi, Vec3 u, LobeSample& s) const {
    if (wi.z <= 0) return false;
    s.wo = sample_cosine_hemisphere(u.x, u.y);
    s.pdf = cosine_hemisphere_pdf(s.wo.z);
    s.delta = false;
    s.eta = 1;
    s.weight = Rgb(1.0f);
    return s.pdf > 0;
}
inline Rgb DiffuseLobe::albedo(Vec3 wi) const { return Rgb(wi.z > 0 ? 1.0f : 0.0f); }

// Lambertian transmission to the other side of N, from either side.
struct TranslucentLobe {
    CL_SMOOTH_LOBE_OPERATIONS;
};

// Oren-Nayar. `mx` selects MaterialX's qualitative model (roughness r: sigma^2 = r^2,
// A = 1 - 0.5 s2/(s2+0.33), B = 0.45 s2/(s2+0.09)); otherwise OSL's oren_nayar, the
// energy-bounded form of Fujii (A = 1/(1 + (pi/2 - 2/3) sigma), B = sigma A).
struct OrenNayarLobe {
    float sigma = 0;
    bool mx = false;
    CL_SMOOTH_LOBE_OPERATIONS;
};

// Disney / Burley diffuse (not energy conserving: grazing retro-reflection exceeds 1).
struct BurleyLobe {
    float roughness = 0;
    CL_SMOOTH_LOBE_OPERATIONS;
};

// Sheen: Conty-Kulla "Charlie" distribution with the Neubelt-Pettineo visibility,
// cosine-sampled (MaterialX sheen_bsdf, both modes).
struct SheenLobe {
    float roughness = 0.3f;
    CL_SMOOTH_LOBE_OPERATIONS;
};

// Normalised Phong around the mirror direction: f = (n+2)/(2 pi) cos^n(alpha_r).
struct PhongLobe {
    float exponent = 1;
    CL_SMOOTH_LOBE_OPERATIONS;
};

// Anisotropic Ward (the normalisation of Walter 2005), tangent along the frame's s.
struct WardLobe {
    float ax = 0.1f, ay = 0.1f;
    CL_SMOOTH_LOBE_OPERATIONS;
};

// How a reflective lobe weights reflection against transmission.
enum class FresnelMode : uint8_t {
    One,         // F = 1 (perfect mirror, albedo tables)
    Dielectric,  // exact dielectric, relative IOR eta
    Conductor,   // exact conductor, complex IOR (per channel)
    Schlick,     // generalised Schlick f0, f90, exponent; refraction IOR from f0
};

struct FresnelParams {
    FresnelMode mode = FresnelMode::One;
    float eta = 1.5f;  // inside / outside IOR (dielectric and Schlick refraction)
    Rgb cond_eta, cond_k;
    Rgb f0, f90 = Rgb(1.0f);
    float exponent = 5.0f;
    // F at |cos| = c for a ray from the side where the relative IOR is eta_rel.
    Rgb eval(float c, float eta_rel) const;
    // Relative IOR of refraction from the outside (Schlick: derived from f0).
    float refraction_eta() const;
    // The energy split seen from local wi (+z = normal): rt F + tt (1 - F) over the
    // parts the lobe has, F at |cos_i|; 0 from below unless it transmits.
    Rgb split(Vec3 wi, bool reflect, bool transmit, Rgb rt, Rgb tt) const;
};

// Inline: it runs two to three times per microfacet vertex, from several lobes' files;
// always, as GCC keeps it out of line for its size otherwise (a call, and its result
// back through two registers).
[[gnu::always_inline]] inline Rgb FresnelParams::eval(float c, float eta_rel) const {
    switch (mode) {
        case FresnelMode::One: return Rgb(1.0f);
        case FresnelMode::Dielectric: return Rgb(fresnel_dielectric(c, eta_rel));
        case FresnelMode::Conductor: return fresnel_conductor(c, cond_eta, cond_k);
        case FresnelMode::Schlick: {
            // Beyond the critical angle of the derived IOR, everything reflects.
            if (eta_rel < 1.0f && fresnel_dielectric(c, eta_rel) >= 1.0f) return Rgb(1.0f);
            Rgb f = fresnel_schlick(c, f0, f90, exponent);
            return {clamp01(f.x), clamp01(f.y), clamp01(f.z)};
        }
    }
    return Rgb(1.0f);
}

// Rough reflection and/or transmission on a microfacet distribution (Walter et al.
// 2007), visible-normal sampled. Two-sided when it transmits (eta inverts from below).
struct MicrofacetLobe {
    Microfacet mf;
    FresnelParams fresnel;
    Rgb refl_tint = Rgb(1.0f), trans_tint = Rgb(1.0f);
    bool reflect = true, transmit = false;
    CL_FUSED_SMOOTH_LOBE_OPERATIONS;  // eval_pdf shares the half vector, D, G1 and F
    // Probability of choosing reflection given F at the sampled microfacet.
    float reflect_prob(Rgb F) const;
};

// Smooth (delta) mirror and/or refraction: the alpha -> 0 limit of MicrofacetLobe,
// plus OSL's reflection() and refraction(). Refraction scales radiance by 1/eta^2.
struct SpecularLobe {
    static constexpr bool kDelta = true;
    FresnelParams fresnel;
    Rgb refl_tint = Rgb(1.0f), trans_tint = Rgb(1.0f);
    bool reflect = true, transmit = false;
    Rgb eval(Vec3, Vec3) const { return Rgb(0.0f); }
    float pdf(Vec3, Vec3) const { return 0.0f; }
    // Inline for a perfect mirror (F = 1, no transmission), the rest out of line.
    bool sample(Vec3 wi, Vec3 u, LobeSample& s) const;
    Rgb albedo(Vec3 wi) const;

private:
    bool sample_general(Vec3 wi, Vec3 u, LobeSample& s) const;
    // The reflection of a lobe that does not transmit, with reflectance F.
    bool sample_mirror(Vec3 wi, Rgb F, LobeSample& s) const;
};

[[gnu::always_inline]] inline bool SpecularLobe::sample_mirror(Vec3 wi, Rgb F, LobeSample& s) const {
    // Reflection has probability r / (r + 0) = 1 exactly for a positive finite r, and
    // its weight is refl_tint F / 1; the same floats without the two divisions. (An
    // infinite r made that probability NaN and the sample fail.)
    const float r = reflect ? average(F * refl_tint) : 0.0f;
    if (!(r > 0) || !(r <= FLT_MAX)) return false;
    s.delta = true;
    s.pdf = 0;
    s.wo = Vec3(-wi.x, -wi.y, wi.z);
    s.weight = refl_tint * F;
    s.eta = 1;
    return is_finite(s.weight);
}

inline bool SpecularLobe::sample(Vec3 wi, Vec3 u, LobeSample& s) const {
    if (fresnel.mode == FresnelMode::One && !transmit) {
        // What sample_general gives here: from below (or at c = wi.z = 0) nothing; else
        // F = 1 whatever the IOR (total internal reflection also sets 1), and no
        // refracted cosine is needed.
        if (wi.z <= 0) return false;
        return sample_mirror(wi, Rgb(1.0f), s);
    }
    return sample_general(wi, u, s);
}

// Straight-through transmission (transparent, transparent_bsdf): wo = -wi, weight 1.
// The integrator treats it as no vertex at all (cutouts, opacity): shadow rays pass
// with its weight, and a path through it keeps the previous vertex's MIS state.
struct TransparentLobe {
    static constexpr bool kDelta = true;
    Rgb eval(Vec3, Vec3) const { return Rgb(0.0f); }
    float pdf(Vec3, Vec3) const { return 0.0f; }
    bool sample(Vec3 wi, Vec3 u, LobeSample& s) const;
    Rgb albedo(Vec3) const { return Rgb(1.0f); }
};

using LobeModel = std::variant<DiffuseLobe, TranslucentLobe, OrenNayarLobe, BurleyLobe, SheenLobe,
                               PhongLobe, WardLobe, MicrofacetLobe, SpecularLobe, TransparentLobe,
                               ChiangHairLobe, CyclesHairLobe>;

// Calls f with the model's alternative. std::visit on a variant of more than 11
// alternatives (libstdc++ 12, "these go to eleven") calls through a table of function
// pointers that nothing inlines through; this switch lets the compiler inline the
// inline models (diffuse, the delta lobes' constants) at the call site, and call the
// others directly.
template <class F>
[[gnu::always_inline]] inline decltype(auto) visit_model(const LobeModel& m, F&& f) {
    static_assert(std::variant_size_v<LobeModel> == 12, "visit_model lists every alternative");
#define CL_LOBE_MODEL_CASE(I) \
    case I: return f(*std::get_if<I>(&m));
    switch (m.index()) {
        CL_LOBE_MODEL_CASE(0)
        CL_LOBE_MODEL_CASE(1)
        CL_LOBE_MODEL_CASE(2)
        CL_LOBE_MODEL_CASE(3)
        CL_LOBE_MODEL_CASE(4)
        CL_LOBE_MODEL_CASE(5)
        CL_LOBE_MODEL_CASE(6)
        CL_LOBE_MODEL_CASE(7)
        CL_LOBE_MODEL_CASE(8)
        CL_LOBE_MODEL_CASE(9)
        CL_LOBE_MODEL_CASE(10)
        default: break;  // 11; the alternatives cannot throw, so never valueless
    }
#undef CL_LOBE_MODEL_CASE
    return f(*std::get_if<11>(&m));
}

// A lobe placed in the world: model plus its shading frame. World-space operations.
struct Lobe {
    Frame frame;
    LobeModel model;

    bool is_delta() const {
        return visit_model(model, [](const auto& m) { return std::decay_t<decltype(m)>::kDelta; });
    }
    // Each operation transforms its directions to the local frame inside the model's
    // case, not before the dispatch: an inline model that reads only the local z (the
    // diffuse lobe) then costs one dot product per direction instead of three, as the
    // unused x and y are dead code there. The same values either way.
    Rgb eval(Vec3 wi, Vec3 wo) const {
        return visit_model(model, [&](const auto& m) { return m.eval(frame.to_local(wi), frame.to_local(wo)); });
    }
    float pdf(Vec3 wi, Vec3 wo) const {
        return visit_model(model, [&](const auto& m) { return m.pdf(frame.to_local(wi), frame.to_local(wo)); });
    }
    // eval and pdf together; models with shared work define their own eval_pdf.
    // eval_pdf and sample are always inline: in Bsdf's loops the frame transforms and
    // the model's call then take their operands from registers.
    [[gnu::always_inline]] Rgb eval_pdf(Vec3 wi, Vec3 wo, float* pdf) const {
        return visit_model(model, [&](const auto& m) { return eval_pdf_as(m, wi, wo, pdf); });
    }
    [[gnu::always_inline]] bool sample(Vec3 wi, Vec3 u, LobeSample& s) const {
        return visit_model(model, [&](const auto& m) { return sample_as(m, wi, u, s); });
    }
    // eval_pdf and sample with the model m (this lobe's, known to the caller), without
    // the dispatch; m may also be the LobeModel itself (dispatched).
    template <class M>
    [[gnu::always_inline]] Rgb eval_pdf_as(const M& m, Vec3 wi, Vec3 wo, float* pdf) const {
        if constexpr (std::is_same_v<M, LobeModel>) {
            return eval_pdf(wi, wo, pdf);
        } else {
            const Vec3 a = frame.to_local(wi), b = frame.to_local(wo);
            if constexpr (requires { m.eval_pdf(a, b, pdf); }) {
                return m.eval_pdf(a, b, pdf);
            } else {
                *pdf = m.pdf(a, b);
                return m.eval(a, b);
            }
        }
    }
    template <class M>
    [[gnu::always_inline]] bool sample_as(const M& m, Vec3 wi, Vec3 u, LobeSample& s) const {
        if constexpr (std::is_same_v<M, LobeModel>) {
            return sample(wi, u, s);
        } else {
            if (!m.sample(frame.to_local(wi), u, s)) return false;
            s.wo = normalize(frame.to_world(s.wo));
            return true;
        }
    }
    Rgb albedo(Vec3 wi) const {
        return visit_model(model, [&](const auto& m) { return m.albedo(frame.to_local(wi)); });
    }
};

}  // namespace cl::render
