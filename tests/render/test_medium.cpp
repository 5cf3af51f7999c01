// Phase functions and homogeneous media: normalisation by quadrature, chi-square of the
// samplers against their densities, unbiased free-flight sampling in chromatic media,
// the closures' coefficient conventions, and extreme arguments.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "chi2.h"
#include "frontend/frontend.h"
#include "render/closure_plan.h"
#include "render/medium.h"
#include "render/medium_stack.h"
#include "render/phase.h"
#include "render/rng.h"
#include "scene_util.h"

using namespace cl;
using namespace cl::render;

namespace {

// 2 pi times the integral of the density over cosines [a, b]: in x = log(1 - mu) above
// 0 and x = log(1 + mu) below, so that peaks as narrow as 1e-16 at either end are resolved.
double integrate(const Phase& p, double a, double b, int steps = 4000) {
    if (a < 0 && b > 0) return integrate(p, a, 0, steps) + integrate(p, 0, b, steps);
    const bool back = b <= 0;  // the peak side to resolve is mu = -1
    double ea = back ? 1 + a : 1 - b, eb = back ? 1 + b : 1 - a;
    double xa = std::log(std::max(ea, 1e-17)), xb = std::log(eb), h = (xb - xa) / steps, sum = 0;
    for (int i = 0; i < steps; ++i) {
        double e = std::exp(xa + (i + 0.5) * h);
        sum += p.density(back ? e - 1 : 1 - e) * e;
    }
    return 2 * 3.14159265358979323846 * sum * h;
}

struct Case {
    std::string name;
    Phase phase;
};

std::vector<Case> phase_cases() {
    return {
        {"HG g=0", Phase::henyey_greenstein(0)},
        {"HG g=0.3", Phase::henyey_greenstein(0.3f)},
        {"HG g=-0.7", Phase::henyey_greenstein(-0.7f)},
        {"HG g=0.95", Phase::henyey_greenstein(0.95f)},
        {"Rayleigh", Phase::rayleigh()},
        {"Draine g=0 a=1", Phase::draine(0, 1)},
        {"Draine g=0.6 a=0.5", Phase::draine(0.6f, 0.5f)},
        {"Draine g=-0.4 a=1", Phase::draine(-0.4f, 1)},
        {"Draine g=0.9 a=0.2", Phase::draine(0.9f, 0.2f)},
        {"FF B=0.05 n=1.05", Phase::fournier_forand(0.05f, 1.05f)},
        {"FF B=0.1 n=1.1", Phase::fournier_forand(0.1f, 1.1f)},
        {"FF B=0.3 n=1.2", Phase::fournier_forand(0.3f, 1.2f)},
    };
}

}  // namespace

TEST_CASE("phase functions integrate to 1 over the sphere", "[medium][phase]") {
    for (const Case& c : phase_cases()) {
        INFO(c.name);
        CHECK(integrate(c.phase, -1, 1, 20000) == Approx(1.0).epsilon(2e-3));
    }
    // The extremes of g stay normalised too (the peak is 1e-12 wide at g = 1 - 1e-6).
    for (float g : {1.0f, -1.0f, 0.999999f, -0.999999f, 1e-7f}) {
        INFO("HG g=" << g);
        CHECK(integrate(Phase::henyey_greenstein(g), -1, 1, 20000) == Approx(1.0).epsilon(2e-3));
    }
}

TEST_CASE("phase functions: known values", "[medium][phase]") {
    CHECK(Phase::henyey_greenstein(0).eval(0.3f) == Approx(1 / (4 * kPi)));
    // HG at g = 0.5, cos = 1: (1 - g^2) / (4 pi (1 - g)^3) = 0.75 / (4 pi 0.125).
    CHECK(Phase::henyey_greenstein(0.5f).eval(1) == Approx(6 / (4 * kPi)));
    CHECK(Phase::rayleigh().eval(1) == Approx(3 / (8 * kPi)));
    CHECK(Phase::rayleigh().eval(0) == Approx(3 / (16 * kPi)));
    // Draine with g = 0, alpha = 1 is Rayleigh; with alpha = 0 it is HG.
    CHECK(Phase::draine(0, 1).eval(0.4f) == Approx(Phase::rayleigh().eval(0.4f)));
    CHECK(Phase::draine(0.7f, 0).eval(0.2f) == Approx(Phase::henyey_greenstein(0.7f).eval(0.2f)));
    // Rayleigh's inverted cubic CDF: the median is cos = 0, the ends are -1 and 1.
    CHECK(Phase::rayleigh().sample_cos(0.5f) == Approx(0.0f).margin(1e-6));
    CHECK(Phase::rayleigh().sample_cos(0.0f) == Approx(-1.0f));
    CHECK(Phase::rayleigh().sample_cos(1.0f) == Approx(1.0f));
    // Fournier-Forand is strongly forward and its backscatter fraction is B.
    Phase ff = Phase::fournier_forand(0.1f, 1.1f);
    CHECK(ff.eval(0.99f) > 20 * ff.eval(-0.99f));
    CHECK(integrate(ff, -1, 0, 20000) == Approx(0.1).epsilon(0.02));
}

