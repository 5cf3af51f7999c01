// Baking, session 3 additions: the half conversion of the baker's rows, a baked
// texture that comes out constant becoming a constant, and where the error for a
// resolution over the cap points.
#include <Imath/half.h>
#include <catch2/catch.hpp>

#include <OpenImageIO/imageio.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>

#include "bake/baker.h"
#include "bake/half_rows.h"
#include "bake/material_bake.h"
#include "emit/emit_osl.h"
#include "eval_test_util.h"
#include "frontend/frontend.h"

using namespace cl;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) { return test::fresh_temp_dir("bake_fold", name); }

// The diffuse weight varies in the graph (it reads u) but not over [0, 1): floor(u *
// 0.5) is 0 there. The roughness varies.
const char* kShader = R"(surface flatbake()
{
    float k = floor(u * 0.5) + 0.25;
    Ci = color(k, 0.5 * k, 0.125) * diffuse(N) + 0.2 * microfacet("ggx", N, 0.2 + 0.5 * u, 1.5, 0);
}
)";

bake::BakeOptions options(const fs::path& dir, const SourceManager& sm, int res) {
    bake::BakeOptions o;
    o.out_dir = dir.string();
    o.material_name = "flat";
    o.resolution = res;
    o.progress = false;
    o.compile.sources = &sm;
    o.compile.texture_roots = {dir.string()};
    return o;
}

}  // namespace

TEST_CASE("planes_to_half gives Imath's bits of the clamped value, for every channel count", "[bake][half]") {
    // Special values, half's boundaries (normal, subnormal, max, rounding ties) and
    // random floats of every magnitude.
    std::vector<float> v = {0.0f, -0.0f, 1.0f, -1.0f, 65504.0f, 65505.0f, 65519.0f, 65520.0f, 1e30f, -1e30f,
                            FLT_MAX, -FLT_MAX, 6.103515625e-05f, 6.0e-05f, 5.96e-08f, 2.98e-08f, 2.99e-08f,
                            1.0f + 1.0f / 2048.0f, 1.0f + 3.0f / 2048.0f, 0.1f, 1e-12f, INFINITY, -INFINITY};
    std::mt19937 rng(7);
    std::uniform_int_distribution<uint32_t> bits(0, 0xffffffffu);
    while (v.size() < 4099) {
        uint32_t b = bits(rng);
        float f;
        std::memcpy(&f, &b, 4);
        if (std::isfinite(f)) v.push_back(f);
    }
    for (int nc : {1, 3, 4}) {
        const size_t n = v.size() / size_t(nc);  // not a multiple of 8: the tail is scalar
        std::vector<std::vector<float>> planes(nc, std::vector<float>(n));
        for (size_t i = 0; i < n; ++i)
            for (int c = 0; c < nc; ++c) planes[c][i] = v[i * size_t(nc) + size_t(c)];
        const float* p[4] = {};
        for (int c = 0; c < nc; ++c) p[c] = planes[c].data();
        std::vector<uint16_t> got(n * size_t(nc), 0xdead);
        bake::planes_to_half(p, nc, n, got.data());
        size_t bad = 0;
        for (size_t i = 0; i < n; ++i)
            for (int c = 0; c < nc; ++c) {
                const float x = planes[c][i];
                const float clamped = std::fmin(std::fmax(x, -65504.0f), 65504.0f);
                bad += got[i * size_t(nc) + size_t(c)] != Imath::half(clamped).bits();
            }
        INFO("channels " << nc);
        CHECK(bad == 0);
    }
    CHECK(bake::float_to_half_clamped(1e9f) == Imath::half(65504.0f).bits());
    CHECK(bake::float_to_half_clamped(-INFINITY) == Imath::half(-65504.0f).bits());
}

TEST_CASE("a baked texture that comes out constant becomes a constant, in the OSL and the summary", "[bake][fold]") {
    const fs::path dir = fresh_dir("flat");
    { std::ofstream(dir / "flatbake.osl") << kShader; }
    SourceManager sm;
    auto m = test::load_shader(dir / "flatbake.osl", sm);
    bake::BakeResult r = bake::bake_material(*m, options(dir, sm, 64));
    INFO(r.summary.report());
    // The roughness varies: one texture. The weight folds: no file for it.
    REQUIRE(r.summary.textures.size() == 1);
    const auto baked = std::find_if(r.summary.constants.begin(), r.summary.constants.end(),
                                    [](const bake::FoldedConstant& c) { return c.baked; });
    REQUIRE(baked != r.summary.constants.end());
    CHECK(baked->value[0] == 0.25f);
    CHECK(baked->value[1] == 0.125f);
    CHECK(baked->value[2] == 0.125f);
    CHECK(m->term(baked->constant).op == Op::Const);
    CHECK(r.summary.report().find("baked texels agree within 0.0001, no texture written") != std::string::npos);
    size_t files = 0;
    for (const auto& e : fs::directory_iterator(dir)) files += e.path().extension() == ".exr";
    CHECK(files == 1);
    // The emitted material reads one texture and has the weight as a literal.
    const std::string osl = emit_osl(*m);
    INFO(osl);
    size_t textures = 0;
    for (size_t at = osl.find("texture("); at != std::string::npos; at = osl.find("texture(", at + 1)) ++textures;
    CHECK(textures == 1);
    CHECK(osl.find("0.25") != std::string::npos);
    CHECK(osl.find("floor") == std::string::npos);
}

