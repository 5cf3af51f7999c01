// Analytic tests of every lobe: sampling against pdf (chi-square), energy bound,
// reciprocity, the albedo() estimate, and the extremes grid.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstring>
#include <set>
#include <type_traits>

#include "chi2.h"
#include "lobe_catalog.h"
#include "render/bsdf.h"

using namespace cl::render;
using namespace cl::test;

namespace {

Vec3 dir_from_cos(float c, float phi = 0.3f) {
    float s = safe_sqrt(1.0f - c * c);
    return {s * std::cos(phi), s * std::sin(phi), c};
}

// Directional albedo (energy) by stratified sampling of the lobe itself: the mean of
// the weights, with the radiance-form 1/eta^2 of refraction undone (times s.eta^2).
Rgb mc_albedo(const LobeModel& lobe, Vec3 wi, int strata = 256) {
    Rng rng(11, 5);
    double acc[3] = {0, 0, 0};
    for (int a = 0; a < strata; ++a)
        for (int b = 0; b < strata; ++b) {
            Vec3 u((a + rng.next()) / strata, (b + rng.next()) / strata, rng.next());
            LobeSample s;
            if (std::visit([&](const auto& m) { return m.sample(wi, u, s); }, lobe))
                for (int c = 0; c < 3; ++c) acc[c] += s.weight[c] * s.eta * s.eta;
        }
    double n = double(strata) * strata;
    return Rgb(float(acc[0] / n), float(acc[1] / n), float(acc[2] / n));
}

}  // namespace

TEST_CASE("lobes: sampling matches pdf (chi-square)", "[lobes][chi2]") {
    // 20 lobes x 3 roughnesses x 3 incidences: Bonferroni-corrected significance.
    const double alpha = 1e-3 / 180;
    for (float rough : {0.15f, 0.5f, 1.0f})
        for (const NamedLobe& l : lobe_catalog(rough, 1.5f)) {
            if (l.delta) continue;
            for (float c : {0.95f, 0.5f, -0.4f}) {
                bool two_sided = l.name.find("dielectric") != std::string::npos ||
                                 l.name.find("refraction") != std::string::npos || l.name == "translucent";
                if (c < 0 && !two_sided) continue;
                Chi2Result r = chi2_test(l.model, dir_from_cos(c), 100000);
                INFO(l.name << " roughness " << rough << " cos_i " << c << ": chi2 " << r.statistic << " dof " << r.dof
                            << " p " << r.p_value << " " << r.message << " pdf integral " << r.pdf_integral
                            << " sampled fraction " << r.sample_fraction);
                CHECK(r.p_value > alpha);
                // The pdf integrates to the probability that sampling succeeds.
                CHECK(r.pdf_integral == Approx(r.sample_fraction).margin(0.01));
            }
        }
}

TEST_CASE("lobes: energy bound and albedo estimate", "[lobes][energy]") {
    for (float rough : {0.05f, 0.3f, 0.7f, 1.0f})
        for (const NamedLobe& l : lobe_catalog(rough, 1.5f))
            for (float c : {1.0f, 0.7f, 0.3f, 0.05f}) {
                Vec3 wi = dir_from_cos(c);
                Rgb a = mc_albedo(l.model, wi);
                Rgb est = std::visit([&](const auto& m) { return m.albedo(wi); }, l.model);
                INFO(l.name << " roughness " << rough << " cos_i " << c << ": MC albedo " << a.x << " " << a.y << " "
                            << a.z << ", albedo() " << est.x << " " << est.y << " " << est.z);
                if (l.conserves_energy) CHECK(max_comp(a) <= 1.0f + 1e-3f);
                CHECK(min_comp(a) >= 0.0f);
                // albedo() steers selection and layering: within 0.05 of the truth for the
                // models it tabulates exactly (isotropic, no Fresnel). Fresnel-weighted
                // microfacets use E(cos_i, alpha) F(cos_i), a documented approximation that
                // is only checked to be a bounded, non-negative weight.
                static const std::set<std::string> exact = {"diffuse", "oren_nayar", "oren_nayar_diffuse_bsdf",
                                                            "burley", "translucent", "sheen", "phong", "reflection",
                                                            "smooth_dielectric", "refraction", "transparent",
                                                            "hair_chiang", "hair_reflection", "hair_transmission"};
                if (exact.count(l.name)) {
                    for (int ch = 0; ch < 3; ++ch) CHECK(est[ch] == Approx(a[ch]).margin(0.05));
                } else {
                    CHECK(min_comp(est) >= 0.0f);
                    CHECK(max_comp(est) <= 1.0f + 1e-3f);
                }
            }
}

