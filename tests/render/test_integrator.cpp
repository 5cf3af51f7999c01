// Scene-level tests of the tracer: the white furnace, max_depth semantics, determinism
// across thread counts, the closure plan (layer, weights, emission), scene errors.
#include <catch2/catch.hpp>

#include <array>
#include <filesystem>
#include <fstream>
#include <vector>

#include "frontend/frontend.h"
#include "render/camera.h"
#include "render/closure_plan.h"
#include "render/material_loader.h"
#include "render/renderer.h"
#include "render/rng.h"
#include "scene_util.h"

using namespace cl;
using namespace cl::render;

namespace {

using cl::test::sphere_scene;
using Loaded = cl::test::LoadedWorld;
using cl::test::write_scene;
inline std::unique_ptr<Loaded> load(const std::string& path) { return cl::test::load_world(path); }

Rgb mean_over(const ImageRgb& img, int x0, int y0, int x1, int y1) {
    Rgb s(0.0f);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) s += img.at(x, y);
    return s * (1.0f / float((x1 - x0) * (y1 - y0)));
}

}  // namespace

TEST_CASE("furnace: a diffuse sphere of albedo rho under uniform white gives rho", "[integrator]") {
    for (float rho : {0.18f, 0.5f, 0.9f}) {
        auto l = load(write_scene("furnace.json", sphere_scene(fmt::format("color({}) * diffuse(N)", rho),
                                                               R"({"type": "constant", "radiance": [1, 1, 1]})")));
        INFO(l->diag.format_all());
        REQUIRE(l->world);
        RenderOptions opt;
        opt.progress = false;
        ImageRgb img = render::render(*l->world, opt);
        // Central 8x8 pixels: all inside the silhouette. Without Russian roulette noise
        // the value would be exact; 64 spp x 64 px keeps the error below 0.5%.
        Rgb m = mean_over(img, 12, 12, 20, 20);
        CHECK(m.x == Approx(rho).epsilon(0.005));
        CHECK(m.y == Approx(rho).epsilon(0.005));
        CHECK(img.at(0, 0).x == Approx(1.0f));  // background: the environment itself
    }
}

TEST_CASE("furnace: a smooth glass sphere under uniform white is invisible", "[integrator]") {
    auto l = load(write_scene("glass.json", sphere_scene(R"(dielectric_bsdf(N, vector(0), color(1), color(1), 0, 0, 1.5, \"ggx\"))",
                                                         R"({"type": "constant", "radiance": [1, 1, 1]})")));
    INFO(l->diag.format_all());
    REQUIRE(l->world);
    RenderOptions opt;
    opt.progress = false;
    Rgb m = mean_over(render::render(*l->world, opt), 12, 12, 20, 20);
    CHECK(m.x == Approx(1.0f).epsilon(0.01));
}

TEST_CASE("max_depth: 1 shows only emitters, 2 is direct lighting", "[integrator]") {
    const std::string env = R"({"type": "constant", "radiance": [1, 1, 1]})";
    auto one = load(write_scene("d1.json", sphere_scene("color(0.5) * diffuse(N)", env, 1)));
    auto two = load(write_scene("d2.json", sphere_scene("color(0.5) * diffuse(N)", env, 2)));
    REQUIRE(one->world);
    REQUIRE(two->world);
    RenderOptions opt;
    opt.progress = false;
    ImageRgb a = render::render(*one->world, opt), b = render::render(*two->world, opt);
    CHECK(mean_over(a, 12, 12, 20, 20).x == 0.0f);
    CHECK(a.at(0, 0).x == Approx(1.0f));
    // Direct light only: a convex sphere sees the whole sky, so one bounce gives rho.
    CHECK(mean_over(b, 12, 12, 20, 20).x == Approx(0.5f).epsilon(0.01));
}

TEST_CASE("render: bit-identical images for any thread count", "[integrator]") {
    auto l = load(write_scene("threads.json",
                              sphere_scene(R"(0.5 * conductor_bsdf(N, vector(0), 0.3, 0.3, color(0.2), color(3), \"ggx\") + color(0.3) * diffuse(N))",
                                           R"({"type": "constant", "radiance": [0.5, 0.7, 1]})")));
    REQUIRE(l->world);
    RenderOptions opt;
    opt.progress = false;
    opt.spp = 8;
    opt.threads = 1;
    ImageRgb a = render::render(*l->world, opt);
    opt.threads = 2;
    ImageRgb b = render::render(*l->world, opt);
    CHECK(a.data == b.data);
    opt.seed = 7;
    CHECK(render::render(*l->world, opt).data != a.data);
}

