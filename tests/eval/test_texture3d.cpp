// texture3d() through OIIO's TextureSystem::texture3d, and texture options that vary
// per point (blur and width, which OIIO takes per lookup).
#include <catch2/catch.hpp>

#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <string>
#include <vector>

#include "../test_image_files.h"
#include "eval/texture.h"
#include "eval_test_util.h"

using namespace cl;
using namespace cl::eval;
namespace fs = std::filesystem;

namespace {

// A w x h RGB float EXR: texel (x, y) = (x, y, (x * y) mod 5) / 8: two ramps and a
// pattern that filtering changes.
std::string write_ramp(const std::string& name, int w, int h) {
    std::vector<float> px;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) px.insert(px.end(), {float(x) / 8, float(y) / 8, float((x * y) % 5) / 8});
    const std::string path = (test::process_temp_dir("texture3d") / name).string();
    test::write_float_image(path, w, h, 3, px.data());
    return path;
}

struct Setup {
    Material m;
    TextureCache cache;
    CompileOptions opt;
    Setup() {
        m.source_path = "t.osl";
        opt.textures = &cache, opt.texture_roots = {test::process_temp_dir("texture3d").string()};
    }
    TermId call(Fn fn, std::vector<TermId> args, SourceLoc at = {}) { return m.call(fn, Type::Color, args, at); }
};

}  // namespace

TEST_CASE("texture3d() reads a 2-D file as one slice, point-sampled, with wrap modes", "[eval][texture]") {
    const std::string path = write_ramp("ramp.exr", 8, 4);
    Setup s;
    TermId P = s.m.global(GlobalId::P);
    TermId black = s.call(Fn::Texture3d, {s.m.const_string(path), P});
    TermId clamp = s.call(Fn::Texture3d, {s.m.const_string(path), P, s.m.const_string("rwrap"), s.m.const_string("clamp"),
                                          s.m.const_string("interp"), s.m.const_string("closest")});
    // Texel centres at z inside the slice, and one outside it (z = 3).
    std::vector<float> x = {0.5f / 8, 3.5f / 8, 7.5f / 8, 3.5f / 8}, y = {0.5f / 4, 1.5f / 4, 3.5f / 4, 1.5f / 4},
                       z = {0.5f, 0.25f, 0.9f, 3.0f};
    Inputs in;
    in.n = x.size(), in.P[0] = x.data(), in.P[1] = y.data(), in.P[2] = z.data();
    auto out = test::run_roots(s.m, {black, clamp}, in, s.opt);
    const int tx[4] = {0, 3, 7, 3}, ty[4] = {0, 1, 3, 1};
    for (size_t i = 0; i < 3; ++i) {
        INFO("point " << i);
        // Closest: the texel itself at any z of the slice. Linear: interpolated in z
        // between the slice (its centre at z = 0.5) and the black beyond it.
        const float weight = 1.0f - std::fabs(z[i] - 0.5f);
        const float want[3] = {tx[i] / 8.0f, ty[i] / 8.0f, float((tx[i] * ty[i]) % 5) / 8.0f};
        for (int c = 0; c < 3; ++c) {
            CHECK(out[1][size_t(c)][i] == Approx(want[c]));
            CHECK(out[0][size_t(c)][i] == Approx(want[c] * weight));
        }
    }
    // Outside the slice: black by default, the slice itself with rwrap "clamp".
    CHECK(out[0][0][3] == 0.0f);
    CHECK(out[1][0][3] == Approx(3 / 8.0f));
    CHECK(s.cache.filtered_lanes() == 8);  // never the direct texel path
}

