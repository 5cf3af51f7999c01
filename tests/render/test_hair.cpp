// The hair lobes (lobe_hair.h) and the catalog's hair closures (hair_closures.h):
// white-furnace energy by quadrature and by sampling, albedo(), sampling against pdf
// (chi-square), the scale tilt and the h offset, the extremes grid, and hair spheres
// rendered under a white sky. No hair model is reciprocal (lobe_hair.h), so none is
// tested for it.
#include <catch2/catch.hpp>

#include <cmath>

#include "chi2.h"
#include "render/bsdf.h"
#include "render/closure_plan.h"
#include "render/hair_closures.h"
#include "render/renderer.h"
#include "scene_util.h"

using namespace cl;
using namespace cl::render;
using namespace cl::test;

namespace {

// A direction of the fibre frame from its longitudinal angle theta and azimuth phi.
Vec3 fibre_dir(float theta, float phi) {
    return {std::sin(theta), std::cos(theta) * std::cos(phi), std::cos(theta) * std::sin(phi)};
}

// The integral of eval() over the sphere, midpoint rule in (theta, phi): d omega =
// cos theta d theta d phi. Exact enough for rough lobes (widths >> the cell).
template <class L>
Rgb quadrature_albedo(const L& lobe, Vec3 wi, int n_theta = 300, int n_phi = 400) {
    double acc[3] = {0, 0, 0};
    const double dt = M_PI / n_theta, dp = 2 * M_PI / n_phi;
    for (int i = 0; i < n_theta; ++i) {
        float theta = float(-M_PI / 2 + (i + 0.5) * dt);
        for (int j = 0; j < n_phi; ++j) {
            Rgb f = lobe.eval(wi, fibre_dir(theta, float((j + 0.5) * dp)));
            for (int c = 0; c < 3; ++c) acc[c] += double(f[c]) * std::cos(theta) * dt * dp;
        }
    }
    return Rgb(float(acc[0]), float(acc[1]), float(acc[2]));
}

// The mean sample weight over stratified samples (failed samples count as 0).
template <class L>
Rgb sampled_albedo(const L& lobe, Vec3 wi, int strata = 128) {
    Rng rng(7, 1);
    double acc[3] = {0, 0, 0};
    for (int a = 0; a < strata; ++a)
        for (int b = 0; b < strata; ++b) {
            LobeSample s;
            Vec3 u((a + rng.next()) / strata, (b + rng.next()) / strata, rng.next());
            if (lobe.sample(wi, u, s))
                for (int c = 0; c < 3; ++c) acc[c] += s.weight[c];
        }
    double n = double(strata) * strata;
    return Rgb(float(acc[0] / n), float(acc[1] / n), float(acc[2] / n));
}

// hair_chiang(N, sigma, roughnessu, roughnessv, coat, alpha, eta) on the default fibre frame.
ChiangHairLobe cycles_chiang(float beta, Rgb sigma, float alpha = 0, float eta = 1.55f) {
    HairArgs a;
    a.count = 7;
    a.arg[1] = sigma;
    a.arg[2] = a.arg[3] = Vec3(beta);
    a.arg[4] = Vec3(1.0f);
    a.arg[5] = Vec3(alpha);
    a.arg[6] = Vec3(eta);
    return std::get<ChiangHairLobe>(hair_lobe(HairClosure::CyclesChiang, a).model);
}

// Viewer directions: head-on (h = 0), off-centre (h = 0.6), grazing and along the fibre.
const Vec3 kViews[] = {normalize(Vec3(0.3f, 0.0f, 1.0f)), normalize(Vec3(-0.5f, -0.6f, 0.8f)),
                       normalize(Vec3(0.8f, 0.55f, 0.2f)), normalize(Vec3(0.1f, 0.3f, -0.9f))};

}  // namespace

