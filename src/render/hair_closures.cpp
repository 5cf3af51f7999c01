#include "render/hair_closures.h"

#include <algorithm>
#include <cmath>

namespace cl::render {
namespace {

inline float clamp_roughness(float r) { return r > 1e-3f ? std::min(r, 1.0f) : 1e-3f; }  // NaN -> 1e-3

// An absorption or tint channel: finite and non-negative (huge stays huge, NaN is 0).
inline float nonneg(float v) { return v > 0 ? std::min(v, 1e30f) : 0.0f; }
inline Rgb nonneg(Vec3 v) { return Rgb(nonneg(v.x), nonneg(v.y), nonneg(v.z)); }

// A fibre IOR below 1 (or unset) is no interface at all.
inline float fibre_eta(float eta) { return eta > 1 ? std::min(eta, 1e4f) : 1.0f; }

inline float arg_f(const HairArgs& a, uint32_t i) { return i < a.count ? a.arg[i].x : 0.0f; }
inline Vec3 arg_v(const HairArgs& a, uint32_t i) { return i < a.count ? a.arg[i] : Vec3(); }

inline Vec3 tangent_or_dpdu(Vec3 t, Vec3 dpdu) {
    float l2 = dot(t, t);
    return (l2 > 1e-20f && std::isfinite(l2)) ? t : dpdu;
}

// Cycles' principled hair: user roughnesses to the per-lobe variances and scales.
ChiangHairLobe cycles_chiang(Rgb sigma, float beta_m, float beta_n, float coat, float alpha, float eta) {
    ChiangHairLobe l;
    const float bm = clamp_roughness(beta_m);
    const float m0 = clamp_roughness((coat >= 0 ? std::min(coat, 1e4f) : 0.0f) * bm);
    const float v = chiang_variance(bm);
    l.v[0] = chiang_variance(m0);
    l.v[1] = 0.25f * v;
    l.v[2] = 4.0f * v;
    const float s = chiang_logistic_scale(beta_n);
    l.s[0] = l.s[1] = l.s[2] = s;
    l.sigma_a = sigma;
    l.eta = fibre_eta(eta);
    l.set_tilt(alpha);
    return l;
}

}  // namespace

std::optional<HairClosure> hair_closure_named(std::string_view name) {
    if (name == "chiang_hair_bsdf") return HairClosure::MaterialXChiang;
    if (name == "hair_chiang") return HairClosure::CyclesChiang;
    if (name == "hair_huang") return HairClosure::CyclesHuang;
    if (name == "hair_reflection") return HairClosure::CyclesReflection;
    if (name == "hair_transmission") return HairClosure::CyclesTransmission;
    return std::nullopt;
}

const char* hair_closure_note(HairClosure c) {
    if (c == HairClosure::CyclesHuang)
        return "closure hair_huang is approximated by the Chiang hair model (circular fibre, aspect_ratio ignored, "
               "roughness as both Chiang roughnesses)";
    return nullptr;
}

float chiang_variance(float beta_m) {
    const float b = clamp_roughness(beta_m);
    const float m = 0.726f * b + 0.812f * b * b + 3.7f * std::pow(b, 20.0f);
    return m * m;
}

float chiang_logistic_scale(float beta_n) {
    const float b = clamp_roughness(beta_n);
    return 0.62665707f * (0.265f * b + 1.194f * b * b + 5.372f * std::pow(b, 22.0f));  // sqrt(pi / 8)
}

Frame fibre_frame(Vec3 normal, Vec3 tangent) {
    Frame f(normal);
    float l2 = dot(tangent, tangent);
    if (!(l2 > 1e-20f) || !std::isfinite(l2)) return f;
    Vec3 s = tangent * (1.0f / std::sqrt(l2));
    Vec3 n = normal - dot(normal, s) * s;
    float n2 = dot(n, n);
    if (!(n2 > 1e-12f)) return f;
    f.s = s;
    f.n = n * (1.0f / std::sqrt(n2));
    f.t = cross(f.n, f.s);
    return f;
}

Lobe hair_lobe(HairClosure c, const HairArgs& a) {
    switch (c) {
        case HairClosure::MaterialXChiang: {
            // chiang_hair_bsdf(N, curve_direction, tint_R, tint_TT, tint_TRT, ior,
            //                  nu_R, nu_TT, nu_TRT, s_R, s_TT, s_TRT, cuticle_angle, sigma_a)
            ChiangHairLobe l;
            for (int p = 0; p < 3; ++p) {
                l.tint[p] = nonneg(arg_v(a, 2 + uint32_t(p)));
                l.v[p] = clamp_roughness(arg_f(a, 6 + uint32_t(p)));
                l.s[p] = clamp_roughness(arg_f(a, 9 + uint32_t(p)));
            }
            l.eta = fibre_eta(arg_f(a, 5));
            l.set_tilt(arg_f(a, 12) * kPi - kPi / 2);
            l.sigma_a = nonneg(arg_v(a, 13));
            return Lobe{fibre_frame(a.N, tangent_or_dpdu(arg_v(a, 1), a.dPdu)), l};
        }
        case HairClosure::CyclesChiang:
            // hair_chiang(N, sigma, roughnessu, roughnessv, coat, alpha, eta)
            return Lobe{fibre_frame(a.N, a.dPdu), cycles_chiang(nonneg(arg_v(a, 1)), arg_f(a, 2), arg_f(a, 3),
                                                                 arg_f(a, 4), arg_f(a, 5), arg_f(a, 6))};
        case HairClosure::CyclesHuang: {
            // hair_huang(N, sigma, roughness, tilt, eta, aspect_ratio, r_lobe, tt_lobe, trt_lobe)
            const float r = arg_f(a, 2);
            ChiangHairLobe l = cycles_chiang(nonneg(arg_v(a, 1)), r, r, 1.0f, arg_f(a, 3), arg_f(a, 4));
            for (int p = 0; p < 3; ++p) l.tint[p] = Rgb(nonneg(arg_f(a, 6 + uint32_t(p))));
            return Lobe{fibre_frame(a.N, a.dPdu), l};
        }
        case HairClosure::CyclesReflection:
        case HairClosure::CyclesTransmission: {
            // hair_reflection / hair_transmission(N, roughnessu, roughnessv, T, offset)
            CyclesHairLobe l;
            l.roughness1 = clamp_roughness(arg_f(a, 1));
            l.roughness2 = clamp_roughness(arg_f(a, 2));
            l.offset = std::isfinite(arg_f(a, 4)) ? arg_f(a, 4) : 0.0f;
            l.transmit = c == HairClosure::CyclesTransmission;
            return Lobe{fibre_frame(a.N, tangent_or_dpdu(arg_v(a, 3), a.dPdu)), l};
        }
    }
    return Lobe{Frame(a.N), CyclesHairLobe{}};
}

}  // namespace cl::render