TEST_CASE("render: packets of pixel blocks give the ray-by-ray image bit for bit", "[integrator]") {
    // The block loop interleaves 16 paths and traces their rays as Embree packets; each
    // pixel's random numbers and sums keep their order, so nothing may change. A film
    // of 30 x 29 leaves partial tiles and blocks; glass gives long paths, max_depth 3
    // cuts paths in the middle, and an odd spp ends pixels at different steps.
    const std::string env = R"({"type": "constant", "radiance": [0.5, 0.7, 1]})";
    for (auto [expr, depth] : {std::pair<std::string, int>{R"(0.5 * conductor_bsdf(N, vector(0), 0.3, 0.3, color(0.2), color(3), \"ggx\") + color(0.3) * diffuse(N))", 64},
                               {R"(dielectric_bsdf(N, vector(0), color(1), color(1), 0.2, 0.2, 1.5, \"ggx\"))", 64},
                               {"color(0.8) * diffuse(N)", 3},
                               // Plans that vary: their roots are evaluated for all the
                               // lanes that hit the sphere in one batch.
                               {R"((0.3 + 0.6 * color(noise(\"perlin\", P * 4))) * diffuse(N) + 0.25 * microfacet(\"ggx\", N, 0.2 + 0.3 * noise(P * 7), 1.5, 0))", 64},
                               {"color(u, v, 0.5) * diffuse(N) + max(0, P[1]) * emission()", 64}}) {
        auto l = load(write_scene("packets.json", sphere_scene(expr, env, depth)));
        INFO(expr);
        REQUIRE(l->world);
        RenderOptions opt;
        opt.progress = false;
        opt.width = 30;
        opt.height = 29;
        opt.spp = 5;
        RenderStats packets = cl::test::check_packets_match_rays(*l->world, opt);
        CHECK(packets.rays > packets.samples);
    }
}

TEST_CASE("closure plan: weights, sums, layers and emission", "[plan]") {
    cl::test::PlanFixture f;
    Bsdf& bsdf = f.bsdf;
    auto plan_of = [&](const std::string& expr) { f.plan(expr).shade(f.sp, f.scratch, bsdf); };
    plan_of("color(0.2, 0.4, 0.6) * diffuse(N) + 0.5 * diffuse(N)");
    REQUIRE(bsdf.size() >= 1);
    Rgb total = bsdf.albedo(Vec3(0, 0, 1));
    CHECK(total.x == Approx(0.7f));
    CHECK(total.z == Approx(1.1f));

    // layer(top, base): base weighted by 1 - albedo(top) = 1 - F(normal incidence) for
    // a smooth dielectric coat of IOR 1.5 (F = 0.04).
    plan_of(R"(layer(dielectric_bsdf(N, vector(0), color(1), color(1), 0, 0, 1.5, "ggx"), color(0.5) * diffuse(N)))");
    REQUIRE(bsdf.size() == 2);
    CHECK(bsdf.albedo(Vec3(0, 0, 1)).x == Approx(0.04f + 0.96f * 0.5f).epsilon(1e-3));

    plan_of("color(3, 2, 1) * emission()");
    CHECK(bsdf.size() == 0);
    CHECK(bsdf.emission.x == 3.0f);
    CHECK(bsdf.emission.z == 1.0f);

    plan_of("uniform_edf(color(2)) * 0.5");
    CHECK(bsdf.emission.y == Approx(1.0f));

    // Negative and NaN-producing weights are guarded to zero.
    plan_of("color(-1, 0.5, 0.5) * diffuse(N)");
    CHECK(bsdf.albedo(Vec3(0, 0, 1)).x == 0.0f);
}

