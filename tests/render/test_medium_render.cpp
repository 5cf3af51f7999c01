// Participating media in the path tracer: Beer-Lambert through an index-matched
// absorbing sphere, the white furnace of scattering spheres, an albedo < 1 sphere
// against an independent analog random walk, shadow rays through media, and packets /
// threads giving the same bits.
#include <catch2/catch.hpp>

#include <cmath>

#include "render/integrator.h"
#include "render/renderer.h"
#include "render/rng.h"
#include "scene_util.h"

using namespace cl;
using namespace cl::render;

namespace {

// A unit sphere (256 x 128 facets by default: the chord through the centre is 2 within
// 1e-4; the furnace and extremes need no such precision and use fewer) seen
// from +Z. fov_x 2: every pixel's ray passes within 0.1 of the centre. fov_x 30: the
// sphere fills the centre of the film.
std::string medium_scene(const std::string& expr, float fov, int max_depth = 64, const std::string& extra = "",
                         int segments = 256) {
    return fmt::format(R"({{
  "camera": {{"eye": [0, 0, 4], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_x": {}}},
  "film": {{"width": 31, "height": 31, "spp": 64}},
  "environment": {{"type": "constant", "radiance": [1, 1, 1]}},
  "objects": [{{"sphere": {{"center": [0, 0, 0], "radius": 1, "segments": {}, "rings": {}}},
                "material": {{"expression": "{}"}}}}{}],
  "integrator": {{"max_depth": {}}}
}})",
                       fov, segments, segments / 2, expr, extra, max_depth);
}

std::unique_ptr<cl::test::LoadedWorld> load(const std::string& name, const std::string& text) {
    auto l = cl::test::load_world(cl::test::write_scene(name, text));
    INFO(l->diag.format_all());
    REQUIRE(l->world);
    return l;
}

struct PixelStats {
    Rgb mean, stderr_;
};

PixelStats stats(const ImageRgb& img, int x0, int y0, int x1, int y1) {
    Rgb s(0.0f), s2(0.0f);
    int n = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x, ++n) {
            Rgb v = img.at(x, y);
            s += v;
            s2 += v * v;
        }
    Rgb mean = s * (1.0f / float(n)), var = s2 * (1.0f / float(n)) - mean * mean;
    return {mean, Rgb(std::sqrt(std::max(0.0f, var.x) / float(n)), std::sqrt(std::max(0.0f, var.y) / float(n)),
                      std::sqrt(std::max(0.0f, var.z) / float(n)))};
}

RenderOptions quiet() {
    RenderOptions opt;
    opt.progress = false;
    return opt;
}

}  // namespace

TEST_CASE("Beer-Lambert: an absorbing sphere with an index-matched boundary", "[medium][render]") {
    const Rgb sigma(0.5f, 1.0f, 2.0f);
    auto l = load("beer.json", medium_scene("color(0.5, 1, 2) * absorption()", 2.0f));
    REQUIRE(l->world->has_media());
    ImageRgb img = render::render(*l->world, quiet());
    // Absorption only: each path's weight is exp(-sigma_t chord) exactly, so the centre
    // pixel is analytic up to the chord's variation over the pixel (< 1e-5).
    Rgb c = img.at(15, 15);
    for (int k = 0; k < 3; ++k) CHECK(c[k] == Approx(std::exp(-2.0f * sigma[k])).epsilon(1e-3));
    // The central 11 x 11 pixels' rays pass within 0.035 of the centre: chord > 1.9987.
    for (int y = 10; y <= 20; y += 2)
        for (int x = 10; x <= 20; x += 2) CHECK(img.at(x, y).z == Approx(std::exp(-4.0f)).epsilon(0.01));
}

