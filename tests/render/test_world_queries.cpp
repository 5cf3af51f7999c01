// The World's ray queries and shading points as the block renderer uses them: packets
// of every size (masked lanes, the single-ray fallback below kMinPacket) give the hits
// and occlusions of one ray at a time, a shading point written into a used slot equals
// a fresh one, and scenes of several objects, varying plans and an area light render
// the ray-by-ray image bit for bit.
#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <vector>

#include "render/renderer.h"
#include "render/rng.h"
#include "scene_util.h"

using namespace cl;
using namespace cl::render;

namespace {

// A sphere and a ground quad under a quad light facing down, and a constant sky:
// camera, bounce and shadow rays with finite and infinite lengths.
std::string two_objects_and_a_light(
    const std::string& sphere_material,
    const std::string& ground_material = R"((0.3 + 0.4 * color(noise(\"perlin\", P * 3))) * diffuse(N))") {
    return fmt::format(R"json({{
  "camera": {{"eye": [0, 1.5, 5], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_x": 40}},
  "film": {{"width": 27, "height": 21, "spp": 3}},
  "environment": {{"type": "constant", "radiance": [0.2, 0.3, 0.4]}},
  "objects": [
    {{"sphere": {{"center": [0, 0, 0], "radius": 1, "segments": 48, "rings": 24}},
     "material": {{"expression": "{}"}}}},
    {{"quad": {{"origin": [-4, -1, 4], "edge_u": [8, 0, 0], "edge_v": [0, 0, -8]}},
     "material": {{"expression": "{}"}}}}],
  "lights": [
    {{"quad": {{"origin": [-0.5, 3, -0.5], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1]}},
     "material": {{"expression": "color(8) * emission()"}}}}],
  "integrator": {{"max_depth": 8}}
}})json",
                       sphere_material, ground_material);
}

bool same_hit(const Hit& a, const Hit& b) {
    if (a.object != b.object) return false;
    return a.object == Hit::kMiss || (a.prim == b.prim && a.t == b.t && a.b1 == b.b1 && a.b2 == b.b2);
}

bool same_bits(const ShadingPoint& a, const ShadingPoint& b) {
    static_assert(sizeof(ShadingPoint) == 20 * sizeof(float), "ShadingPoint has no padding");
    return std::memcmp(&a, &b, sizeof(ShadingPoint)) == 0;
}

Vec3 random_direction(Rng& rng) {
    return normalize(Vec3(2 * rng.next() - 1, 2 * rng.next() - 1, 2 * rng.next() - 1));
}

}  // namespace

TEST_CASE("world: packet queries of every size give the single-ray hits and occlusions", "[world]") {
    auto l = cl::test::load_world(cl::test::write_scene("world_queries.json", two_objects_and_a_light("color(0.5) * diffuse(N)")));
    REQUIRE(l->world);
    const World& w = *l->world;
    Rng rng(11, 3);
    const Vec3 eye(0, 1.5f, 5);
    int hits = 0, misses = 0, blocked = 0, free = 0;
    for (int round = 0; round < 40; ++round) {
        for (int n = 1; n <= World::kPacketSize; ++n) {
            Vec3 origins[World::kPacketSize], dirs[World::kPacketSize];
            float tmax[World::kPacketSize];
            for (int i = 0; i < n; ++i) {
                origins[i] = Vec3(3 * rng.next() - 1.5f, 2.5f * rng.next() - 0.9f, 3 * rng.next() - 1.5f);
                dirs[i] = random_direction(rng);
                tmax[i] = 0.05f + 4 * rng.next();
            }
            Hit packet[World::kPacketSize], coherent[World::kPacketSize];
            bool occluded[World::kPacketSize];
            w.intersect_packet(origins, dirs, n, packet);
            w.intersect_coherent(eye, dirs, n, coherent);
            w.occluded_packet(origins, dirs, tmax, n, occluded);
            for (int i = 0; i < n; ++i) {
                Hit one, from_eye;
                w.intersect(origins[i], dirs[i], std::numeric_limits<float>::infinity(), one);
                w.intersect(eye, dirs[i], std::numeric_limits<float>::infinity(), from_eye);
                INFO("n " << n << " ray " << i);
                CHECK(same_hit(packet[i], one));
                CHECK(same_hit(coherent[i], from_eye));
                const bool single = w.occluded(origins[i], dirs[i], tmax[i]);
                CHECK(occluded[i] == single);
                (one.object == Hit::kMiss ? misses : hits) += 1;
                (single ? blocked : free) += 1;
            }
        }
    }
    // Both outcomes of both queries occur, so the comparisons above mean something.
    CHECK(hits > 100);
    CHECK(misses > 100);
    CHECK(blocked > 100);
    CHECK(free > 100);
}

TEST_CASE("world: a shading point written into a used slot equals a fresh one", "[world]") {
    // The sphere's plan reads u, v (a colour of them); the ground's is constant, so its
    // points must come out with u, v, dPdu, dPdv zero whatever the slot held.
    auto l = cl::test::load_world(cl::test::write_scene(
        "world_points.json", two_objects_and_a_light("color(u, v, 0.5) * diffuse(N)", "color(0.4) * diffuse(N)")));
    REQUIRE(l->world);
    const World& w = *l->world;
    Rng rng(5, 9);
    int with_params = 0, without = 0;
    for (int k = 0; k < 400; ++k) {
        const Vec3 o(0, 1.5f, 5), d = normalize(Vec3(0.8f * rng.next() - 0.4f, -0.6f * rng.next(), -1));
        Hit hit;
        if (!w.intersect(o, d, std::numeric_limits<float>::infinity(), hit)) continue;
        ShadingPoint used;
        used.u = used.v = 7;
        used.dPdu = used.dPdv = used.P = used.N = Vec3(3, -2, 1);
        w.shading_point(hit, d, used);
        const ShadingPoint fresh = w.shading_point(hit, d);
        CHECK(same_bits(used, fresh));
        if (hit.object == 0) {
            ++with_params;
            CHECK((fresh.u != 0 || fresh.v != 0));
        } else {
            ++without;
            CHECK((fresh.u == 0 && fresh.v == 0 && is_black(fresh.dPdu) && is_black(fresh.dPdv)));
        }
    }
    CHECK(with_params > 50);
    CHECK(without > 50);
}

