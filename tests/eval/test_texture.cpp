// texture(): generated EXR/PNG files, wrap modes, filtering, MIP-maps, colour
// conversion, the texel-exact direct path, missing files and root escapes.
#include <catch2/catch.hpp>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>

#include "../test_image_files.h"
#include "eval/color.h"
#include "eval/texture.h"
#include "eval_test_util.h"

using namespace cl;
using namespace cl::eval;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() { return test::process_temp_dir("texture"); }

// An 8 x 4 float RGB EXR: texel (x, y) = (x, y, x + 10 y).
std::string write_grid_exr(const std::string& name) {
    const int w = 8, h = 4;
    std::vector<float> px(w * h * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = &px[(y * w + x) * 3];
            p[0] = float(x), p[1] = float(y), p[2] = float(x + 10 * y);
        }
    std::string path = (temp_dir() / name).string();
    cl::test::write_float_image(path, w, h, 3, px.data());
    return path;
}

struct Lookup {
    Material m;
    TextureCache cache;
    CompileOptions opt;
    Lookup() { opt.textures = &cache, opt.texture_roots = {temp_dir().string()}; }
    // texture(file, u, v, options...) as a colour.
    TermId tex(const std::string& file, std::vector<std::pair<std::string, TermId>> options = {}, SourceLoc at = {}) {
        std::vector<TermId> args = {m.const_string(file), m.global(GlobalId::u), m.global(GlobalId::v)};
        for (auto& [k, v] : options) args.push_back(m.const_string(k)), args.push_back(v);
        return m.call(Fn::Texture, Type::Color, args, at);
    }
    test::Outputs run(TermId root, const std::vector<float>& s, const std::vector<float>& t) {
        Inputs in;
        in.n = s.size(), in.u = s.data(), in.v = t.data();
        return test::run_roots(m, {root}, in, opt);
    }
};

}  // namespace

TEST_CASE("texel centres return the texels exactly, through the direct path", "[eval][texture]") {
    write_grid_exr("grid.exr");
    Lookup L;
    TermId t = L.tex("grid.exr");
    std::vector<float> s, tt;
    for (int x = 0; x < 8; ++x) s.push_back(texel_center(x, 8)), tt.push_back(texel_center(2, 4));
    auto out = L.run(t, s, tt);
    for (int x = 0; x < 8; ++x) {
        CHECK(out[0][0][x] == float(x));
        CHECK(out[0][1][x] == 2.0f);
        CHECK(out[0][2][x] == float(x + 20));
    }
    CHECK(L.cache.direct_lanes() == 8);
    CHECK(L.cache.filtered_lanes() == 0);
    // The same points through OIIO (explicit zero derivatives disable the direct path).
    TermId z = L.m.const_float(0.0f);
    TermId slow = L.m.call(Fn::Texture, Type::Color,
                           {L.m.const_string("grid.exr"), L.m.global(GlobalId::u), L.m.global(GlobalId::v), z, z, z, z});
    auto ref = L.run(slow, s, tt);
    CHECK(L.cache.filtered_lanes() == 8);
    for (int c = 0; c < 3; ++c)
        for (int x = 0; x < 8; ++x) CHECK(ref[0][c][x] == out[0][c][x]);
}

TEST_CASE("bilinear filtering and closest interpolation", "[eval][texture]") {
    write_grid_exr("grid.exr");
    Lookup L;
    // Halfway between texel columns 2 and 3, on row 1: bilinear gives 2.5.
    std::vector<float> s = {3.0f / 8.0f}, t = {texel_center(1, 4)};
    auto lin = L.run(L.tex("grid.exr"), s, t);
    CHECK(lin[0][0][0] == Approx(2.5f));
    CHECK(lin[0][1][0] == Approx(1.0f));
    auto closest = L.run(L.tex("grid.exr", {{"interp", L.m.const_string("closest")}}), {3.2f / 8.0f}, t);
    CHECK(closest[0][0][0] == 3.0f);
}