TEST_CASE("phase sampling: chi-square of sample_cos against the density", "[medium][phase]") {
    constexpr int kBins = 40, kSamples = 100000;
    for (const Case& c : phase_cases()) {
        INFO(c.name);
        std::vector<double> observed(kBins, 0.0), expected(kBins, 0.0);
        Rng rng(7, 11);
        for (int i = 0; i < kSamples; ++i) {
            float mu = c.phase.sample_cos(rng.next());
            REQUIRE(std::isfinite(mu));
            REQUIRE(std::fabs(mu) <= 1.0f);
            int b = std::min(kBins - 1, int((mu + 1) * 0.5f * kBins));
            observed[size_t(b)] += 1;
        }
        for (int b = 0; b < kBins; ++b)
            expected[size_t(b)] = kSamples * integrate(c.phase, -1 + 2.0 * b / kBins, -1 + 2.0 * (b + 1) / kBins, 400);
        // Bins expected below 5 are pooled (the usual chi-square condition).
        double stat = 0, pool_o = 0, pool_e = 0;
        int dof = -1;
        for (int b = 0; b < kBins; ++b) {
            if (expected[size_t(b)] < 5) {
                pool_o += observed[size_t(b)];
                pool_e += expected[size_t(b)];
                continue;
            }
            double d = observed[size_t(b)] - expected[size_t(b)];
            stat += d * d / expected[size_t(b)];
            ++dof;
        }
        if (pool_e > 0) {
            stat += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
            ++dof;
        }
        double p = cl::test::gamma_q(0.5 * dof, 0.5 * stat);
        INFO("chi2 " << stat << " dof " << dof);
        CHECK(p > 1e-3);
    }
}

TEST_CASE("phase_direction has the sampled cosine and a uniform azimuth", "[medium][phase]") {
    Vec3 travel = normalize(Vec3(0.3f, -0.4f, 0.8f));
    Frame f(travel);
    double sum_s = 0, sum_t = 0;
    Rng rng(3, 5);
    for (int i = 0; i < 20000; ++i) {
        float mu = 2 * rng.next() - 1;
        Vec3 w = phase_direction(travel, mu, rng.next());
        REQUIRE(length(w) == Approx(1.0f).epsilon(1e-5));
        REQUIRE(dot(w, travel) == Approx(mu).margin(2e-5));
        sum_s += dot(w, f.s);
        sum_t += dot(w, f.t);
    }
    CHECK(std::fabs(sum_s / 20000) < 0.01);  // azimuth uniform: no mean sideways
    CHECK(std::fabs(sum_t / 20000) < 0.01);
}

TEST_CASE("free-flight sampling is unbiased in a chromatic medium", "[medium]") {
    Medium m;
    m.add_absorption(Rgb(0.2f, 1.0f, 0.0f));
    m.add_scattering(Rgb(0.3f, 1.5f, 0.05f), Phase::henyey_greenstein(0.4f));
    const Rgb st = m.sigma_t();
    CHECK(st.x == Approx(0.5f));
    CHECK(st.y == Approx(2.5f));
    CHECK(st.z == Approx(0.05f));
    const float t_surface = 1.2f;
    constexpr int kN = 200000;
    Rgb reach(0.0f), scatter(0.0f);
    double reach2[3] = {0, 0, 0};
    Rng rng(9, 1);
    for (int i = 0; i < kN; ++i) {
        Medium::FreeFlight f = m.sample_distance(t_surface, rng.next(), rng.next());
        REQUIRE(is_finite(f.weight));
        if (f.scattered) {
            REQUIRE(f.t < t_surface);
            scatter += f.weight * st;  // E = integral of sigma_t T = 1 - T(t_surface)
        } else {
            reach += f.weight;  // E = T(t_surface)
            for (int c = 0; c < 3; ++c) reach2[c] += double(f.weight[c]) * f.weight[c];
        }
    }
    Rgb T = m.transmittance(t_surface);
    for (int c = 0; c < 3; ++c) {
        INFO("channel " << c);
        CHECK(T[c] == Approx(std::exp(-st[c] * t_surface)));
        double mean = reach[c] / kN, sd = std::sqrt(std::max(0.0, reach2[c] / kN - mean * mean) / kN);
        CHECK(std::fabs(mean - T[c]) < 4 * sd + 1e-6);
        CHECK(scatter[c] / kN == Approx(1 - T[c]).epsilon(0.02));
    }
}

