// The plan's own texel lookups (plan_textures.h) must give what the evaluator gives
// through OIIO: the same material with explicit zero derivatives (which keeps the
// evaluator and gives OIIO the same zero footprint) is the reference, at hits inside
// and outside the [0, 1] UV square, for every wrap mode the shortcut takes.
#include <catch2/catch.hpp>

#include <array>
#include <cfloat>
#include <cmath>
#include <filesystem>
#include <limits>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include "render/rng.h"
#include "scene_util.h"

using namespace cl::render;

namespace {

// Two spheres with the two materials; texture paths are relative to `root`.
std::string two_spheres(const std::string& fast, const std::string& reference,
                        const std::string& root = CL_SHARED_DIR "/reference") {
    return fmt::format(R"({{
  "root": "{}",
  "camera": {{"eye": [0, 0, 4], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_x": 30}},
  "film": {{"width": 8, "height": 8, "spp": 1}},
  "environment": {{"type": "constant", "radiance": [1, 1, 1]}},
  "objects": [
    {{"sphere": {{"center": [0, 0, 0], "radius": 1, "segments": 16, "rings": 8}}, "material": {{"expression": "{}"}}}},
    {{"sphere": {{"center": [0, 0, 0], "radius": 1, "segments": 16, "rings": 8}}, "material": {{"expression": "{}"}}}}]
}})",
                       root, fast, reference);
}

// The block renderer's batched roots (ClosurePlan::evaluate_roots over many points) of
// the texel shortcut: bit for bit what shade() computes at each point alone, with the
// points the shortcut declines (UVs beyond its range, NaN) taken by the evaluator.
// The first 150 points have barycentrics up to 3x outside their triangle (UVs beyond
// [0, 1]); the last 150 lie inside theirs, so that runs of four interior points take
// the packed lookups (bilerp4.h) for RGB files.
void check_batch_matches_points(const World& w, size_t tris, Rng& rng) {
    const ClosurePlan& plan = w.plan(0);
    std::vector<ShadingPoint> points;
    for (int k = 0; k < 300; ++k) {
        Hit h;
        h.object = 0;
        h.prim = uint32_t(std::min<size_t>(size_t(rng.next() * float(tris)), tris - 1));
        const float spread = k < 150 ? 6.0f : 0.5f, shift = k < 150 ? 2.5f : 0.0f;
        h.b1 = spread * rng.next() - shift;
        h.b2 = spread * rng.next() - shift;
        points.push_back(w.shading_point(h, Vec3(0, 0, -1)));
    }
    points[7].u = 3e6f;
    points[90].v = std::numeric_limits<float>::quiet_NaN();
    std::vector<const ShadingPoint*> ptrs;
    for (const ShadingPoint& sp : points) ptrs.push_back(&sp);
    ShadeScratch scratch;
    std::vector<float> roots(plan.root_floats() * points.size());
    plan.evaluate_roots(ptrs.data(), ptrs.size(), scratch, roots.data());
    auto bits = [](Vec3 v) { return std::array<float, 3>{v.x, v.y, v.z}; };
    for (size_t i = 0; i < points.size(); ++i) {
        INFO("point " << i);
        Bsdf alone, batched;
        plan.shade(points[i], scratch, alone);
        plan.shade(points[i], scratch, batched, roots.data() + i * plan.root_floats());
        REQUIRE(alone.size() == batched.size());
        if (alone.size()) CHECK(bits(alone.weight(0)) == bits(batched.weight(0)));
    }
}

}  // namespace

TEST_CASE("plan texel lookups equal the evaluator's OIIO lookups", "[plan][texture]") {
    const char* files[] = {"textures/stripes_192x96.exr", "textures/quadrants_8x8.exr", "textures/checker_256x128.exr"};
    const char* wraps[] = {"periodic", "clamp", "black", ""};
    for (const char* file : files)
        for (const char* wrap : wraps) {
            std::string opt = *wrap ? fmt::format(", \\\"wrap\\\", \\\"{}\\\"", wrap) : std::string();
            std::string fast = fmt::format("texture(\\\"{}\\\", u, v{}) * diffuse(N)", file, opt);
            std::string ref = fmt::format("texture(\\\"{}\\\", u, v, 0, 0, 0, 0{}) * diffuse(N)", file, opt);
            auto l = cl::test::load_world(cl::test::write_scene("plan_tex.json", two_spheres(fast, ref)));
            INFO(file << " wrap '" << wrap << "' " << l->diag.format_all());
            REQUIRE(l->world);
            const World& w = *l->world;
            CHECK(w.plan(0).reads_texels());
            CHECK_FALSE(w.plan(1).reads_texels());
            ShadeScratch scratch;
            Bsdf a, b;
            Rng rng(9, 1);
            size_t compared = 0;
            double max_err = 0;
            const size_t tris = l->scene->objects[0].mesh.triangle_count();
            for (int k = 0; k < 2000; ++k) {
                // Barycentrics up to 3x outside the triangle: UVs beyond [0, 1] test the wrap.
                Hit h;
                h.prim = uint32_t(std::min<size_t>(size_t(rng.next() * float(tris)), tris - 1));
                h.b1 = 6.0f * rng.next() - 2.5f;
                h.b2 = 6.0f * rng.next() - 2.5f;
                h.object = 0;
                ShadingPoint sp = w.shading_point(h, Vec3(0, 0, -1));
                w.plan(0).shade(sp, scratch, a);
                h.object = 1;
                w.plan(1).shade(w.shading_point(h, Vec3(0, 0, -1)), scratch, b);
                // A black texel weight drops the lobe: compare the weights, 0 when dropped.
                Rgb wa = a.size() ? a.weight(0) : Rgb(0.0f), wb = b.size() ? b.weight(0) : Rgb(0.0f);
                for (int c = 0; c < 3; ++c) max_err = std::max(max_err, double(std::fabs(wa[c] - wb[c])));
                compared += a.size() > 0;
            }
            CHECK(compared > 1000);
            CHECK(max_err < 2e-6);
            check_batch_matches_points(w, tris, rng);
        }
}

