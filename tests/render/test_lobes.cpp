// Analytic tests of every lobe: sampling against pdf (chi-square), energy bound,
// reciprocity, the albedo() estimate, and the extremes grid.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <set>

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