TEST_CASE("hair: Chiang white furnace, quadrature of eval()", "[hair][energy]") {
    for (float beta : {0.3f, 1.0f})
        for (float alpha : {0.0f, 0.035f})
            for (Vec3 wi : kViews) {
                ChiangHairLobe l = cycles_chiang(beta, Rgb(0.0f), alpha);
                Rgb q = quadrature_albedo(l, wi), a = l.albedo(wi);
                INFO("beta " << beta << " alpha " << alpha << " wi " << wi.x << " " << wi.y << " " << wi.z
                             << ": quadrature " << q.x << ", albedo() " << a.x);
                // sigma_a = 0 loses nothing: sum_p Ap = 1, and each Mp, Np is normalised.
                CHECK(a.x == Approx(1.0f).margin(1e-5));
                CHECK(q.x >= 1.0f - 3e-3f);
                CHECK(q.x <= 1.0f + 1e-3f);
            }
}

TEST_CASE("hair: Chiang with absorption keeps less, and albedo() is its integral", "[hair][energy]") {
    const Rgb sigma(0.25f, 0.6f, 1.4f);
    for (float beta : {0.3f, 0.8f})
        for (Vec3 wi : kViews) {
            ChiangHairLobe l = cycles_chiang(beta, sigma, 0.035f);
            Rgb q = quadrature_albedo(l, wi), a = l.albedo(wi);
            INFO("beta " << beta << " wi " << wi.x << " " << wi.y << " " << wi.z);
            for (int c = 0; c < 3; ++c) {
                CHECK(q[c] < 0.99f);
                CHECK(q[c] == Approx(a[c]).margin(3e-3));
            }
            // More absorption per channel, less energy.
            CHECK(q.x > q.y);
            CHECK(q.y > q.z);
        }
}

TEST_CASE("hair: smooth Chiang fibres keep their energy through sampling", "[hair][energy]") {
    // Too narrow for quadrature: the mean sample weight is the albedo, and a failed or
    // misplaced sample would show as missing energy.
    for (float beta : {1e-3f, 0.02f, 0.1f})
        for (Vec3 wi : kViews) {
            ChiangHairLobe white = cycles_chiang(beta, Rgb(0.0f), 0.035f);
            Rgb a = sampled_albedo(white, wi);
            INFO("beta " << beta << " wi " << wi.x << " " << wi.y << " " << wi.z << ": sampled " << a.x);
            CHECK(a.x >= 1.0f - 1e-3f);
            CHECK(a.x <= 1.0f + 1e-3f);
            ChiangHairLobe brown = cycles_chiang(beta, Rgb(0.4f, 0.9f, 1.8f), 0.035f);
            Rgb b = sampled_albedo(brown, wi), e = brown.albedo(wi);
            for (int c = 0; c < 3; ++c) CHECK(b[c] == Approx(e[c]).epsilon(0.02).margin(2e-3));
        }
}

TEST_CASE("hair: Cycles hair reflection and transmission integrate to albedo()", "[hair][energy]") {
    for (bool transmit : {false, true})
        for (float r2 : {0.2f, 0.5f, 0.9f})
            for (Vec3 wi : kViews) {
                CyclesHairLobe l;
                l.roughness1 = 0.25f;
                l.roughness2 = r2;
                l.offset = 0.05f;
                l.transmit = transmit;
                Rgb q = quadrature_albedo(l, wi, 600, 300), a = l.albedo(wi), s = sampled_albedo(l, wi);
                INFO((transmit ? "transmission" : "reflection") << " r2 " << r2 << " wi " << wi.x << " " << wi.y
                                                                << " " << wi.z << ": quadrature " << q.x
                                                                << " sampled " << s.x << " albedo() " << a.x);
                CHECK(q.x <= 1.0f + 1e-3f);
                CHECK(q.x == Approx(a.x).margin(0.01));
                CHECK(s.x == Approx(a.x).margin(2e-3));  // every weight is 1
                if (transmit || r2 <= 0.5f) CHECK(a.x == 1.0f);
            }
}