TEST_CASE("world: a texture-only plan's shading points carry u, v but no tangents", "[world]") {
    // The sphere's plan is texture(u, v) lookups only (reads_texels): it reads no dPdu,
    // dPdv, so shading_point skips them; the ground's program reads dPdu, so it gets them.
    // The texture beside the scene file (the allowed texture root).
    const auto dir = std::filesystem::temp_directory_path() / "cl_test_render";
    std::filesystem::create_directories(dir);
    std::filesystem::copy_file(CL_SHARED_DIR "/reference/textures/quadrants_8x8.exr", dir / "world_quadrants.exr",
                               std::filesystem::copy_options::overwrite_existing);
    const std::string tex = "texture(\\\"world_quadrants.exr\\\", u, v) * diffuse(N)";
    auto l = cl::test::load_world(
        cl::test::write_scene("world_tangents.json", two_objects_and_a_light(tex, "dot(dPdu, dPdu) * diffuse(N)")));
    INFO(l->diag.format_all());
    REQUIRE(l->world);
    const World& w = *l->world;
    REQUIRE(w.plan(0).reads_texels());
    CHECK(w.plan(0).reads_surface_params());
    CHECK_FALSE(w.plan(0).reads_surface_tangents());
    CHECK(w.plan(1).reads_surface_tangents());
    Rng rng(4, 2);
    ShadeScratch scratch;
    int sphere = 0, ground = 0;
    for (int k = 0; k < 400; ++k) {
        const Vec3 o(0, 1.5f, 5), d = normalize(Vec3(0.8f * rng.next() - 0.4f, -0.6f * rng.next(), -1));
        Hit hit;
        if (!w.intersect(o, d, std::numeric_limits<float>::infinity(), hit) || hit.object > 1) continue;
        ShadingPoint used;
        used.dPdu = used.dPdv = Vec3(3, -2, 1);
        w.shading_point(hit, d, used);
        ShadingPoint sp = w.shading_point(hit, d);
        CHECK(same_bits(used, sp));
        if (hit.object == 0) {
            ++sphere;
            CHECK((sp.u != 0 || sp.v != 0));
            CHECK((is_black(sp.dPdu) && is_black(sp.dPdv)));
            // The plan truly ignores them: made-up tangents shade to the same bits.
            Bsdf a, b;
            w.plan(0).shade(sp, scratch, a);
            sp.dPdu = Vec3(1, 2, 3), sp.dPdv = Vec3(-4, 5, 6);
            w.plan(0).shade(sp, scratch, b);
            REQUIRE(a.size() == b.size());
            for (size_t i = 0; i < a.size(); ++i)
                for (int c = 0; c < 3; ++c) CHECK(a.weight(i)[c] == b.weight(i)[c]);
        } else {
            ++ground;
            CHECK(dot(sp.dPdu, sp.dPdu) == Approx(64.0f));  // the quad's edge_u, 8 long
            CHECK(dot(sp.dPdv, sp.dPdv) == Approx(64.0f));
        }
    }
    CHECK(sphere > 50);
    CHECK(ground > 50);
}

TEST_CASE("world: has_varying_plan says whether any object's plan needs roots", "[world]") {
    auto constant = cl::test::load_world(cl::test::write_scene(
        "world_fixed.json", cl::test::sphere_scene("color(0.5) * diffuse(N)", R"({"type": "constant", "radiance": [1, 1, 1]})")));
    REQUIRE(constant->world);
    CHECK_FALSE(constant->world->has_varying_plan());
    auto varying = cl::test::load_world(cl::test::write_scene("world_varying.json", two_objects_and_a_light("color(0.5) * diffuse(N)")));
    REQUIRE(varying->world);
    CHECK(varying->world->has_varying_plan());  // the ground's noise
}

TEST_CASE("render: several objects, varying plans and an area light give the ray-by-ray image", "[world][integrator]") {
    // The block renderer's stages run over the step's ray slots (camera rays, then the
    // others), batch the roots of each object's hits and trace the shadow rays of the
    // light in packets: none of it may change a pixel, for 1 or 2 threads.
    for (const char* sphere : {"color(u, v, 0.5) * diffuse(N)",
                               R"(0.5 * conductor_bsdf(N, vector(0), 0.2 + 0.3 * v, 0.3, color(0.2), color(3), \"ggx\") + color(0.3) * diffuse(N))"}) {
        auto l = cl::test::load_world(cl::test::write_scene("world_render.json", two_objects_and_a_light(sphere)));
        INFO(sphere);
        REQUIRE(l->world);
        RenderOptions opt;
        opt.progress = false;
        opt.threads = 1;
        RenderStats st = cl::test::check_packets_match_rays(*l->world, opt);
        CHECK(st.rays > st.samples);  // paths bounce
        const ImageRgb one = render::render(*l->world, opt);
        opt.threads = 2;
        CHECK(render::render(*l->world, opt).data == one.data);
        double sum = 0;
        for (float v : one.data) sum += v;
        CHECK(sum > 0);
    }
}