TEST_CASE("closure plan: fixed plans shade as the general walk does, bit for bit", "[plan]") {
    cl::test::PlanFixture f;
    // N == Ng at this point, so diffuse(Ng), which takes the general walk (its normal is
    // no plain N), must give exactly the lobes of the fixed diffuse(N).
    f.sp.N = f.sp.Ng = normalize(Vec3(0.3f, -0.4f, 0.8f));
    f.sp.I = normalize(Vec3(-0.2f, 0.1f, -1));
    const Vec3 wi = -f.sp.I, wo = normalize(Vec3(0.5f, 0.2f, 0.6f));
    auto bits = [](Vec3 v) { return std::array<float, 3>{v.x, v.y, v.z}; };
    const std::pair<const char*, const char*> pairs[] = {
        {"color(0.5) * diffuse(N)", "color(0.5) * diffuse(Ng)"},
        {"color(0.2, 0.4, 0.6) * diffuse(N) + 0.3 * emission() + 0.25 * oren_nayar(N, 0.4)",
         "color(0.2, 0.4, 0.6) * diffuse(Ng) + 0.3 * emission() + 0.25 * oren_nayar(Ng, 0.4)"},
        {"color(-1, 0.5, 2) * diffuse(N)", "color(-1, 0.5, 2) * diffuse(Ng)"},  // clamped the same
    };
    for (const auto& [fixed_expr, walked_expr] : pairs) {
        INFO(fixed_expr);
        ClosurePlan fixed = f.plan(fixed_expr), walked = f.plan(walked_expr);
        REQUIRE(fixed.fixed());
        REQUIRE_FALSE(walked.fixed());
        CHECK_FALSE(fixed.reads_surface_params());
        Bsdf a, b;
        fixed.shade(f.sp, f.scratch, a);
        walked.shade(f.sp, f.scratch, b);
        REQUIRE(a.size() == b.size());
        REQUIRE(a.size() >= 1);
        for (size_t i = 0; i < a.size(); ++i) {
            CHECK(bits(a.lobe(i).frame.n) == bits(b.lobe(i).frame.n));
            CHECK(bits(a.lobe(i).frame.s) == bits(b.lobe(i).frame.s));
            CHECK(bits(a.weight(i)) == bits(b.weight(i)));
        }
        CHECK(bits(a.emission) == bits(b.emission));
        CHECK(bits(fixed.fixed_emission()) == bits(a.emission));
        float pa, pb;
        CHECK(bits(a.eval(wi, wo, &pa)) == bits(b.eval(wi, wo, &pb)));
        CHECK(pa == pb);
    }
    // A light's emission, read without shading.
    ClosurePlan light = f.plan("color(10, 5, 2) * emission()");
    REQUIRE(light.fixed());
    CHECK(bits(light.fixed_emission()) == (std::array<float, 3>{10.0f, 5.0f, 2.0f}));
    // Weights that vary over the surface, and fibres framed by dPdu, are not fixed and
    // need the point's surface parameters.
    ClosurePlan textured = f.plan("color(u, v, 0.5) * diffuse(N)");
    CHECK_FALSE(textured.fixed());
    CHECK(textured.reads_surface_params());
    ClosurePlan hair = f.plan("hair_chiang(N, color(0.25), 0.3, 0.3, 1, 0.035, 1.55)");
    CHECK_FALSE(hair.fixed());
    CHECK(hair.reads_surface_params());
}

TEST_CASE("camera: rays made over SIMD lanes are direction()'s, bit for bit", "[integrator]") {
    CameraDesc desc;
    desc.eye = Vec3(0.3f, 2, 6);
    desc.look_at = Vec3(0, -0.5f, 0.1f);
    desc.up = Vec3(0, 1, 0);
    desc.fov_x_deg = 40;
    const Camera camera(desc, 37, 23);
    Rng rng(11, 2);
    // 29 rays: whole SIMD groups and a remainder; film positions past the edges too.
    float x[29], y[29];
    for (int k = 0; k < 29; ++k) x[k] = 60 * rng.next() - 10, y[k] = 40 * rng.next() - 8;
    Vec3 dirs[29];
    camera.directions(x, y, 29, dirs);
    for (int k = 0; k < 29; ++k) {
        const Vec3 want = camera.direction(x[k], y[k]);
        INFO("ray " << k);
        CHECK(dirs[k].x == want.x);
        CHECK(dirs[k].y == want.y);
        CHECK(dirs[k].z == want.z);
        CHECK(std::fabs(length(dirs[k]) - 1.0f) < 1e-6f);
    }
}