TEST_CASE("texture3d() reads an OpenVDB volume in its world space, closest and trilinear", "[eval][texture]") {
    // The fixture and how it is made: tests/eval/data/make_volume_fixture.cpp. Voxel
    // (i, j, k) is centred at world (i, j, k) / 8 and holds (i + 10 j + 100 k, k, 1 + i^2).
    const std::string dir = std::string(CL_TEST_DATA) + "/eval/data", path = dir + "/volume_ramp.vdb";
    Setup s;
    s.opt.texture_roots = {dir};
    TermId P = s.m.global(GlobalId::P), name = s.m.const_string(path), interp = s.m.const_string("interp");
    TermId linear = s.call(Fn::Texture3d, {name, P, interp, s.m.const_string("linear")});
    TermId closest = s.call(Fn::Texture3d, {name, P, interp, s.m.const_string("closest")});
    // Points inside the hull of the voxel centres, [0, 7/8]^3, from a fixed sequence,
    // plus the centres of three voxels.
    std::vector<float> x, y, z;
    uint32_t state = 12345;
    auto next = [&] { state = state * 1664525u + 1013904223u; return float(state >> 8) / float(1u << 24) * 0.875f; };
    for (int i = 0; i < 64; ++i) x.push_back(next()), y.push_back(next()), z.push_back(next());
    const int centres[3][3] = {{0, 0, 0}, {3, 5, 6}, {7, 2, 1}};
    for (const auto& c : centres) x.push_back(c[0] / 8.0f), y.push_back(c[1] / 8.0f), z.push_back(c[2] / 8.0f);
    Inputs in;
    in.n = x.size(), in.P[0] = x.data(), in.P[1] = y.data(), in.P[2] = z.data();
    auto out = test::run_roots(s.m, {linear, closest}, in, s.opt);
    for (size_t i = 0; i < in.n; ++i) {
        INFO("point " << i << " at " << x[i] << ", " << y[i] << ", " << z[i]);
        // Trilinear interpolation reproduces a linear field: in index space, 8 P.
        CHECK(out[0][0][i] == Approx(8 * (x[i] + 10 * y[i] + 100 * z[i])).margin(2e-3));
        CHECK(out[0][1][i] == Approx(8 * z[i]).margin(1e-4));
        // Closest returns the voxel whose centre is nearest: exact values.
        const float ci = std::floor(8 * x[i] + 0.5f), cj = std::floor(8 * y[i] + 0.5f), ck = std::floor(8 * z[i] + 0.5f);
        if (std::fabs(8 * x[i] - ci) > 0.49f || std::fabs(8 * y[i] - cj) > 0.49f || std::fabs(8 * z[i] - ck) > 0.49f)
            continue;  // too near a voxel boundary for "nearest" to be unambiguous in float
        CHECK(out[1][0][i] == ci + 10 * cj + 100 * ck);
        CHECK(out[1][1][i] == ck);
        CHECK(out[1][2][i] == 1 + ci * ci);
    }
    // The square is not linear: between centres trilinear lies above it (a chord).
    size_t above_square = 0;
    for (size_t i = 0; i < 64; ++i) above_square += out[0][2][i] > 1 + 64 * x[i] * x[i] + 1e-3f;
    CHECK(above_square > 32);
}

TEST_CASE("texture3d() errors name the call: missing file, no point", "[eval][texture]") {
    Setup s;
    SourceLoc at{1, 5, 12};
    TermId missing = s.call(Fn::Texture3d, {s.m.const_string("nowhere.vdb", at), s.m.global(GlobalId::P)}, at);
    std::vector<TermId> roots = {missing};
    REQUIRE_THROWS_WITH(Program::compile(s.m, roots, s.opt),
                        Catch::Contains("t.osl:5:12: error: cannot open texture 'nowhere.vdb'"));
    // With missingcolor the missing file is that colour (OSL's rule).
    TermId fallback = s.call(Fn::Texture3d, {s.m.const_string("nowhere.vdb", at), s.m.global(GlobalId::P),
                                             s.m.const_string("missingcolor"), s.m.const_triple(Type::Color, 1, 2, 3)},
                             at);
    Inputs in;
    in.n = 1;
    auto out = test::run_roots(s.m, {fallback}, in, s.opt);
    CHECK(out[0][1][0] == 2.0f);
    TermId no_point = s.call(Fn::Texture3d, {s.m.const_string("x.vdb"), s.m.global(GlobalId::u)}, at);
    roots = {no_point};
    REQUIRE_THROWS_WITH(Program::compile(s.m, roots, s.opt),
                        Catch::Contains("t.osl:5:12: error: texture3d() expects a file name and a point"));
}