TEST_CASE("a purely absorbing medium reaches the surface with exactly T", "[medium]") {
    Medium m;
    m.add_absorption(Rgb(1.0f, 0.5f, 2.0f));
    CHECK_FALSE(m.scatters());
    Medium::FreeFlight f = m.sample_distance(2.0f, 0.3f, 0.999f);
    CHECK_FALSE(f.scattered);
    CHECK(f.weight.x == Approx(std::exp(-2.0f)));
    CHECK(f.weight.y == Approx(std::exp(-1.0f)));
    CHECK(f.weight.z == Approx(std::exp(-4.0f)));
}

TEST_CASE("a phase mixture is weighted by sigma_s", "[medium][phase]") {
    Medium m;
    Phase a = Phase::henyey_greenstein(0.8f), b = Phase::rayleigh();
    m.add_scattering(Rgb(1.0f, 0.0f, 0.5f), a);
    m.add_scattering(Rgb(0.0f, 2.0f, 0.5f), b);
    Vec3 travel(0, 0, 1), wo = normalize(Vec3(0.2f, 0, 1));
    float pdf;
    Rgb f = m.eval_phase(travel, wo, &pdf);
    float cos_t = dot(travel, wo);
    CHECK(f.x == Approx(a.eval(cos_t)));
    CHECK(f.y == Approx(2 * b.eval(cos_t)));
    CHECK(f.z == Approx(0.5f * (a.eval(cos_t) + b.eval(cos_t))));
    // Selection by average sigma_s: 0.5 / (0.5 + 2.5 / 3) and the rest.
    CHECK(pdf == Approx(0.375f * a.eval(cos_t) + 0.625f * b.eval(cos_t)));
    Vec3 w;
    Rgb weight;
    REQUIRE(m.sample_phase(travel, 0.1f, 0.4f, 0.7f, &w, &weight, &pdf));
    Rgb check = m.eval_phase(travel, w, &pdf) * (1.0f / pdf);
    CHECK(weight.x == Approx(check.x));
    CHECK(weight.y == Approx(check.y));
}

TEST_CASE("volume closures: the coefficient conventions of the plan", "[medium][plan]") {
    cl::test::PlanFixture f;
    auto medium_of = [&](const std::string& expr) {
        ClosurePlan p = f.plan(expr);
        REQUIRE(p.has_medium());
        CHECK_FALSE(p.may_scatter());  // no surface lobe
        return p.medium(f.sp, f.scratch);
    };
    Medium a = medium_of("anisotropic_vdf(color(0.5, 0.25, 1), color(2, 4, 1), 0.3)");
    CHECK(a.sigma_t().x == Approx(2.0f));
    CHECK(a.sigma_t().y == Approx(4.0f));
    CHECK(a.sigma_s().x == Approx(1.0f));
    CHECK(a.sigma_s().z == Approx(1.0f));
    // medium_vdf: sigma_t = -ln(color) / depth; color 1 is clear, color 0 stays finite.
    Medium b = medium_of("medium_vdf(color(0.5), 2, color(0.25, 1, 0), 0, 1.5, 0)");
    CHECK(b.sigma_t().x == Approx(std::log(4.0f) / 2));
    CHECK(b.sigma_t().y == 0.0f);
    CHECK(std::isfinite(b.sigma_t().z));
    CHECK(b.sigma_t().z > 40.0f);
    CHECK(b.sigma_s().x == Approx(0.5f * std::log(4.0f) / 2));
    // Cycles: the weights are the coefficients, and the volumes sum.
    Medium c = medium_of("color(0.2, 0.4, 0.6) * absorption() + 0.5 * henyey_greenstein(0.2) + "
                         "color(0.1) * rayleigh() + 0.3 * draine(0.4, 0.5) + 0.1 * fournier_forand(0.1, 1.1)");
    CHECK(c.sigma_t().x == Approx(0.2f + 0.5f + 0.1f + 0.3f + 0.1f));
    CHECK(c.sigma_s().z == Approx(1.0f));
    CHECK(c.phase_count() == 4);
    // A clear medium_vdf is still a medium: its boundary stays index-matched.
    Medium d = medium_of("medium_vdf(color(1), 1, color(1), 0, 1, 0)");
    CHECK(d.empty());
    // A surface closure next to a volume is the boundary, and still a lobe.
    ClosurePlan p = f.plan("diffuse(N) + absorption()");
    CHECK(p.may_scatter());
    CHECK(p.has_medium());
    CHECK(p.notes().empty());
}