TEST_CASE("hair: sampling matches pdf (chi-square)", "[hair][chi2]") {
    struct Case {
        const char* name;
        LobeModel model;
        Vec3 wi;
    };
    CyclesHairLobe refl;
    refl.roughness1 = 0.3f;
    refl.roughness2 = 0.4f;
    refl.offset = 0.05f;
    CyclesHairLobe wide = refl;
    wide.roughness2 = 0.8f;
    CyclesHairLobe trans = refl;
    trans.transmit = true;
    const Case cases[] = {
        {"chiang 0.4", cycles_chiang(0.4f, Rgb(0.0f), 0.035f), kViews[0]},
        {"chiang 0.7 absorbing", cycles_chiang(0.7f, Rgb(0.3f, 0.8f, 1.5f), 0.05f), kViews[1]},
        {"chiang 1.0 grazing", cycles_chiang(1.0f, Rgb(0.1f), 0.0f), kViews[2]},
        {"hair_reflection", refl, kViews[1]},
        {"hair_reflection wide", wide, kViews[3]},
        {"hair_transmission", trans, kViews[0]},
    };
    const double alpha = 1e-3 / 6;
    for (const Case& c : cases) {
        Chi2Result r = chi2_test(c.model, c.wi, 60000);
        INFO(c.name << ": chi2 " << r.statistic << " dof " << r.dof << " p " << r.p_value << " " << r.message
                    << " pdf integral " << r.pdf_integral << " sampled fraction " << r.sample_fraction);
        CHECK(r.p_value > alpha);
        CHECK(r.pdf_integral == Approx(r.sample_fraction).margin(0.01));
    }
}

TEST_CASE("hair: R alone is the fibre's Fresnel reflectance at the offset h", "[hair]") {
    // hair_huang with only its R lobe: albedo = F(cos theta cos gamma), gamma = asin(h),
    // h from the viewer across the fibre (lobe_hair.h): head-on 0, here 0.6.
    HairArgs a;
    a.count = 9;
    a.arg[2] = Vec3(0.3f);
    a.arg[4] = Vec3(1.55f);
    a.arg[6] = Vec3(1.0f);
    Lobe l = hair_lobe(HairClosure::CyclesHuang, a);
    const auto& m = std::get<ChiangHairLobe>(l.model);
    CHECK(m.albedo(Vec3(0, 0, 1)).x == Approx(fresnel_dielectric(1.0f, 1.55f)).epsilon(1e-5));
    CHECK(m.albedo(Vec3(0, 0, 1)).x == Approx(0.0465201f).epsilon(1e-4));
    CHECK(m.albedo(Vec3(0, -0.6f, 0.8f)).x == Approx(fresnel_dielectric(0.8f, 1.55f)).epsilon(1e-5));
    // Inclined along the fibre by theta: cos theta scales the cosine too.
    Vec3 wi = normalize(Vec3(0.6f, -0.48f, 0.64f));  // cos theta 0.8, h 0.6
    CHECK(m.albedo(wi).x == Approx(fresnel_dielectric(0.64f, 1.55f)).epsilon(1e-4));
}

TEST_CASE("hair: the scale tilt moves the R highlight to 2 alpha - theta_o", "[hair]") {
    for (float alpha : {0.0f, 0.05f, -0.08f}) {
        ChiangHairLobe l = cycles_chiang(0.15f, Rgb(0.0f), alpha);
        l.tint[1] = l.tint[2] = Rgb(0.0f);  // R only
        const float theta_o = 0.4f;
        Vec3 wi = fibre_dir(theta_o, kPi / 2);  // head-on: R exits back towards the viewer
        float best = -1, best_theta = 0;
        for (int i = 0; i < 4000; ++i) {
            float theta = -kPi / 2 + (i + 0.5f) * kPi / 4000;
            float f = l.eval(wi, fibre_dir(theta, kPi / 2)).x;
            if (f > best) best = f, best_theta = theta;
        }
        INFO("alpha " << alpha);
        CHECK(best_theta == Approx(2 * alpha - theta_o).margin(0.01));
    }
}