// The stores skip the evaluator's scrub only when every texel is finite and bounded
// (PlanTextures::bounded_): a file with NaN, Inf and huge texels must still give
// finite root values (NaN -> 0, Inf -> FLT_MAX), in the batched lookups and in
// shade()'s own; finite texels pass unchanged, inside the image (the four-texel fast
// path) and at its border.
TEST_CASE("plan texel lookups still scrub a file with non-finite texels", "[plan][texture]") {
    constexpr int kW = 4, kH = 4;
    std::vector<float> texels(kW * kH * 3, 0.5f);
    const float inf = std::numeric_limits<float>::infinity();
    texels[3 * (1 * kW + 1) + 0] = std::numeric_limits<float>::quiet_NaN();
    texels[3 * (1 * kW + 1) + 1] = inf;
    texels[3 * (2 * kW + 2) + 2] = 3e38f;  // beyond the shortcut's bound, finite
    texels[3 * (2 * kW + 3) + 2] = 3e38f;
    const std::filesystem::path dir =  // the scene's root
        std::filesystem::path(cl::test::write_rgb_exr("nonfinite_4x4.exr", kW, kH, texels)).parent_path();
    const std::string expr = "texture(\\\"nonfinite_4x4.exr\\\", u, v, \\\"wrap\\\", \\\"clamp\\\") * diffuse(N)";
    auto l = cl::test::load_world(
        cl::test::write_scene("plan_tex_nonfinite.json", two_spheres(expr, expr, dir.string())));
    INFO(l->diag.format_all());
    REQUIRE(l->world);
    const World& w = *l->world;
    const ClosurePlan& plan = w.plan(0);
    REQUIRE(plan.reads_texels());
    const size_t stride = plan.root_floats();
    REQUIRE(stride == 3);
    // Texel (x, y)'s centre is (u, v) = ((x + 0.5) / W, (y + 0.5) / H); between the
    // centres of (1, 1) and (2, 2) a lookup reads the NaN and Inf texels, halfway
    // between (2, 2) and (3, 2) the two huge ones; the last two read 0.5 texels only,
    // inside the image and on its last row (clamped).
    std::vector<ShadingPoint> points(4);
    points[0].u = 1.75f / kW, points[0].v = 1.75f / kH;
    points[1].u = 3.0f / kW, points[1].v = 2.5f / kH;
    points[2].u = 0.75f / kW, points[2].v = 2.75f / kH;
    points[3].u = 1.5f / kW, points[3].v = 3.75f / kH;
    std::vector<const ShadingPoint*> ptrs;
    for (const ShadingPoint& sp : points) ptrs.push_back(&sp);
    ShadeScratch scratch;
    std::vector<float> roots(stride * points.size(), -1.0f);
    plan.evaluate_roots(ptrs.data(), ptrs.size(), scratch, roots.data());
    for (float r : roots) CHECK(std::isfinite(r));
    CHECK(roots[0] == 0.0f);            // NaN scrubbed
    CHECK(roots[1] == FLT_MAX);         // Inf scrubbed
    CHECK(roots[3 + 2] == 3e38f);
    for (size_t i = 6; i < 12; ++i) CHECK(roots[i] == 0.5f);
    // shade() without batched roots looks them up itself, with the same scrub.
    const size_t before = plan.nonfinite_count();
    Bsdf bsdf;
    points[0].N = points[0].Ng = Vec3(0, 0, 1);
    points[0].I = Vec3(0, 0, -1);
    plan.shade(points[0], scratch, bsdf);
    CHECK(plan.nonfinite_count() == before);  // the evaluator's contract: no NaN reached the plan
}