TEST_CASE("lobes: Lambert and F = 1 GGX albedos have their closed forms", "[lobes][energy]") {
    Rgb a = mc_albedo(DiffuseLobe{}, dir_from_cos(0.4f));
    CHECK(a.x == Approx(1.0f).margin(1e-4));
    // Mitsuba's rough conductor with F = 1, alpha 0.7 at normal incidence (README 2): 0.5037.
    MicrofacetLobe m;
    m.mf = Microfacet(MicrofacetKind::GGX, 0.7f, 0.7f);
    CHECK(mc_albedo(m, dir_from_cos(0.999f), 384).x == Approx(0.5037f).margin(0.002));
}

TEST_CASE("lobes: reciprocity", "[lobes]") {
    Rng rng(5, 9);
    for (const NamedLobe& l : lobe_catalog(0.4f, 1.5f)) {
        if (!l.reciprocal || l.delta) continue;
        for (int i = 0; i < 200; ++i) {
            Vec3 a = dir_from_cos(0.02f + 0.98f * rng.next(), kTwoPi * rng.next());
            Vec3 b = dir_from_cos(0.02f + 0.98f * rng.next(), kTwoPi * rng.next());
            Rgb fab = std::visit([&](const auto& m) { return m.eval(a, b); }, l.model) * (1.0f / b.z);
            Rgb fba = std::visit([&](const auto& m) { return m.eval(b, a); }, l.model) * (1.0f / a.z);
            INFO(l.name);
            for (int c = 0; c < 3; ++c) CHECK(fab[c] == Approx(fba[c]).epsilon(1e-3).margin(1e-6));
        }
    }
}

TEST_CASE("lobes: rough dielectric transmission obeys the radiance-form eta^2 relation", "[lobes]") {
    // Radiance form: f(wi, wo) / eta_o^2 ... i.e. f(wi -> wo) eta_i^2 ... Walter's
    // reciprocity: f_t(wi, wo) / eta_o^2 = f_t(wo, wi) / eta_i^2 for the importance form;
    // the radiance form carries 1/eta^2, so f(wi, wo) = f(wo, wi) here when both sides'
    // factors are applied: check f(a, b) eta_b^2... with the lobe from outside (eta 1.5).
    for (const NamedLobe& l : lobe_catalog(0.4f, 1.5f)) {
        if (l.name != "ggx_dielectric") continue;
        Vec3 a = dir_from_cos(0.8f, 0.2f), b = dir_from_cos(-0.6f, 2.5f);
        Rgb fab = std::visit([&](const auto& m) { return m.eval(a, b); }, l.model) * (1.0f / std::fabs(b.z));
        Rgb fba = std::visit([&](const auto& m) { return m.eval(b, a); }, l.model) * (1.0f / std::fabs(a.z));
        REQUIRE(fab.x > 0);
        // a is outside (IOR 1), b inside (1.5): radiance-form f(a->b) / f(b->a) = 1 / 1.5^2.
        CHECK(fab.x / fba.x == Approx(1.0f / 2.25f).epsilon(1e-3));
    }
}

TEST_CASE("lobes: extremes never give NaN, Inf or negative values", "[lobes][extremes]") {
    const float roughs[] = {0.0f, 1e-7f, 1e-3f, 0.5f, 1.0f};
    const float iors[] = {1.0f, 1.0001f, 1.5f, 50.0f};
    const float coss[] = {0.0f, 1e-7f, 0.5f, 1.0f, -1e-7f, -0.5f, -1.0f};
    const float weights[] = {0.0f, 1e-30f, 1e30f};
    Rng rng(3, 3);
    size_t checked = 0;
    for (float rough : roughs)
        for (float ior : iors)
            for (const NamedLobe& l : lobe_catalog(rough, ior))
                for (float w : weights) {
                    Bsdf bsdf;
                    bsdf.clear();
                    bsdf.add(Lobe{Frame(Vec3(0, 0, 1)), l.model}, Rgb(w));
                    for (float ci : coss) {
                        Vec3 wi = dir_from_cos(ci);
                        bsdf.prepare(wi);
                        for (float co : coss) {
                            Vec3 wo = dir_from_cos(co, 2.0f);
                            float pdf = -1;
                            Rgb f = bsdf.eval(wi, wo, &pdf);
                            INFO(l.name << " rough " << rough << " ior " << ior << " w " << w << " cos_i " << ci
                                        << " cos_o " << co);
                            REQUIRE(is_finite(f));
                            REQUIRE(min_comp(f) >= 0);
                            REQUIRE(std::isfinite(pdf));
                            REQUIRE(pdf >= 0);
                            Rgb a = std::visit([&](const auto& m) { return m.albedo(wi); }, l.model);
                            REQUIRE(is_finite(a));
                            REQUIRE(min_comp(a) >= 0);
                            ++checked;
                        }
                        for (int k = 0; k < 16; ++k) {
                            BsdfSample s;
                            Vec3 u(rng.next(), rng.next(), rng.next());
                            if (!bsdf.sample(wi, rng.next(), u, s)) continue;
                            INFO(l.name << " rough " << rough << " ior " << ior << " w " << w << " cos_i " << ci);
                            REQUIRE(is_finite(s.weight));
                            REQUIRE(min_comp(s.weight) >= 0);
                            REQUIRE(std::isfinite(s.pdf));
                            REQUIRE(s.pdf >= 0);
                            REQUIRE(is_finite(s.wo));
                        }
                    }
                }
    CHECK(checked > 10000);
}