TEST_CASE("furnace: albedo-1 scattering spheres under uniform white are invisible", "[medium][render]") {
    const char* materials[] = {
        "color(1) * henyey_greenstein(0)",
        "color(2) * henyey_greenstein(0.7)",
        "color(1.5) * henyey_greenstein(-0.5)",
        "color(0.5, 1, 3) * henyey_greenstein(0.3)",  // chromatic: the MIS over channels
        "anisotropic_vdf(color(1), color(3), 0.5)",
        "color(1) * rayleigh() + color(0.5) * draine(0.5, 1) + color(0.5) * fournier_forand(0.2, 1.1)",
    };
    for (const char* m : materials) {
        INFO(m);
        auto l = load("furnace_medium.json", medium_scene(m, 30.0f, 64, "", 48));
        RenderOptions opt = quiet();
        opt.crop_x0 = opt.crop_y0 = 11;  // only the pixels checked
        opt.crop_x1 = opt.crop_y1 = 20;
        ImageRgb img = render::render(*l->world, opt);
        PixelStats s = stats(img, 11, 11, 20, 20);  // inside the silhouette
        for (int k = 0; k < 3; ++k) {
            INFO("channel " << k << " mean " << s.mean[k] << " stderr " << s.stderr_[k]);
            CHECK(std::fabs(s.mean[k] - 1.0f) < 4 * s.stderr_[k] + 2e-3f);
            // The check above is not vacuous. The chromatic medium is noisier: the MIS
            // over channels bounds each vertex's weight by 3, not by 1.
            CHECK(s.stderr_[k] < (std::string(m).find("0.5, 1, 3") != std::string::npos ? 0.1f : 0.02f));
        }
    }
}

TEST_CASE("an albedo 0.5 sphere agrees with an analog random walk", "[medium][render]") {
    // sigma_t = 1, albedo 0.5, isotropic. Under radiance 1 from everywhere, a camera
    // ray's value is E[albedo^collisions] of the walk that starts at the entry point.
    constexpr int kWalks = 40000;
    Rng rng(21, 4);
    double sum = 0, sum2 = 0;
    for (int i = 0; i < kWalks; ++i) {
        double p[3] = {0, 0, 1}, d[3] = {0, 0, -1}, w = 1;
        for (int bounce = 0; bounce < 200; ++bounce) {
            double t = -std::log(1.0 - double(rng.next()));
            // Exit distance from inside the unit sphere: |p + s d| = 1.
            double pd = p[0] * d[0] + p[1] * d[1] + p[2] * d[2], pp = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
            double s_exit = -pd + std::sqrt(std::max(0.0, pd * pd - pp + 1));
            if (t >= s_exit) break;
            for (int k = 0; k < 3; ++k) p[k] += t * d[k];
            w *= 0.5;
            double z = 1 - 2 * double(rng.next()), phi = 2 * 3.14159265358979 * double(rng.next()),
                   r = std::sqrt(std::max(0.0, 1 - z * z));
            d[0] = r * std::cos(phi);
            d[1] = r * std::sin(phi);
            d[2] = z;
        }
        sum += w;
        sum2 += w * w;
    }
    double walk = sum / kWalks, walk_se = std::sqrt((sum2 / kWalks - walk * walk) / kWalks);
    // Bounds from the walk: between T + (1 - T) a e^-2 and T + (1 - T) a, T = e^-2.
    double T = std::exp(-2.0);
    CHECK(walk > T + (1 - T) * 0.5 * T);
    CHECK(walk < T + (1 - T) * 0.5);

    auto l = load("albedo_half.json",
                  medium_scene("color(0.5) * henyey_greenstein(0) + color(0.5) * absorption()", 2.0f));
    ImageRgb img = render::render(*l->world, quiet());
    PixelStats s = stats(img, 0, 0, 31, 31);
    INFO("walk " << walk << " +- " << walk_se << ", render " << s.mean.x << " +- " << s.stderr_.x);
    CHECK(std::fabs(double(s.mean.x) - walk) < 4 * std::sqrt(walk_se * walk_se + double(s.stderr_.x * s.stderr_.x)));
    CHECK(s.mean.y == s.mean.x);  // grey medium: the channels carry the same weights
}