TEST_CASE("closure plan: roots evaluated over many points shade as one point does, bit for bit", "[plan]") {
    // The block renderer evaluates the roots of all lanes that hit one object in one
    // batch (ClosurePlan::evaluate_roots); each lane must get shade()'s own lobes.
    cl::test::PlanFixture f;
    auto bits = [](Vec3 v) { return std::array<float, 3>{v.x, v.y, v.z}; };
    const char* exprs[] = {
        R"((0.3 + 0.6 * color(noise("perlin", P * 4))) * diffuse(N) + 0.25 * microfacet("ggx", N, 0.2 + 0.3 * noise(P * 7), 1.5, 0))",
        "color(u, v, 0.5) * diffuse(N) + (P[0] * P[0] + 1e-3 / u) * emission()",
        "v * diffuse(N) + 0.5 * u * emission()",  // float weights
        "0.5 * layer(conductor_bsdf(N, dPdu, 0.1 + v, 0.2, color(0.2), color(3), \"ggx\"), color(I[2] * I[2]) * diffuse(N))",
    };
    Rng rng(5, 3);
    for (const char* expr : exprs) {
        INFO(expr);
        ClosurePlan plan = f.plan(expr);
        REQUIRE(plan.varies());
        const size_t floats = plan.root_floats();
        REQUIRE(floats > 0);
        // 77 points (more than one SIMD width and batch chunk, not a multiple of either),
        // u = 0 and non-finite values included.
        std::vector<ShadingPoint> points(77);
        for (size_t i = 0; i < points.size(); ++i) {
            ShadingPoint& sp = points[i];
            sp.P = Vec3(4 * rng.next() - 2, 4 * rng.next() - 2, 4 * rng.next() - 2);
            sp.N = sp.Ng = normalize(Vec3(rng.next() - 0.5f, rng.next() - 0.5f, 1));
            sp.I = normalize(Vec3(rng.next() - 0.5f, rng.next() - 0.5f, -1));
            sp.dPdu = Vec3(1, rng.next(), 0);
            sp.dPdv = Vec3(0, 1, rng.next());
            sp.u = i == 3 ? 0.0f : rng.next();
            sp.v = i == 5 ? 1e30f : rng.next();
        }
        std::vector<const ShadingPoint*> ptrs;
        for (const ShadingPoint& sp : points) ptrs.push_back(&sp);
        std::vector<float> roots(floats * points.size(), -1.0f);
        plan.evaluate_roots(ptrs.data(), ptrs.size(), f.scratch, roots.data());
        size_t lobes = 0;
        for (size_t i = 0; i < points.size(); ++i) {
            INFO("point " << i);
            Bsdf alone, batched;
            plan.shade(points[i], f.scratch, alone);
            plan.shade(points[i], f.scratch, batched, roots.data() + i * floats);
            REQUIRE(alone.size() == batched.size());
            for (size_t k = 0; k < alone.size(); ++k) {
                CHECK(bits(alone.weight(k)) == bits(batched.weight(k)));
                CHECK(bits(alone.lobe(k).frame.s) == bits(batched.lobe(k).frame.s));
            }
            CHECK(bits(alone.emission) == bits(batched.emission));
            lobes += alone.size();
        }
        CHECK(lobes >= points.size());
    }
}