// eval() and pdf() of the microfacet lobes are eval_pdf() itself, so the mixture's NEE
// value is the lobe's own. Its numbers against Walter et al. 2007's expressions written
// out here from D, G1, the visible-normal density and F (float rounding apart).
TEST_CASE("lobes: microfacet eval_pdf follows Walter et al. 2007", "[lobes]") {
    Rng rng(17, 2);
    size_t compared = 0;
    for (float rough : {0.05f, 0.3f, 1.0f})
        for (float ior : {1.0001f, 1.5f, 50.0f})
            for (const NamedLobe& l : lobe_catalog(rough, ior)) {
                const auto* m = std::get_if<MicrofacetLobe>(&l.model);
                if (!m) continue;
                const float eta = m->fresnel.refraction_eta();
                for (int k = 0; k < 300; ++k) {
                    Vec3 wi = dir_from_cos(0.05f + 0.95f * rng.next(), kTwoPi * rng.next());
                    Vec3 wo = dir_from_cos(2 * rng.next() - 1, kTwoPi * rng.next());
                    Rgb f_ref(0.0f);
                    float p_ref = 0;
                    if (wo.z > 0 && m->reflect) {
                        Vec3 h = normalize(wi + wo);
                        Rgb F = m->fresnel.eval(dot(wi, h), eta);
                        f_ref = m->refl_tint * F * (m->mf.D(h) * m->mf.G1(wi, h) * m->mf.G1(wo, h) / (4 * wi.z));
                        p_ref = (m->transmit ? m->reflect_prob(F) : 1.0f) * m->mf.pdf_visible(wi, h) / (4 * dot(wo, h));
                    } else if (wo.z < 0 && m->transmit) {
                        Vec3 h = normalize(wi + wo * eta);
                        if (h.z < 0) h = -h;
                        float wih = dot(wi, h), woh = dot(wo, h), denom = wih + eta * woh;
                        if (wih * woh >= 0) continue;
                        Rgb F = m->fresnel.eval(wih, eta);
                        f_ref = m->trans_tint * (Rgb(1.0f) - F) *
                                (m->mf.D(h) * m->mf.G1(wi, h) * m->mf.G1(wo, h) * std::fabs(wih * woh) / (wi.z * denom * denom));
                        p_ref = (m->reflect ? 1 - m->reflect_prob(F) : 1.0f) * m->mf.pdf_visible(wi, h) * eta * eta *
                                std::fabs(woh) / (denom * denom);
                    }
                    float p = -1;
                    Rgb f = m->eval_pdf(wi, wo, &p);
                    INFO(l.name << " rough " << rough << " ior " << ior);
                    for (int c = 0; c < 3; ++c) REQUIRE(f[c] == Approx(f_ref[c]).epsilon(1e-4).margin(1e-6));
                    REQUIRE(p == Approx(p_ref).epsilon(1e-4).margin(1e-6));
                    Rgb f_alone = m->eval(wi, wo);
                    float p_alone = m->pdf(wi, wo);
                    REQUIRE(std::memcmp(&f, &f_alone, sizeof f) == 0);
                    REQUIRE(std::memcmp(&p, &p_alone, sizeof p) == 0);
                    ++compared;
                }
            }
    CHECK(compared > 10000);
}