TEST_CASE("shadow rays multiply the transmittance of the media they cross", "[medium][render]") {
    auto l = load("shadow_medium.json", medium_scene("color(0.7) * absorption()", 30.0f));
    TraceContext ctx;
    // Through the centre from outside: exp(-0.7 x 2).
    Rgb T = shadow_transmittance(*l->world, Vec3(0, 0, 3), Vec3(0, 0, -1), 6.0f, ctx);
    CHECK(T.x == Approx(std::exp(-1.4f)).epsilon(1e-3));
    // Starting inside (a vertex in the medium at the centre): one radius.
    MediumStack inside;
    inside.cross(0, Vec3(0, 0, -1), Vec3(0, 0, 1));
    T = shadow_transmittance(*l->world, Vec3(0, 0, 0), Vec3(1, 0, 0), 5.0f, ctx, inside);
    CHECK(T.y == Approx(std::exp(-0.7f)).epsilon(1e-3));
    // A segment ending inside stops attenuating there.
    T = shadow_transmittance(*l->world, Vec3(0, 0, 3), Vec3(0, 0, -1), 2.5f, ctx);
    CHECK(T.z == Approx(std::exp(-0.35f)).epsilon(1e-3));
}

TEST_CASE("media: packets, ray-by-ray and thread counts give the same bits", "[medium][render]") {
    // A glass boundary around a scattering medium, a diffuse floor and an area light:
    // refraction into media, NEE through media and index-matched boundaries.
    const char* glass = R"(dielectric_bsdf(N, vector(0), color(1), color(1), 0.2, 0.2, 1.4, \"ggx\"))"
                        R"( + anisotropic_vdf(color(0.8), color(2), 0.4))";
    std::string extra = fmt::format(R"json(,
    {{"sphere": {{"center": [1.6, 0, 0], "radius": 0.5}}, "material": {{"expression": "{}"}}}},
    {{"quad": {{"origin": [-3, -1, -3], "edge_u": [6, 0, 0], "edge_v": [0, 0, 6]}},
     "material": {{"expression": "color(0.5) * diffuse(N)"}}}},
    {{"quad": {{"origin": [-0.5, 2.5, 0.5], "edge_u": [1, 0, 0], "edge_v": [0, 0, -1]}},
     "material": {{"expression": "color(8) * emission()"}}}})json",
                                    glass);
    const char* fog = "color(0.6, 0.8, 1) * henyey_greenstein(0.5) + color(0.1) * absorption()";
    auto l = load("media_bits.json", medium_scene(fog, 40.0f, 12, extra));
    RenderOptions opt = quiet();
    opt.spp = 4;
    RenderStats st = cl::test::check_packets_match_rays(*l->world, opt);
    CHECK(st.guarded == 0);
    opt.threads = 1;
    ImageRgb one = render::render(*l->world, opt);
    opt.threads = 2;
    ImageRgb two = render::render(*l->world, opt);
    CHECK(one.data == two.data);
    // Lit and finite everywhere the sphere is.
    PixelStats s = stats(one, 12, 12, 19, 19);
    CHECK(s.mean.x > 0.01f);
    CHECK(is_finite(s.mean));
}

TEST_CASE("media: extreme coefficients render finite and non-negative", "[medium][render][extremes]") {
    const char* materials[] = {
        "color(1e30) * henyey_greenstein(0.999999)", "color(1e-30) * henyey_greenstein(-1)",
        "color(1e30) * absorption()",                "medium_vdf(color(1), 1, color(0), 1, 1.5, 0)",
        "medium_vdf(color(0.5), 0, color(1), -1, 1.5, 0)", "anisotropic_vdf(color(2), color(1e30), 1)",
    };
    for (const char* m : materials) {
        INFO(m);
        auto l = load("extreme_medium.json", medium_scene(m, 30.0f, 16, "", 32));
        RenderOptions opt = quiet();
        opt.spp = 2;
        opt.crop_x0 = opt.crop_y0 = 8;  // inside the sphere's silhouette
        opt.crop_x1 = opt.crop_y1 = 24;
        RenderStats st;
        ImageRgb img = render::render(*l->world, opt, &st);
        CHECK(st.guarded == 0);
        for (float v : img.data) {
            REQUIRE(std::isfinite(v));
            REQUIRE(v >= 0);
        }
    }
}