TEST_CASE("blur and width may vary per point; other options must be constants", "[eval][texture]") {
    // Blur and width act on the MIP footprint: a tiled, MIP-mapped copy of a ramp.
    const std::string path = (test::process_temp_dir("texture3d") / "ramp.tx").string();
    OIIO::ImageBuf src(write_ramp("blur.exr", 16, 16));
    OIIO::ImageSpec config;
    REQUIRE(OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, src, path, config));
    Setup s;
    TermId u = s.m.global(GlobalId::u), v = s.m.global(GlobalId::v);
    TermId name = s.m.const_string(path), blur_name = s.m.const_string("blur");
    // The blur comes from P.x per point.
    TermId bx = s.m.component(s.m.global(GlobalId::P), 0);
    TermId varying = s.call(Fn::Texture, {name, u, v, blur_name, bx});
    const std::vector<float> blurs = {0.0f, 0.05f, 0.3f};
    std::vector<TermId> constant;
    for (float b : blurs)
        constant.push_back(s.call(Fn::Texture, {name, u, v, blur_name, s.m.const_float(b)}));
    const size_t n = 30;
    std::vector<float> us(n), vs(n), px(n);
    for (size_t i = 0; i < n; ++i)
        us[i] = 0.05f + 0.03f * float(i), vs[i] = 0.9f - 0.025f * float(i), px[i] = blurs[i % 3];
    Inputs in;
    in.n = n, in.u = us.data(), in.v = vs.data(), in.P[0] = px.data();
    std::vector<TermId> roots = {varying};
    roots.insert(roots.end(), constant.begin(), constant.end());
    auto out = test::run_roots(s.m, roots, in, s.opt);
    size_t blurred = 0;
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
            REQUIRE(out[0][size_t(c)][i] == out[1 + i % 3][size_t(c)][i]);  // the lane's own blur
            blurred += out[3][size_t(c)][i] != out[1][size_t(c)][i];
        }
    CHECK(blurred > n);  // the blur changes the values: the comparison above can fail

    // width scales the derivatives, per point too: 40 x 0.002 spans more than a texel.
    const std::vector<float> widths = {1.0f, 8.0f, 40.0f};
    for (size_t i = 0; i < n; ++i) px[i] = widths[i % 3];
    TermId d = s.m.const_float(0.002f), zero = s.m.const_float(0.0f), width_name = s.m.const_string("width");
    TermId wide = s.call(Fn::Texture, {name, u, v, d, zero, zero, d, width_name, bx});
    roots = {wide};
    for (float w : widths) roots.push_back(s.call(Fn::Texture, {name, u, v, d, zero, zero, d, width_name, s.m.const_float(w)}));
    out = test::run_roots(s.m, roots, in, s.opt);
    size_t widened = 0;
    for (size_t i = 0; i < n; ++i) {
        for (size_t c = 0; c < 3; ++c) REQUIRE(out[0][c][i] == out[1 + i % 3][c][i]);
        widened += out[3][2][i] != out[1][2][i];
    }
    CHECK(widened > n / 2);

    SourceLoc at{2, 3, 4};
    TermId fill = s.call(Fn::Texture, {name, u, v, s.m.const_string("fill"), s.m.call(Fn::Mul, Type::Float, {u, u}, at)});
    roots = {fill};
    REQUIRE_THROWS_WITH(Program::compile(s.m, roots, s.opt),
                        Catch::Contains("t.osl:3:4: error: texture option 'fill' needs a constant number (only blur "
                                        "and width may vary per point)"));
}