// A BSDF with one smooth lobe returns the lobe's own weight and density from sample()
// (no second mixture evaluation); they must agree with the mixture's eval and pdf.
TEST_CASE("bsdf: single-lobe sample agrees with the mixture eval and pdf", "[lobes]") {
    Rng rng(23, 4);
    size_t checked = 0;
    for (const NamedLobe& l : lobe_catalog(0.3f, 1.5f)) {
        if (l.delta) continue;
        Bsdf bsdf;
        bsdf.clear();
        bsdf.add(Lobe{Frame(normalize(Vec3(0.2f, -0.1f, 1.0f))), l.model}, Rgb(0.7f, 0.5f, 0.2f));
        Vec3 wi = normalize(Vec3(0.3f, 0.4f, 0.8f));
        bsdf.prepare(wi);
        for (int k = 0; k < 200; ++k) {
            BsdfSample s;
            Vec3 u(rng.next(), rng.next(), rng.next());
            if (!bsdf.sample(wi, rng.next(), u, s)) continue;
            float pdf;
            Rgb f = bsdf.eval(wi, s.wo, &pdf);
            INFO(l.name);
            REQUIRE(s.pdf == Approx(pdf).epsilon(2e-3));
            for (int c = 0; c < 3; ++c) REQUIRE(s.weight[c] == Approx(f[c] / pdf).epsilon(2e-3).margin(1e-6));
            ++checked;
        }
    }
    CHECK(checked > 1000);
}

namespace {

// The Smith G1 and D of microfacet.cpp before their rewrite (session 7): Lambda from
// the projected alpha and tan^2, G1 = 1 / (1 + Lambda), divisions by alpha^2. The
// closed forms must give these values to float rounding.
float g1_reference(const Microfacet& mf, Vec3 v, Vec3 m) {
    if (dot(v, m) * v.z <= 0) return 0.0f;
    float c2 = v.z * v.z, s2 = std::max(0.0f, 1.0f - c2);
    if (s2 <= 0) return 1.0f;
    if (c2 <= 0) return 0.0f;
    float a2 = (v.x * v.x * mf.ax * mf.ax + v.y * v.y * mf.ay * mf.ay) / s2, tan2 = s2 / c2, lambda;
    if (mf.kind == MicrofacetKind::GGX) {
        lambda = 0.5f * (std::sqrt(1.0f + a2 * tan2) - 1.0f);
    } else {
        float a = 1.0f / std::sqrt(a2 * tan2);
        lambda = a >= 1.6f ? 0.0f : (1.0f - 1.259f * a + 0.396f * a * a) / (3.535f * a + 2.181f * a * a);
    }
    return 1.0f / (1.0f + lambda);
}

float d_reference(const Microfacet& mf, Vec3 m) {
    if (m.z <= 0) return 0.0f;
    float c2 = m.z * m.z, ex = m.x * m.x / (mf.ax * mf.ax), ey = m.y * m.y / (mf.ay * mf.ay), d;
    if (mf.kind == MicrofacetKind::GGX) {
        float t = ex + ey + c2;
        d = 1.0f / (kPi * mf.ax * mf.ay * t * t);
    } else {
        d = std::exp(-(ex + ey) / c2) / (kPi * mf.ax * mf.ay * c2 * c2);
    }
    return std::isfinite(d) ? d : 0.0f;
}

}  // namespace

TEST_CASE("microfacet: closed-form G1 and D equal the former Lambda forms", "[lobes][microfacet]") {
    Rng rng(31, 6);
    size_t compared = 0;
    for (MicrofacetKind kind : {MicrofacetKind::GGX, MicrofacetKind::Beckmann})
        for (float ax : {1e-7f, 1e-3f, 0.05f, 0.3f, 1.0f})
            for (float ay : {ax, 0.5f * ax + 0.05f}) {
                Microfacet mf(kind, ax, ay);
                for (int k = 0; k < 400; ++k) {
                    // Cosines from 1e-7 to 1, so grazing directions are in the grid.
                    float c = k < 4 ? std::array<float, 4>{1e-7f, 1e-3f, 0.999999f, 1.0f}[k] : rng.next();
                    Vec3 v = dir_from_cos(c, kTwoPi * rng.next());
                    Vec3 m = normalize(Vec3(rng.next() - 0.5f, rng.next() - 0.5f, rng.next() + 0.01f));
                    INFO("kind " << int(kind) << " ax " << ax << " ay " << ay << " cos " << c);
                    REQUIRE(mf.G1(v, m) == Approx(g1_reference(mf, v, m)).epsilon(2e-6).margin(1e-7));
                    REQUIRE(mf.D(m) == Approx(d_reference(mf, m)).epsilon(2e-6).margin(1e-30));
                    ++compared;
                }
            }
    CHECK(compared == 2 * 5 * 2 * 400);
    // Normal incidence has no masking; a horizon direction is fully masked.
    Microfacet ggx(MicrofacetKind::GGX, 0.3f, 0.3f);
    CHECK(ggx.G1(Vec3(0, 0, 1), Vec3(0, 0, 1)) == 1.0f);
    CHECK(ggx.G1(Vec3(1, 0, 0), normalize(Vec3(0.1f, 0, 1))) == 0.0f);
}

