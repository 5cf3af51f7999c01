// The lat-long environment's importance sampling: every sample's pdf and radiance are
// those of pdf(d) and eval(d) at the returned direction, the pdf integrates to one
// over the sphere, black patches are never drawn, and radiance / pdf is an unbiased
// estimate of the map's integral.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "render/environment.h"
#include "render/fast_angles.h"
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

namespace {

// The map's bilinear lookup as it was before the lanes of environment.cpp (session 8):
// texel-centred columns wrapped, pole-aligned rows, channel by channel. The vector form
// must give these floats bit for bit.
Rgb lookup_reference(const ImageRgb& map, float scale, float u, float v) {
    const int w = map.width, h = map.height;
    float xc = u * w - 0.5f, yc = v * (h - 1);
    int i0 = int(std::floor(xc));
    float fx = xc - float(i0);
    int j0 = std::min(int(yc), h - 2);
    float fy = yc - float(j0);
    int ia = ((i0 % w) + w) % w, ib = (ia + 1) % w;
    Rgb top = map.at(ia, j0) * (1 - fx) + map.at(ib, j0) * fx;
    Rgb bottom = map.at(ia, j0 + 1) * (1 - fx) + map.at(ib, j0 + 1) * fx;
    return vmax((top * (1 - fy) + bottom * fy) * scale, 0.0f);
}

bool same_bits(Rgb a, Rgb b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("environment lookup equals the scalar bilinear form bit for bit", "[environment]") {
    ImageRgb map(37, 19);  // odd sizes: no power-of-two shortcut hides an index error
    std::mt19937 gen(9);
    auto uni = [&] { return float(gen() >> 8) * 0x1p-24f; };
    for (int j = 0; j < map.height; ++j)
        for (int i = 0; i < map.width; ++i) map.set(i, j, Rgb(4 * uni(), uni(), uni() < 0.1f ? 0.0f : 100 * uni()));
    const float scale = 1.7f;
    const Environment env = Environment::latlong(map, scale);
    int checked = 0;
    for (int k = 0; k < 100000; ++k) {
        Vec3 d = uniform_sphere(uni(), uni());
        if (k < 8) d = Vec3(k & 1 ? 1.0f : -1.0f, k & 2 ? 1.0f : 0.0f, k & 4 ? 1.0f : -0.0f);  // seams, poles
        d = normalize(d);
        // eval's own mapping (README 1.4), through the same fast_atan2 / fast_acos.
        float u = fast_atan2(d.x, -d.z) * (1.0f / kTwoPi);
        u -= std::floor(u);
        float v = fast_acos(std::min(1.0f, std::max(-1.0f, d.y))) * kInvPi;
        const Rgb ref = lookup_reference(map, scale, u, v);
        const Rgb got = env.eval(d);
        INFO("d = " << d.x << " " << d.y << " " << d.z);
        REQUIRE(same_bits(got, ref));
        // The fused eval(d, pdf) is eval(d) and pdf(d), bit for bit.
        float pdf;
        const Rgb fused = env.eval(d, &pdf);
        REQUIRE(same_bits(fused, ref));
        const float alone = env.pdf(d);
        REQUIRE(std::memcmp(&pdf, &alone, sizeof pdf) == 0);
        ++checked;
    }
    CHECK(checked == 100000);
}
