#pragma once
// The lobes under test, by name, for a roughness and an IOR: one entry per model
// and configuration of the list, shared by every analytic test.
#include <string>
#include <vector>

#include "render/hair_closures.h"
#include "render/lobe.h"

namespace cl::test {

struct NamedLobe {
    std::string name;
    render::LobeModel model;
    bool conserves_energy = true;  // directional albedo <= 1 (Burley does not)
    bool reciprocal = true;        // f(wi, wo) = f(wo, wi) (radiance-form refraction is not)
    bool delta = false;
};

inline std::vector<NamedLobe> lobe_catalog(float roughness, float ior) {
    using namespace cl::render;
    std::vector<NamedLobe> v;
    float a = std::max(roughness, 1e-4f);
    auto mf = [&](MicrofacetKind k, FresnelMode mode, bool refl, bool trans, float ax, float ay) {
        MicrofacetLobe m;
        m.mf = Microfacet(k, ax, ay);
        m.fresnel.mode = mode;
        m.fresnel.eta = ior;
        m.fresnel.cond_eta = Rgb(0.143f, 0.374f, 1.442f);
        m.fresnel.cond_k = Rgb(3.983f, 2.385f, 1.603f);
        m.fresnel.f0 = Rgb(0.04f, 0.5f, 0.9f);
        m.fresnel.f90 = Rgb(1.0f);
        m.reflect = refl;
        m.transmit = trans;
        return m;
    };
    v.push_back({"diffuse", DiffuseLobe{}});
    v.push_back({"oren_nayar", OrenNayarLobe{roughness * 2.0f, false}});
    // MaterialX's qualitative Oren-Nayar exceeds 1 by ~0.2% at grazing incidence.
    v.push_back({"oren_nayar_diffuse_bsdf", OrenNayarLobe{roughness, true}, false});
    v.push_back({"burley", BurleyLobe{roughness}, false});
    v.push_back({"translucent", TranslucentLobe{}});
    // The Neubelt-Pettineo visibility is not energy conserving at grazing angles.
    v.push_back({"sheen", SheenLobe{roughness}, false});
    v.push_back({"phong", PhongLobe{roughness > 0 ? 1.0f / (roughness * roughness) : 1e4f}});
    v.push_back({"ward", WardLobe{std::max(a, 0.02f), std::max(0.5f * a, 0.02f)}, false});
    v.push_back({"ggx_conductor", mf(MicrofacetKind::GGX, FresnelMode::Conductor, true, false, a, a)});
    v.push_back({"ggx_conductor_aniso", mf(MicrofacetKind::GGX, FresnelMode::Conductor, true, false, a, 0.5f * a + 0.05f)});
    v.push_back({"beckmann_conductor", mf(MicrofacetKind::Beckmann, FresnelMode::Conductor, true, false, a, a)});
    v.push_back({"ggx_schlick", mf(MicrofacetKind::GGX, FresnelMode::Schlick, true, false, a, a)});
    v.push_back({"ggx_dielectric", mf(MicrofacetKind::GGX, FresnelMode::Dielectric, true, true, a, a), true, false});
    v.push_back({"beckmann_dielectric", mf(MicrofacetKind::Beckmann, FresnelMode::Dielectric, true, true, a, a), true, false});
    v.push_back({"ggx_refraction_only", mf(MicrofacetKind::GGX, FresnelMode::Dielectric, false, true, a, a), true, false});
    v.push_back({"ggx_reflection_dielectric", mf(MicrofacetKind::GGX, FresnelMode::Dielectric, true, false, a, a)});
    SpecularLobe mirror;
    mirror.fresnel.mode = FresnelMode::Conductor;
    mirror.fresnel.cond_eta = Rgb(0.143f, 0.374f, 1.442f);
    mirror.fresnel.cond_k = Rgb(3.983f, 2.385f, 1.603f);
    v.push_back({"reflection", mirror, true, true, true});
    SpecularLobe glass;
    glass.fresnel.mode = FresnelMode::Dielectric;
    glass.fresnel.eta = ior;
    glass.transmit = true;
    v.push_back({"smooth_dielectric", glass, true, false, true});
    SpecularLobe refr = glass;
    refr.reflect = false;
    v.push_back({"refraction", refr, true, false, true});
    v.push_back({"transparent", TransparentLobe{}, true, true, true});
    // Hair (lobe_hair.h) in its fibre frame (x = the tangent): Cycles' roughness maps,
    // a brown absorption and a 2 degree tilt. No hair model is reciprocal.
    ChiangHairLobe hair;
    const float hv = chiang_variance(roughness), hs = chiang_logistic_scale(roughness);
    hair.v[0] = hv;
    hair.v[1] = 0.25f * hv;
    hair.v[2] = 4.0f * hv;
    hair.s[0] = hair.s[1] = hair.s[2] = hs;
    hair.eta = std::max(ior, 1.0f);
    hair.sigma_a = Rgb(0.2f, 0.5f, 1.1f);
    hair.set_tilt(0.035f);
    v.push_back({"hair_chiang", hair, true, false});
    CyclesHairLobe kajiya;
    kajiya.roughness1 = kajiya.roughness2 = roughness;
    v.push_back({"hair_reflection", kajiya, true, false});
    kajiya.transmit = true;
    v.push_back({"hair_transmission", kajiya, true, false});
    return v;
}

}  // namespace cl::test