// sample() computes its weight and density at the sampled visible normal, without
// eval_pdf's second half vector and Fresnel term: they must be eval_pdf's numbers at
// the sampled direction, from both sides, at every roughness and IOR of the grid.
TEST_CASE("microfacet: sample's weight and pdf equal eval_pdf at the sampled direction", "[lobes][microfacet]") {
    Rng rng(37, 8);
    size_t compared = 0, transmitted = 0;
    for (float rough : {1e-3f, 0.05f, 0.3f, 1.0f})
        for (float ior : {1.0001f, 1.5f, 50.0f})
            for (const NamedLobe& l : lobe_catalog(rough, ior)) {
                const auto* m = std::get_if<MicrofacetLobe>(&l.model);
                if (!m) continue;
                for (int k = 0; k < 200; ++k) {
                    float c = 0.02f + 0.98f * rng.next();
                    Vec3 wi = dir_from_cos(m->transmit && (k & 1) ? -c : c, kTwoPi * rng.next());
                    LobeSample s;
                    if (!m->sample(wi, Vec3(rng.next(), rng.next(), rng.next()), s)) continue;
                    // eval_pdf rebuilds the refraction half vector from wi + eta wo, which
                    // cancels as eta -> 1 (the wo of a near-index-matched smooth surface is
                    // almost -wi): there it is the less accurate side, so it is not the
                    // reference. sample() uses the sampled normal itself.
                    const float eta_i = wi.z > 0 ? m->fresnel.refraction_eta() : 1.0f / m->fresnel.refraction_eta();
                    if (s.wo.z * wi.z < 0 && length(wi + s.wo * eta_i) < 0.05f) continue;
                    float pdf = -1;
                    Rgb f = m->eval_pdf(wi, s.wo, &pdf);
                    INFO(l.name << " rough " << rough << " ior " << ior << " wi.z " << wi.z << " wo.z " << s.wo.z);
                    REQUIRE(pdf > 0);
                    // At alpha 1e-3 D varies on the scale of the half vector's rounding.
                    const double tol = rough < 0.01f ? 1e-2 : 1e-3;
                    REQUIRE(s.pdf == Approx(pdf).epsilon(tol));
                    for (int ch = 0; ch < 3; ++ch) REQUIRE(s.weight[ch] == Approx(f[ch] / pdf).epsilon(tol).margin(1e-6));
                    REQUIRE(s.eta == (s.wo.z * wi.z < 0 ? eta_i : 1.0f));
                    if (s.wo.z * wi.z < 0) ++transmitted;
                    ++compared;
                }
            }
    CHECK(compared > 10000);
    CHECK(transmitted > 1000);
}

// A single lobe is picked with probability 1 wherever it scatters, without its albedo:
// it must never be dropped where the albedo is positive, and a one-sided lobe must be
// dropped below its horizon (an empty BSDF there, as the albedo-weighted choice gave).
TEST_CASE("bsdf: a single lobe is selected exactly where its albedo is positive", "[lobes]") {
    size_t checked = 0;
    for (const NamedLobe& l : lobe_catalog(0.3f, 1.5f)) {
        const Frame frame(normalize(Vec3(0.2f, -0.1f, 1.0f)));
        const Lobe lobe{frame, l.model};
        for (float c : {-0.7f, -1e-7f, 0.0f, 1e-7f, 0.5f, 1.0f}) {
            Vec3 wi = frame.to_world(dir_from_cos(c, 0.8f));
            Bsdf bsdf;
            bsdf.clear();
            bsdf.add(lobe, Rgb(0.6f));
            bsdf.prepare(wi);
            const float a = average(lobe.albedo(wi));
            INFO(l.name << " cos " << c << " albedo " << a);
            if (a > 0) REQUIRE_FALSE(bsdf.empty());
            // Reflection-only models: nothing from below or along the horizon.
            const bool one_sided = std::visit(
                [](const auto& m) {
                    using M = std::decay_t<decltype(m)>;
                    if constexpr (std::is_same_v<M, MicrofacetLobe> || std::is_same_v<M, SpecularLobe>)
                        return !m.transmit;
                    else
                        return !std::is_same_v<M, TranslucentLobe> && !std::is_same_v<M, TransparentLobe> &&
                               !std::is_same_v<M, ChiangHairLobe> && !std::is_same_v<M, CyclesHairLobe>;
                },
                l.model);
            if (one_sided && dot(wi, frame.n) <= 0) {
                REQUIRE(a <= 0);
                REQUIRE(bsdf.empty());
            }
            ++checked;
        }
    }
    CHECK(checked > 100);
}

