// The surface closures of a plan as weighted lobes, and the walk of its layers (albedo
// scaling: the base is weighted by 1 - albedo(top)).
#include <algorithm>

#include "render/closure_plan_impl.h"

namespace cl::render {

// A rough or smooth lobe with the given Fresnel, depending on alpha.
Lobe ClosurePlan::Impl::surface_lobe(const Frame& f, MicrofacetKind dist, float ax, float ay,
                                     const FresnelParams& fr, Rgb rt, Rgb tt, bool reflect, bool transmit) {
    ax = nonneg(ax);
    ay = nonneg(ay);
    // A dielectric of (nearly) unit IOR does not bend light: its smooth limit is exact.
    bool unit_ior = transmit && fr.mode == FresnelMode::Dielectric && std::fabs(fr.eta - 1.0f) < 1e-3f;
    if (std::max(ax, ay) < kDeltaAlpha || unit_ior) {
        SpecularLobe s;
        s.fresnel = fr;
        s.refl_tint = rt;
        s.trans_tint = tt;
        s.reflect = reflect;
        s.transmit = transmit;
        return Lobe{f, s};
    }
    MicrofacetLobe mfl;
    mfl.mf = Microfacet(dist, std::max(ax, kDeltaAlpha), std::max(ay, kDeltaAlpha));
    mfl.fresnel = fr;
    mfl.refl_tint = rt;
    mfl.trans_tint = tt;
    mfl.reflect = reflect;
    mfl.transmit = transmit;
    return Lobe{f, mfl};
}

// The exact dielectric Fresnel of an IOR argument; 0 (or invalid) means no interface.
FresnelParams ClosurePlan::Impl::dielectric_fresnel(float ior) {
    FresnelParams fr;
    fr.mode = FresnelMode::Dielectric;
    fr.eta = nonneg(ior);
    if (fr.eta == 0) fr.eta = 1.0f;
    return fr;
}

// dielectric_bsdf and generalized_schlick_bsdf share (N, U, reflection_tint,
// transmission_tint, rx, ry, ...); inside a layer top only their reflection remains.
void ClosurePlan::Impl::add_tinted_surface(const ClosureItem& ci, const FresnelParams& fr, Rgb w, bool in_top,
                                           const Ctx& x) const {
    Rgb rt = nonneg_rgb(getv(ci, 2, x)), tt = nonneg_rgb(getv(ci, 3, x));
    bool trans = !in_top && !is_black(tt);
    x.bsdf->add(surface_lobe(Frame(normal_arg(ci, 0, x), getv(ci, 1, x)), ci.dist, getf(ci, 4, x), getf(ci, 5, x),
                             fr, rt, tt, true, trans),
                w);
}

void ClosurePlan::Impl::add_closure(const ClosureItem& ci, Rgb w, bool in_top, const Ctx& x) const {
    Bsdf& b = *x.bsdf;
    auto frame_n = [&](uint32_t i) { return Frame(normal_arg(ci, i, x)); };
    auto rgb = [&](uint32_t i) { return nonneg_rgb(getv(ci, i, x)); };
    // The microfacet lobe of arguments (N, U, rx, ry) from index k, untinted.
    auto microfacet = [&](uint32_t k, MicrofacetKind dist, const FresnelParams& fr, bool refl, bool trans) {
        return surface_lobe(Frame(normal_arg(ci, k, x), getv(ci, k + 1, x)), dist, getf(ci, k + 2, x),
                            getf(ci, k + 3, x), fr, Rgb(1.0f), Rgb(1.0f), refl, trans);
    };
    switch (ci.model) {
        case Model::Diffuse: b.add(Lobe{frame_n(0), DiffuseLobe{}}, w); break;
        case Model::OrenNayar: b.add(Lobe{frame_n(0), OrenNayarLobe{nonneg(getf(ci, 1, x)), false}}, w); break;
        case Model::Translucent: b.add(Lobe{frame_n(0), TranslucentLobe{}}, w); break;
        case Model::Phong: b.add(Lobe{frame_n(0), PhongLobe{nonneg(getf(ci, 1, x))}}, w); break;
        case Model::Ward:
            b.add(Lobe{Frame(normal_arg(ci, 0, x), getv(ci, 1, x)), WardLobe{nonneg(getf(ci, 2, x)), nonneg(getf(ci, 3, x))}}, w);
            break;
        case Model::OslMicrofacet: {
            // microfacet(dist, N, U, xalpha, yalpha, eta, refract): 0 reflect, 1 refract, 2 both.
            FresnelParams fr = dielectric_fresnel(getf(ci, 5, x));
            int refract = int(getf(ci, 6, x));
            bool refl = refract != 1, trans = refract >= 1;
            b.add(microfacet(1, ci.dist, fr, refl, trans), w);
            break;
        }
        case Model::Reflection: {
            FresnelParams fr;
            float eta = nonneg(getf(ci, 1, x));
            fr.mode = eta > 0 ? FresnelMode::Dielectric : FresnelMode::One;
            fr.eta = eta > 0 ? eta : 1.5f;
            b.add(surface_lobe(frame_n(0), MicrofacetKind::GGX, 0, 0, fr, Rgb(1.0f), Rgb(1.0f), true, false), w);
            break;
        }
        case Model::Refraction: {
            FresnelParams fr = dielectric_fresnel(getf(ci, 1, x));
            SpecularLobe s;
            s.fresnel = fr;
            s.reflect = false;
            s.transmit = true;
            b.add(Lobe{frame_n(0), s}, w);
            break;
        }
        case Model::Transparent: b.add(Lobe{Frame(x.sp->N), TransparentLobe{}}, w); break;
        case Model::Emission: b.emission += w; break;
        case Model::UniformEdf: b.emission += w * rgb(0); break;
        // Subsurface: the documented diffuse approximation, a Lambertian of the
        // given multiple-scattering albedo (radius, anisotropy and eta ignored).
        case Model::Subsurface: b.add(Lobe{Frame(x.sp->N), DiffuseLobe{}}, w * rgb(3)); break;
        case Model::SubsurfaceBssrdf: b.add(Lobe{frame_n(0), DiffuseLobe{}}, w * rgb(1)); break;
        case Model::MxOrenNayar:
            b.add(Lobe{frame_n(0), OrenNayarLobe{nonneg(getf(ci, 2, x)), true}}, w * rgb(1));
            break;
        case Model::Burley: b.add(Lobe{frame_n(0), BurleyLobe{nonneg(getf(ci, 2, x))}}, w * rgb(1)); break;
        case Model::TranslucentBsdf: b.add(Lobe{frame_n(0), TranslucentLobe{}}, w * rgb(1)); break;
        case Model::Sheen: b.add(Lobe{frame_n(0), SheenLobe{nonneg(getf(ci, 2, x))}}, w * rgb(1)); break;
        case Model::SheenOsl: b.add(Lobe{frame_n(0), SheenLobe{nonneg(getf(ci, 1, x))}}, w); break;
        case Model::Velvet: b.add(Lobe{frame_n(0), SheenLobe{nonneg(getf(ci, 1, x))}}, w); break;
        case Model::Dielectric: {
            // dielectric_bsdf(N, U, reflection_tint, transmission_tint, rx, ry, ior, dist)
            FresnelParams fr = dielectric_fresnel(getf(ci, 6, x));
            add_tinted_surface(ci, fr, w, in_top, x);
            break;
        }
        case Model::Conductor: {
            // conductor_bsdf(N, U, rx, ry, ior, extinction, dist)
            FresnelParams fr;
            fr.cond_eta = rgb(4);
            fr.cond_k = rgb(5);
            // eta = 0, k = 1 (a perfect mirror) gives exactly F = 1 at every cosine, FTZ
            // or not (fresnel.h, test_conductor_unit.cpp): mode One skips that arithmetic per
            // sample with the same bits.
            fr.mode = conductor_is_unit(fr.cond_eta, fr.cond_k) ? FresnelMode::One : FresnelMode::Conductor;
            b.add(microfacet(0, ci.dist, fr, true, false), w);
            break;
        }
        case Model::Schlick: {
            // generalized_schlick_bsdf(N, U, rt, tt, rx, ry, f0, f90, exponent, dist)
            FresnelParams fr;
            fr.mode = FresnelMode::Schlick;
            fr.f0 = rgb(6);
            fr.f90 = rgb(7);
            fr.exponent = nonneg(getf(ci, 8, x));
            add_tinted_surface(ci, fr, w, in_top, x);
            break;
        }
        case Model::MultiGGXAniso: {
            FresnelParams fr;  // F = 1, tinted by C (single scattering only)
            b.add(microfacet(0, MicrofacetKind::GGX, fr, true, false), w * rgb(4));
            break;
        }
        case Model::MultiGGXGlass: {
            FresnelParams fr = dielectric_fresnel(getf(ci, 2, x));
            float a = getf(ci, 1, x);
            b.add(surface_lobe(frame_n(0), MicrofacetKind::GGX, a, a, fr, Rgb(1.0f), Rgb(1.0f), true, !in_top),
                  w * rgb(3));
            break;
        }
        case Model::F82Tint: {
            // microfacet_f82_tint(dist, N, T, ax, ay, f0, f82): Schlick with f0 (f82 ignored).
            FresnelParams fr;
            fr.mode = FresnelMode::Schlick;
            fr.f0 = rgb(5);
            b.add(microfacet(1, ci.dist, fr, true, false), w);
            break;
        }
        case Model::Hair: {
            HairArgs a;
            a.count = std::min(ci.nargs, HairArgs::kMax);
            for (uint32_t i = 0; i < a.count; ++i) a.arg[i] = getv(ci, i, x);
            a.N = normal_arg(ci, 0, x);
            a.dPdu = x.sp->dPdu;
            b.add(hair_lobe(ci.hair, a), w);
            break;
        }
        case Model::AnisotropicVdf:
        case Model::MediumVdf:
        case Model::HenyeyGreenstein:
        case Model::FournierForand:
        case Model::Draine:
        case Model::Rayleigh:
        case Model::Absorption:  // the medium inside (plan_volume.cpp), no lobe
        case Model::Ignored: break;
    }
}

void ClosurePlan::Impl::walk(uint32_t node_id, Rgb mult, bool in_top, const Ctx& x, int depth) const {
    if (depth > 64) return;  // a pathological layer nesting; the lobe cap applies anyway
    const Node& n = nodes[node_id];
    for (uint32_t i = 0; i < n.count; ++i) {
        const Item& it = items[n.begin + i];
        Rgb w = mult;
        if (it.has_weight) {
            w = w * nonneg_rgb(get(it.weight, x));
        }
        if (is_black(w)) continue;
        if (!it.is_layer) {
            add_closure(it.c, w, in_top, x);
            continue;
        }
        // Layer: albedo scaling. The top is built at unit weight to measure its albedo.
        Bsdf& b = *x.bsdf;
        size_t first = b.size();
        Rgb em0 = b.emission;
        walk(it.top, Rgb(1.0f), true, x, depth + 1);
        Rgb a = b.albedo(x.wi, first);
        for (size_t k = first; k < b.size(); ++k) b.weight(k) = b.weight(k) * w;
        b.emission = em0 + (b.emission - em0) * w;
        Rgb rest(std::max(0.0f, 1.0f - a.x), std::max(0.0f, 1.0f - a.y), std::max(0.0f, 1.0f - a.z));
        walk(it.base, w * rest, in_top, x, depth + 1);
    }
}

}  // namespace cl::render