TEST_CASE("hair: closure parametrisations", "[hair]") {
    // Chiang 2016 / pbrt-v3 maps.
    CHECK(chiang_variance(0.3f) == Approx(std::pow(0.726 * 0.3 + 0.812 * 0.09 + 3.7 * std::pow(0.3, 20), 2)));
    CHECK(chiang_logistic_scale(0.3f) ==
          Approx(std::sqrt(M_PI / 8) * (0.265 * 0.3 + 1.194 * 0.09 + 5.372 * std::pow(0.3, 22))));
    CHECK(chiang_variance(0.0f) == chiang_variance(1e-3f));  // clamped as Cycles does
    ChiangHairLobe c = cycles_chiang(0.4f, Rgb(0.1f));
    CHECK(c.v[1] == Approx(0.25f * chiang_variance(0.4f)));
    CHECK(c.v[2] == Approx(4.0f * chiang_variance(0.4f)));
    // chiang_hair_bsdf: nu and s as given, cuticle_angle 0.5 = no tilt, tangent from curve_direction.
    HairArgs a;
    a.count = 14;
    a.N = Vec3(0, 0, 1);
    a.arg[1] = Vec3(0, 2, 0);
    for (int p = 0; p < 3; ++p) {
        a.arg[2 + p] = Vec3(0.5f);
        a.arg[6 + p] = Vec3(0.1f * (p + 1));
        a.arg[9 + p] = Vec3(0.2f);
    }
    a.arg[5] = Vec3(1.55f);
    a.arg[12] = Vec3(0.5f);
    Lobe mx = hair_lobe(HairClosure::MaterialXChiang, a);
    const auto& m = std::get<ChiangHairLobe>(mx.model);
    CHECK(m.v[2] == Approx(0.3f));
    CHECK(m.s[0] == Approx(0.2f));
    CHECK(std::fabs(m.sin_tilt[0]) < 1e-6f);
    CHECK(mx.frame.s.y == Approx(1.0f));
    CHECK(mx.frame.n.z == Approx(1.0f));
    // No tangent argument and no dPdu: the normal's own frame, still orthonormal.
    HairArgs none;
    none.count = 5;
    none.N = normalize(Vec3(0.2f, 0.3f, 0.9f));
    Lobe k = hair_lobe(HairClosure::CyclesReflection, none);
    CHECK(dot(k.frame.s, k.frame.n) == Approx(0.0f).margin(1e-6));
    CHECK(dot(cross(k.frame.s, k.frame.t), k.frame.n) == Approx(1.0f));
    REQUIRE(hair_closure_named("hair_huang"));
    CHECK(hair_closure_note(*hair_closure_named("hair_huang")) != nullptr);
    CHECK(!hair_closure_named("diffuse"));
}