namespace {

// SpecularLobe::sample of a mirror (no transmission) before its shortcut: the general
// selection with t = 0, pr = r / (r + t), weight = refl_tint F / pr.
bool mirror_sample_reference(const SpecularLobe& l, Vec3 wi, float uz, LobeSample& s) {
    float eta = l.fresnel.refraction_eta();
    if (wi.z <= 0) return false;
    float ct = wi.z;
    Rgb F;
    bool tir = false;
    if (l.fresnel.mode == FresnelMode::Dielectric) {
        F = Rgb(fresnel_dielectric(wi.z, eta, &ct));
        tir = F.x >= 1.0f && eta != 1.0f;
    } else {
        F = l.fresnel.eval(wi.z, eta);
        if (eta < 1.0f) tir = fresnel_dielectric(wi.z, eta, &ct) >= 1.0f && eta != 1.0f;
    }
    if (tir) F = Rgb(1.0f);
    float r = l.reflect ? average(F * l.refl_tint) : 0.0f, t = 0.0f;
    if (!(r + t > 0)) return false;
    float pr = r / (r + t);
    if (!(uz < pr)) return false;  // the transmission branch: an infinite weight, refused
    s.wo = Vec3(-wi.x, -wi.y, wi.z);
    s.weight = l.refl_tint * F * (1.0f / pr);
    return is_finite(s.weight);
}

}  // namespace

TEST_CASE("specular: the mirror shortcut gives the general selection's floats", "[lobes]") {
    Rng rng(17, 9);
    size_t compared = 0;
    for (FresnelMode mode : {FresnelMode::One, FresnelMode::Dielectric, FresnelMode::Conductor, FresnelMode::Schlick})
        for (float eta : {0.5f, 1.0f, 1.0001f, 1.5f, 50.0f})
            for (Rgb tint : {Rgb(1.0f), Rgb(0.3f, 0.0f, 2.0f), Rgb(0.0f), Rgb(3e38f)}) {
                SpecularLobe l;
                l.fresnel.mode = mode;
                l.fresnel.eta = eta;
                l.fresnel.cond_eta = Rgb(0.143f, 0.374f, 1.442f);
                l.fresnel.cond_k = Rgb(3.983f, 2.385f, 1.603f);
                l.fresnel.f0 = Rgb(0.04f, 0.5f, 0.9f);
                l.refl_tint = tint;
                for (int k = 0; k < 200; ++k) {
                    Vec3 wi = normalize(Vec3(2 * rng.next() - 1, 2 * rng.next() - 1, 2 * rng.next() - 1));
                    if (k == 0) wi = Vec3(0, 0, 1);
                    if (k == 1) wi = normalize(Vec3(1, 0, 1e-7f));
                    const Vec3 u(rng.next(), rng.next(), rng.next());
                    LobeSample a, b;
                    const bool ok = l.sample(wi, u, a), ok_ref = mirror_sample_reference(l, wi, u.z, b);
                    INFO("mode " << int(mode) << " eta " << eta << " tint " << tint.x << " wi.z " << wi.z);
                    REQUIRE(ok == ok_ref);
                    if (!ok) continue;
                    REQUIRE(std::memcmp(&a.wo, &b.wo, sizeof a.wo) == 0);
                    REQUIRE(std::memcmp(&a.weight, &b.weight, sizeof a.weight) == 0);
                    REQUIRE((a.delta && a.pdf == 0 && a.eta == 1 && !a.pass_through));
                    ++compared;
                }
            }
    CHECK(compared > 3000);  // about half the viewers are below the mirror
}