TEST_CASE("wrap modes", "[eval][texture]") {
    write_grid_exr("grid.exr");
    Lookup L;
    auto wrap = [&](const char* mode) { return L.tex("grid.exr", {{"wrap", L.m.const_string(mode)}, {"interp", L.m.const_string("closest")}}); };
    const float row = texel_center(0, 4);
    // s = 1 + centre of column 1 (periodic: column 1; clamp: column 7; black: 0; mirror: column 6)
    std::vector<float> s = {1.0f + texel_center(1, 8)}, t = {row};
    CHECK(L.run(wrap("periodic"), s, t)[0][0][0] == 1.0f);
    CHECK(L.run(wrap("clamp"), s, t)[0][0][0] == 7.0f);
    CHECK(L.run(wrap("black"), s, t)[0][0][0] == 0.0f);
    CHECK(L.run(wrap("black"), s, t)[0][2][0] == 0.0f);
    CHECK(L.run(wrap("mirror"), s, t)[0][0][0] == 6.0f);
    // swrap / twrap independently: t = -centre of row 0 clamps to row 0, or mirrors to row 0.
    TermId st = L.tex("grid.exr", {{"swrap", L.m.const_string("periodic")},
                                   {"twrap", L.m.const_string("clamp")},
                                   {"interp", L.m.const_string("closest")}});
    auto o = L.run(st, {-1.0f + texel_center(5, 8)}, {1.7f});
    CHECK(o[0][0][0] == 5.0f);
    CHECK(o[0][1][0] == 3.0f);
}

TEST_CASE("MIP-mapped textures filter with derivatives and blur", "[eval][texture]") {
    // A 64 x 64 checkerboard of 0 and 1, made into a tiled MIP-mapped texture.
    OIIO::ImageBuf src(OIIO::ImageSpec(64, 64, 1, OIIO::TypeDesc::FLOAT));
    const float black[1] = {0.0f}, white[1] = {1.0f};
    OIIO::ImageBufAlgo::checker(src, 1, 1, 1, black, white);
    std::string path = (temp_dir() / "checker.tx").string();
    OIIO::ImageSpec config;
    REQUIRE(OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, src, path, config));
    Lookup L;
    REQUIRE(L.cache.info(L.cache.open(path)).levels == 7);
    // A footprint of the whole texture averages to 0.5.
    TermId d = L.m.const_float(1.0f), z = L.m.const_float(0.0f);
    TermId wide = L.m.call(Fn::Texture, Type::Float,
                           {L.m.const_string("checker.tx"), L.m.global(GlobalId::u), L.m.global(GlobalId::v), d, z, z, d});
    auto o = L.run(wide, {0.5f}, {0.5f});
    CHECK(o[0][0][0] == Approx(0.5f).margin(0.02));
    // Point samples at texel centres are 0 or 1; blur pulls them towards 0.5.
    TermId sharp = L.m.call(Fn::Texture, Type::Float, {L.m.const_string("checker.tx"), L.m.global(GlobalId::u), L.m.global(GlobalId::v)});
    TermId blurred = L.m.call(Fn::Texture, Type::Float, {L.m.const_string("checker.tx"), L.m.global(GlobalId::u),
                                                         L.m.global(GlobalId::v), L.m.const_string("blur"), L.m.const_float(0.2f)});
    std::vector<float> s = {texel_center(10, 64)}, t = {texel_center(20, 64)};
    float a = L.run(sharp, s, t)[0][0][0], b = L.run(blurred, s, t)[0][0][0];
    CHECK((a == 0.0f || a == 1.0f));
    CHECK(std::fabs(b - 0.5f) < 0.25f);
}

TEST_CASE("an sRGB 8-bit texture is converted to scene-linear", "[eval][texture][color]") {
    std::string path = (temp_dir() / "srgb.png").string();
    {
        auto out = OIIO::ImageOutput::create(path);
        OIIO::ImageSpec spec(2, 1, 3, OIIO::TypeDesc::UINT8);
        REQUIRE(out->open(path, spec));
        const uint8_t px[6] = {128, 255, 0, 10, 10, 10};
        REQUIRE(out->write_image(OIIO::TypeDesc::UINT8, px));
        out->close();
    }
    Lookup L;
    const TextureInfo& info = L.cache.info(L.cache.open(path));
    CHECK(info.colorspace == "sRGB");
    auto o = L.run(L.tex("srgb.png"), {texel_center(0, 2), texel_center(1, 2)}, {0.5f, 0.5f});
    auto lin = [](float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); };
    CHECK(o[0][0][0] == Approx(lin(128.0f / 255.0f)).margin(2e-4));
    CHECK(o[0][1][0] == Approx(1.0f).margin(1e-5));
    CHECK(o[0][2][0] == Approx(0.0f).margin(1e-6));
    CHECK(o[0][0][1] == Approx(lin(10.0f / 255.0f)).margin(1e-5));
    // "colorspace" "raw" keeps the encoded values.
    auto raw = L.run(L.tex("srgb.png", {{"colorspace", L.m.const_string("raw")}}), {texel_center(0, 2)}, {0.5f});
    CHECK(raw[0][0][0] == Approx(128.0f / 255.0f).margin(1e-5));
}