TEST_CASE("hair: extremes never give NaN, Inf or negative values", "[hair][extremes]") {
    const float roughs[] = {0.0f, 1e-7f, 1e-3f, 0.5f, 1.0f};
    const float iors[] = {1.0f, 1.0001f, 1.5f, 50.0f};
    const float coss[] = {0.0f, 1e-7f, 0.5f, 1.0f, -1e-7f, -0.5f, -1.0f};
    const float weights[] = {0.0f, 1e-30f, 1e30f};
    const float sigmas[] = {0.0f, 1.0f, 1e30f};
    std::vector<Vec3> dirs;
    for (float c : coss) dirs.push_back(Vec3(safe_sqrt(1 - c * c) * 0.8f, safe_sqrt(1 - c * c) * 0.6f, c));
    for (Vec3 d : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)}) dirs.push_back(d);
    Rng rng(3, 4);
    size_t checked = 0;
    for (HairClosure kind : {HairClosure::MaterialXChiang, HairClosure::CyclesChiang, HairClosure::CyclesHuang,
                             HairClosure::CyclesReflection, HairClosure::CyclesTransmission})
        for (float rough : roughs)
            for (float ior : iors)
                for (float sigma : sigmas) {
                    HairArgs a;
                    a.count = HairArgs::kMax;
                    for (Vec3& v : a.arg) v = Vec3(rough);  // every roughness, tilt and lobe factor
                    a.arg[1] = kind == HairClosure::MaterialXChiang ? Vec3(1, 0, 0) : Vec3(sigma);
                    a.arg[13] = Vec3(sigma);
                    a.arg[5] = a.arg[kind == HairClosure::CyclesHuang ? 4 : 6] = Vec3(ior);
                    a.dPdu = Vec3(1, 0, 0);
                    Lobe lobe = hair_lobe(kind, a);
                    for (float w : weights) {
                        Bsdf bsdf;
                        bsdf.clear();
                        bsdf.add(lobe, Rgb(w));
                        for (Vec3 wi : dirs) {
                            bsdf.prepare(wi);
                            Rgb al = lobe.albedo(wi);
                            INFO("closure " << int(kind) << " rough " << rough << " ior " << ior << " sigma " << sigma
                                            << " w " << w << " wi " << wi.x << " " << wi.y << " " << wi.z);
                            REQUIRE(is_finite(al));
                            REQUIRE(min_comp(al) >= 0);
                            REQUIRE(max_comp(al) <= 1.0f + 1e-3f);
                            for (Vec3 wo : dirs) {
                                float pdf = -1;
                                Rgb f = bsdf.eval(wi, wo, &pdf);
                                REQUIRE(is_finite(f));
                                REQUIRE(min_comp(f) >= 0);
                                REQUIRE(std::isfinite(pdf));
                                REQUIRE(pdf >= 0);
                                ++checked;
                            }
                            for (int k = 0; k < 8; ++k) {
                                BsdfSample s;
                                Vec3 u(rng.next(), rng.next(), rng.next());
                                if (k == 0) u = Vec3(0.0f);
                                if (k == 1) u = Vec3(0.99999994f);
                                if (!bsdf.sample(wi, rng.next(), u, s)) continue;
                                REQUIRE(is_finite(s.weight));
                                REQUIRE(min_comp(s.weight) >= 0);
                                REQUIRE(std::isfinite(s.pdf));
                                REQUIRE(s.pdf >= 0);
                                REQUIRE(is_finite(s.wo));
                            }
                        }
                    }
                }
    CHECK(checked > 50000);
}

TEST_CASE("hair: hair spheres under a white sky render, and white fibres conserve energy", "[hair][integrator]") {
    struct Case {
        const char* expr;
        float furnace;  // the expected mean when every bounce keeps all energy, else 0
    };
    const Case cases[] = {
        {"hair_chiang(N, color(0), 0.3, 0.3, 1, 0.035, 1.55)", 1.0f},
        {"hair_huang(N, color(0.2, 0.5, 1.2), 0.4, 0.035, 1.55, 0.85, 1, 1, 1)", 0.0f},
        {"chiang_hair_bsdf(N, vector(0), color(1), color(1), color(1), 1.55, 0.05, 0.02, 0.2, 0.2, 0.2, 0.2, 0.52, "
         "color(0.3, 0.6, 1.2))",
         0.0f},
        {"hair_reflection(N, 0.2, 0.4, vector(0), 0)", 1.0f},
        {"color(0.8) * hair_transmission(N, 0.2, 0.4, vector(0), 0)", 0.0f},
    };
    for (const Case& c : cases) {
        const std::string sky = R"({"type": "constant", "radiance": [1, 1, 1]})";
        auto l = load_world(write_scene("hair.json", sphere_scene(c.expr, sky, c.furnace > 0 ? 64 : 8)));
        INFO(c.expr << "\n" << l->diag.format_all());
        REQUIRE(l->world);
        for (const std::string& note : l->world->plan(0).notes()) CHECK(note.find("not traced") == std::string::npos);
        RenderOptions opt;
        opt.progress = false;
        opt.spp = c.furnace > 0 ? 48 : 8;
        ImageRgb img = render::render(*l->world, opt);
        Rgb m(0.0f);
        for (int y = 12; y < 20; ++y)
            for (int x = 12; x < 20; ++x) {
                Rgb p = img.at(x, y);
                REQUIRE(is_finite(p));
                REQUIRE(min_comp(p) >= 0);
                m += p * (1.0f / 64);
            }
        INFO("centre mean " << m.x << " " << m.y << " " << m.z);
        CHECK(min_comp(m) > 0.0f);
        CHECK(average(m) > 0.05f);
        CHECK(max_comp(m) < 1.02f);
        if (c.furnace > 0) CHECK(average(m) == Approx(c.furnace).epsilon(0.01));
    }
}
