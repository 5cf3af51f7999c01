// The lat-long environment's importance sampling: every sample's pdf and radiance are
// those of pdf(d) and eval(d) at the returned direction, the pdf integrates to one
// over the sphere, black patches are never drawn, and radiance / pdf is an unbiased
// estimate of the map's integral.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>

#include "render/environment.h"
#include "render/image.h"

using namespace cl::render;

namespace {

// A sky with a bright sun, a black band of rows and a smooth gradient elsewhere.
Environment test_sky() {
    ImageRgb map(64, 32);
    for (int j = 0; j < map.height; ++j)
        for (int i = 0; i < map.width; ++i) {
            Rgb c(0.2f + 0.01f * float(i), 0.5f, 0.1f + 0.02f * float(j));
            if (j >= 20 && j < 24) c = Rgb(0.0f);
            if (i >= 40 && i < 42 && j >= 8 && j < 10) c = Rgb(400.0f, 300.0f, 200.0f);
            map.set(i, j, c);
        }
    return Environment::latlong(std::move(map), 1.5f);
}

Vec3 uniform_sphere(float u1, float u2) {
    float z = 1.0f - 2.0f * u1, r = std::sqrt(std::max(0.0f, 1.0f - z * z)), phi = 2.0f * float(M_PI) * u2;
    return {r * std::cos(phi), z, r * std::sin(phi)};
}

}  // namespace

TEST_CASE("environment sampling agrees with eval and pdf", "[environment]") {
    const Environment env = test_sky();
    std::mt19937 gen(3);
    auto uni = [&] { return float(gen() >> 8) * 0x1p-24f; };
    const int n = 200000;
    int pdf_off = 0, rad_off = 0, failed = 0;
    double est[3] = {0, 0, 0};
    for (int k = 0; k < n; ++k) {
        Vec3 d;
        float pdf;
        Rgb L = env.sample(uni(), uni(), &d, &pdf);
        if (!(pdf > 0)) {
            ++failed;
            continue;
        }
        REQUIRE(std::fabs(length(d) - 1.0f) < 1e-5f);
        REQUIRE(max_comp(L) > 0);  // black patches are never chosen
        // Mapping d back lands on the same cell but at cell borders (rounding).
        float pdf_back;
        Rgb L_back = env.eval(d, &pdf_back);
        if (std::fabs(pdf_back - pdf) > 1e-3f * pdf) ++pdf_off;
        if (std::fabs(L_back.x - L.x) > 1e-3f * L.x + 1e-5f) ++rad_off;
        for (int c = 0; c < 3; ++c) est[c] += L[c] / pdf;
    }
    CHECK(failed < n / 1000);
    CHECK(pdf_off < n / 500);
    CHECK(rad_off < n / 500);
    // The integral of the radiance over the sphere, by uniform sampling (exact enough
    // at 4 M samples; the sun is 2 x 2 texels, so importance sampling is the sharper).
    double ref[3] = {0, 0, 0}, pdf_integral = 0;
    const int m = 4000000;
    for (int k = 0; k < m; ++k) {
        Vec3 d = uniform_sphere(uni(), uni());
        Rgb L = env.eval(d);
        for (int c = 0; c < 3; ++c) ref[c] += L[c] * 4.0 * M_PI / m;
        pdf_integral += env.pdf(d) * 4.0 * M_PI / m;
    }
    CHECK(pdf_integral == Approx(1.0).epsilon(0.01));
    for (int c = 0; c < 3; ++c) CHECK(est[c] / n == Approx(ref[c]).epsilon(0.01));
}

// The irradiance of a surface facing +z under the reference sky (sky_a), as next-event
// estimation computes it (radiance x cos / pdf over env samples), equals the same
// integral by cosine-weighted sampling to within 0.3%: the sampler is unbiased
// where the reference cases look.
TEST_CASE("environment sampling gives the cosine-weighted integral of a real sky", "[environment]") {
    ImageRgb map;
    std::string err;
    REQUIRE(read_image(std::string(CL_SHARED_DIR) + "/reference/env/sky_a.exr", map, err));
    const Environment env = Environment::latlong(std::move(map), 1.0f);
    std::mt19937 gen(29);
    auto uni = [&] { return float(gen() >> 8) * 0x1p-24f; };
    double is[3] = {0, 0, 0}, cs[3] = {0, 0, 0};
    const int n = 2000000;
    for (int k = 0; k < n; ++k) {
        Vec3 d;
        float pdf;
        Rgb L = env.sample(uni(), uni(), &d, &pdf);
        if (pdf > 0 && d.z > 0)
            for (int c = 0; c < 3; ++c) is[c] += L[c] * d.z / pdf / n;
        // Cosine-weighted directions around +z: L cos / (cos / pi) = pi L.
        float r = std::sqrt(uni()), phi = 2.0f * float(M_PI) * uni();
        Vec3 w(r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0f, 1.0f - r * r)));
        Rgb Lc = env.eval(w);
        for (int c = 0; c < 3; ++c) cs[c] += M_PI * Lc[c] / n;
    }
    for (int c = 0; c < 3; ++c) CHECK(is[c] == Approx(cs[c]).epsilon(0.003));
}