TEST_CASE("the colour config can come from a file", "[eval][color]") {
    std::string path = (temp_dir() / "bad.ocio").string();
    { FILE* f = std::fopen(path.c_str(), "w"); std::fputs("not a config", f); std::fclose(f); }
    REQUIRE_THROWS_WITH(ColorConfig::load(path), Catch::Contains("bad.ocio"));
    auto builtin = ColorConfig::load();
    CHECK(builtin->linear_name() == "lin_rec709");
    CHECK(builtin->to_linear("Linear") == nullptr);
    CHECK(builtin->to_linear("sRGB") != nullptr);
    REQUIRE_THROWS_WITH(builtin->to_linear("ACEScg-nope"), Catch::Contains("ACEScg-nope"));
}

TEST_CASE("a missing texture is an error with the shader location, unless missingcolor", "[eval][texture]") {
    Lookup L;
    L.m.source_path = "mat.osl";
    SourceLoc at{1, 12, 5};
    TermId t = L.m.call(Fn::Texture, Type::Color,
                        {L.m.const_string("nope.exr", at), L.m.global(GlobalId::u), L.m.global(GlobalId::v)}, at);
    std::vector<TermId> roots = {t};
    REQUIRE_THROWS_WITH(Program::compile(L.m, roots, L.opt),
                        Catch::Contains("mat.osl:12:5: error: cannot open texture 'nope.exr'"));
    TermId mc = L.tex("nope.exr", {{"missingcolor", L.m.const_color(0.25f, 0.5f, 0.75f)}});
    auto o = L.run(mc, {0.3f}, {0.3f});
    CHECK(o[0][0][0] == 0.25f);
    CHECK(o[0][1][0] == 0.5f);
    CHECK(o[0][2][0] == 0.75f);
}

TEST_CASE("texture paths cannot escape the texture roots", "[eval][texture]") {
    write_grid_exr("grid.exr");
    fs::create_directories(temp_dir() / "root");
    Lookup L;
    L.opt.texture_roots = {(temp_dir() / "root").string()};
    L.m.source_path = "mat.osl";
    SourceLoc at{1, 3, 14};
    for (std::string name : std::vector<std::string>{"../grid.exr", (temp_dir() / "grid.exr").string(), "sub/../../grid.exr"}) {
        TermId t = L.m.call(Fn::Texture, Type::Color,
                            {L.m.const_string(name, at), L.m.global(GlobalId::u), L.m.global(GlobalId::v)}, at);
        std::vector<TermId> roots = {t};
        INFO(name);
        REQUIRE_THROWS_WITH(Program::compile(L.m, roots, L.opt),
                            Catch::Contains("mat.osl:3:14: error:") && Catch::Contains("escapes the allowed texture roots"));
    }
    std::string path, err;
    CHECK(resolve_texture_path("a/../b.exr", {temp_dir().string()}, path, err));
    CHECK(path == (fs::weakly_canonical(temp_dir()) / "b.exr").string());
}

TEST_CASE("unknown texture options are errors", "[eval][texture]") {
    write_grid_exr("grid.exr");
    Lookup L;
    SourceLoc at{1, 2, 3};
    L.m.source_path = "o.osl";
    std::vector<TermId> args = {L.m.const_string("grid.exr"), L.m.global(GlobalId::u), L.m.global(GlobalId::v),
                                L.m.const_string("wrapp", at), L.m.const_string("clamp")};
    std::vector<TermId> roots = {L.m.call(Fn::Texture, Type::Color, args)};
    REQUIRE_THROWS_WITH(Program::compile(L.m, roots, L.opt), Catch::Contains("o.osl:2:3: error: unknown texture option 'wrapp'"));
}