TEST_CASE("media: extreme coefficients never give NaN, Inf or negative weights", "[medium][extremes]") {
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    const float sigmas[] = {0.0f, 1e-30f, 1e-3f, 1.0f, 1e30f, inf, nan, -1.0f};
    const float distances[] = {0.0f, 1e-30f, 1.0f, 1e30f, inf};
    const float us[] = {0.0f, 1e-7f, 0.5f, 1.0f - 0x1p-24f};
    auto ok = [](Rgb w) { return is_finite(w) && w.x >= 0 && w.y >= 0 && w.z >= 0; };
    for (float sa : sigmas)
        for (float ss : sigmas) {
            Medium m;
            m.add_absorption(Rgb(sa, 0.5f, sa));
            m.add_scattering(Rgb(ss, ss, 0.25f), Phase::henyey_greenstein(0.5f));
            REQUIRE(ok(m.sigma_t()));
            REQUIRE(m.sigma_t().x <= Medium::kMaxSigma);
            for (float d : distances) {
                REQUIRE(ok(m.transmittance(d)));
                for (float u1 : us)
                    for (float u2 : us) {
                        Medium::FreeFlight f = m.sample_distance(d, u1, u2);
                        INFO("sa " << sa << " ss " << ss << " d " << d << " u " << u1 << " " << u2);
                        REQUIRE(ok(f.weight));
                        if (f.scattered) REQUIRE((f.t >= 0 && f.t < d));
                    }
            }
        }
    for (float g : {-1.0f, -0.999999f, 0.0f, 1e-7f, 0.999999f, 1.0f, inf, nan}) {
        const Phase phases[] = {Phase::henyey_greenstein(g), Phase::draine(g, g), Phase::draine(g, 1e30f),
                                Phase::fournier_forand(g, g), Phase::fournier_forand(0.1f, 1e30f)};
        for (const Phase& p : phases)
            for (float u : us) {
                float mu = p.sample_cos(u);
                INFO("g " << g << " u " << u << " kind " << int(p.kind));
                REQUIRE(std::isfinite(mu));
                REQUIRE(std::fabs(mu) <= 1.0f);
                for (float c : {-1.0f, 0.0f, mu, 1.0f}) {
                    float v = p.eval(c);
                    REQUIRE(std::isfinite(v));
                    REQUIRE(v >= 0);
                }
            }
    }
}

TEST_CASE("medium stack: entering by the geometric normal, nesting, leaving", "[medium]") {
    MediumStack s;
    Vec3 out(0, 0, 1);
    s.cross(3, Vec3(0, 0, -1), out);  // enters 3
    REQUIRE(s.count == 1);
    CHECK(s.innermost() == 3);
    s.cross(3, Vec3(0, 0, -1), out);  // entering twice changes nothing
    CHECK(s.count == 1);
    s.cross(5, Vec3(0, 0.5f, -1), out);  // nested 5
    CHECK(s.innermost() == 5);
    s.cross(3, Vec3(0, 0, 1), out);  // leaves 3 from inside 5 (overlap): 5 stays innermost
    REQUIRE(s.count == 1);
    CHECK(s.innermost() == 5);
    s.cross(7, Vec3(0, 0, 1), out);  // leaving an object never entered: nothing
    CHECK(s.count == 1);
    s.cross(5, Vec3(1, 0, 0.1f), out);
    CHECK(s.empty());
}