TEST_CASE("a 1x1 bake is not folded to a constant", "[bake][fold]") {
    const fs::path dir = fresh_dir("varying");
    { std::ofstream(dir / "flatbake.osl") << kShader; }
    SourceManager sm;
    auto m = test::load_shader(dir / "flatbake.osl", sm);
    // 1x1: a single texel says nothing about the variation, both are textures.
    bake::BakeResult one = bake::bake_material(*m, options(dir, sm, 1));
    CHECK(one.summary.textures.size() == 2);
    for (const bake::FoldedConstant& c : one.summary.constants) CHECK_FALSE(c.baked);
}

TEST_CASE("a resolution over the cap is refused at the argument's file:line:col", "[bake][cap]") {
    const fs::path dir = fresh_dir("cap");
    { std::ofstream(dir / "flatbake.osl") << kShader; }
    SourceManager sm;
    auto m = test::load_shader(dir / "flatbake.osl", sm);
    std::string msg;
    try {
        bake::bake_material(*m, options(dir, sm, 16384));
    } catch (const bake::BakeError& e) {
        msg = e.what();
        CHECK_FALSE(e.io());
    }
    INFO(msg);
    CHECK(std::regex_search(msg, std::regex(R"(flatbake\.osl:[0-9]+:[0-9]+: error: bake resolution 16384 \(--res 16384\) exceeds the cap of 8192)")));
    CHECK(msg.find("--max-res") != std::string::npos);
    CHECK(msg.find("for bake target '") != std::string::npos);
    size_t files = 0;
    for (const auto& e : fs::directory_iterator(dir)) files += e.path().extension() == ".exr";
    CHECK(files == 0);
}

TEST_CASE("mesh bakes see dPdu and dPdv of each triangle's UV map", "[bake][mesh]") {
    const fs::path dir = fresh_dir("dpdu");
    // A 2 x 2 quad in z = 1 whose UVs cover [0.25, 0.75]^2: dP/du = (4, 0, 0), dP/dv = (0, 4, 0).
    { std::ofstream(dir / "quad.obj") << "v -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
                                         "vt 0.25 0.25\nvt 0.75 0.25\nvt 0.75 0.75\nvt 0.25 0.75\n"
                                         "vn 0 0 1\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n"; }
    Material m;
    TermId du = m.global(GlobalId::dPdu), dv = m.global(GlobalId::dPdv);
    SourceManager sm;
    bake::BakeOptions o = options(dir, sm, 16);
    o.mesh_path = (dir / "quad.obj").string();
    // dPdu + u * dPdv varies (a texture); dPdu alone is constant over the chart (folds).
    TermId mixed = m.apply(Fn::Add, {du, m.apply(Fn::Mul, {dv, m.global(GlobalId::u)})});
    bake::BakeResult r = bake::bake(m, {{du, "du"}, {mixed, "mixed"}}, o);
    INFO(r.summary.report());
    REQUIRE(r.summary.constants.size() == 1);
    CHECK(r.summary.constants[0].name == "du");
    CHECK(r.summary.constants[0].value[0] == Approx(4.0f));
    CHECK(r.summary.constants[0].value[1] == 0.0f);
    REQUIRE(r.summary.textures.size() == 1);
    auto in = OIIO::ImageInput::open(r.summary.textures[0].path);
    REQUIRE(in);
    std::vector<float> px(16 * 16 * 3);
    REQUIRE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, px.data()));
    // Texel (8, 8): u = 8.5 / 16, so mixed = (4, 4u, 0).
    const size_t at = (size_t(8) * 16 + 8) * 3;
    CHECK(px[at] == Approx(4.0f).margin(1e-2));
    CHECK(px[at + 1] == Approx(4.0f * 8.5f / 16.0f).margin(1e-2));
}