TEST_CASE("closure plan: every catalog BSDF the tracer models yields a lobe", "[plan]") {
    cl::test::PlanFixture f;
    f.sp.I = normalize(Vec3(0.3f, 0, -1));
    const char* exprs[] = {
        "diffuse(N)", "oren_nayar(N, 0.3)", "translucent(N)", "phong(N, 20)", "ward(N, vector(1, 0, 0), 0.2, 0.1)",
        R"(microfacet("ggx", N, vector(0), 0.2, 0.2, 1.5, 2))", R"(microfacet("beckmann", N, 0.3, 1.5, 0))",
        "reflection(N, 1.5)", "refraction(N, 1.5)", "transparent()", "transparent_bsdf()",
        "subsurface_bssrdf(N, color(0.5), color(1), 0)", "oren_nayar_diffuse_bsdf(N, color(0.5), 0.3)",
        "burley_diffuse_bsdf(N, color(0.5), 0.3)", "translucent_bsdf(N, color(0.5))", "sheen_bsdf(N, color(0.5), 0.3)",
        R"(dielectric_bsdf(N, vector(0), color(1), color(1), 0.2, 0.2, 1.5, "ggx"))",
        R"(conductor_bsdf(N, vector(0), 0.2, 0.2, color(0.2), color(3), "beckmann"))",
        R"(generalized_schlick_bsdf(N, vector(0), color(1), color(0), 0.2, 0.2, color(0.04), color(1), 5, "ggx"))",
        "hair_chiang(N, color(0.25), 0.3, 0.3, 1, 0.035, 1.55)", "hair_huang(N, color(0.25), 0.3, 0.035, 1.55, 0.85, 1, 1, 1)",
        "chiang_hair_bsdf(N, vector(1, 0, 0), color(1), color(1), color(1), 1.55, 0.1, 0.05, 0.2, 0.3, 0.3, 0.3, 0.5, color(0.25))",
        "hair_reflection(N, 0.1, 0.5, vector(1, 0, 0), 0)", "hair_transmission(N, 0.1, 0.5, vector(0), 0)"};
    for (const char* e : exprs) {
        INFO(e);
        ClosurePlan p = f.plan(e);
        CHECK(p.may_scatter());
        p.shade(f.sp, f.scratch, f.bsdf);
        CHECK(f.bsdf.size() == 1);
        CHECK_FALSE(f.bsdf.empty());
    }
}

TEST_CASE("scene files: errors point at file:line:col", "[scene]") {
    struct Bad {
        const char* text;
        const char* message;
        int line;
    };
    const Bad cases[] = {
        {"{\n  \"camera\": {\"eye\": [0, 0], \"look_at\": [0, 0, 0], \"fov_x\": 30}\n}", "\"eye\" must be an array of 3", 2},
        {"{\n  \"camera\": {\"eye\": [0, 0, 4], \"look_at\": [0, 0, 0], \"fov_x\": 30},\n  \"objects\": [\n    {\"mesh\": \"missing.obj\", \"material\": {\"expression\": \"diffuse(N)\"}}\n  ]\n}",
         "missing.obj", 4},
        {"{\n  \"camera\": {\"eye\": [0, 0, 4], \"look_at\": [0, 0, 0], \"fov_x\": 30},\n  \"film\": {\"width\": -3}\n}",
         "\"width\" must be an integer", 3},
        {"{\n  \"camera\": {\"eye\": [0, 0, 4], \"look_at\": [0, 0, 0], \"fov_x\": 30},\n  \"environment\": {\"type\": \"sky\"}\n}",
         "unknown environment type", 3},
        {"{\n  \"camera\": {\"eye\": [0, 0, 4],\n  \"look_at\": [0, 0, 0] ", "invalid JSON", 3},
        // An inline expression's error is located in "<expr>", with a note at the scene's string.
        {"{\n  \"camera\": {\"eye\": [0, 0, 4], \"look_at\": [0, 0, 0], \"fov_x\": 30},\n  \"objects\": [\n    {\"sphere\": {\"center\": [0, 0, 0], \"radius\": 1}, \"material\": {\"expression\": \"0.5 * diffuse(N\"}}\n  ]\n}",
         "expected ')'", 4},
    };
    for (const Bad& b : cases) {
        SourceManager sm;
        Diagnostics diag(sm);
        auto s = load_scene(write_scene("bad.json", b.text), load_material_with_frontend, sm, diag);
        std::string out = diag.format_all();
        INFO(out);
        CHECK_FALSE(s);
        CHECK(out.find(b.message) != std::string::npos);
        CHECK(out.find("bad.json:" + std::to_string(b.line) + ":") != std::string::npos);
    }
}

TEST_CASE("render: ray by ray equals packets on a reference scene whose camera rays round differently", "[integrator]") {
    // Embree's coherent packet intersector and its single-ray one disagree on about one
    // camera ray in 10^6; on this film at 64 spp that changed one sample of pixel
    // (127, 51) until ray-by-ray mode traced its camera rays as coherent packets too.
    auto l = load(std::string(CL_TEST_DATA) + "/reference/area_gold_ggx_0p3_ground.json");
    REQUIRE(l->world);
    RenderOptions opt;
    opt.progress = false;
    opt.spp = 64;
    opt.crop_x0 = 120, opt.crop_x1 = 136, opt.crop_y0 = 48, opt.crop_y1 = 56;
    cl::test::check_packets_match_rays(*l->world, opt);
}
