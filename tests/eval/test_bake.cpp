// Baking: round trips against the evaluator, the extremes of issue 4, meshes,
// UDIMs, determinism and the file format decisions.
#include <catch2/catch.hpp>

#include <OpenImageIO/imageio.h>

#include <cfloat>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "../test_image_files.h"
#include "bake/baker.h"
#include "bake/exr_writer.h"
#include "eval/partial_eval.h"
#include "eval/texture.h"
#include "eval_test_util.h"

using namespace cl;
using namespace cl::bake;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) { return test::fresh_temp_dir("bake", name); }

struct Image {
    int w = 0, h = 0, c = 0;
    OIIO::TypeDesc format;
    std::vector<float> px;
    OIIO::ImageSpec spec;
    float at(int x, int y, int ch) const { return px[(size_t(y) * w + x) * c + ch]; }
};

Image read(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    Image im;
    im.spec = in->spec();
    im.w = im.spec.width, im.h = im.spec.height, im.c = im.spec.nchannels, im.format = im.spec.format;
    im.px.resize(size_t(im.w) * im.h * im.c);
    REQUIRE(in->read_image(0, 0, 0, im.c, OIIO::TypeDesc::FLOAT, im.px.data()));
    return im;
}

BakeOptions options(const fs::path& dir, int res) {
    BakeOptions o;
    o.out_dir = dir.string();
    o.material_name = "mat";
    o.resolution = res;
    o.progress = false;
    o.compile.texture_roots = {dir.string(), dir.parent_path().string()};
    return o;
}

// An analytic colour: (0.5 + 0.5 sin(6u), v^2, u v).
TermId analytic(Material& m) {
    TermId u = m.global(GlobalId::u), v = m.global(GlobalId::v);
    TermId r = m.apply(Fn::Add, {m.const_float(0.5f), m.apply(Fn::Mul, {m.const_float(0.5f),
                                                                          m.apply(Fn::Sin, {m.apply(Fn::Mul, {m.const_float(6.0f), u})})})});
    return m.call(Fn::MakeTriple, Type::Color, {r, m.apply(Fn::Mul, {v, v}), m.apply(Fn::Mul, {u, v})});
}

std::string write_obj(const fs::path& path, const std::string& text) {
    std::ofstream(path) << text;
    return path.string();
}

}  // namespace

TEST_CASE("a baked analytic graph reads back as the evaluator's values within half precision", "[bake]") {
    fs::path dir = fresh_dir("roundtrip");
    Material m;
    TermId c = analytic(m);
    BakeResult r = bake::bake(m, {{c, "basecolor"}}, options(dir, 64));
    REQUIRE(r.summary.textures.size() == 1);
    const BakedTexture& bt = r.summary.textures[0];
    CHECK(bt.path == (dir / "mat_basecolor.exr").string());
    CHECK_FALSE(bt.is_float);
    Image im = read(bt.path);
    CHECK(im.w == 64);
    CHECK(im.format == OIIO::TypeDesc::HALF);
    // The evaluator at the texel centres.
    std::vector<float> us, vs;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) us.push_back(eval::texel_center(x, 64)), vs.push_back(eval::texel_center(y, 64));
    eval::Inputs in;
    in.n = us.size(), in.u = us.data(), in.v = vs.data();
    auto want = test::run_roots(m, {c}, in);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            for (int ch = 0; ch < 3; ++ch) {
                float w = want[0][ch][size_t(y) * 64 + x];
                REQUIRE(im.at(x, y, ch) == Approx(w).margin(1e-3 * std::max(1.0f, std::fabs(w))));
            }
    // The substituted material, evaluated at random UVs, matches the original.
    TermId baked = eval::substitute(m, c, r.substitution_map());
    REQUIRE(m.term(baked).op == Op::Call);
    REQUIRE(m.term(baked).fn() == Fn::Texture);
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> d(0.02f, 0.98f);
    std::vector<float> ru(500), rv(500);
    for (size_t i = 0; i < 500; ++i) ru[i] = d(rng), rv[i] = d(rng);
    eval::Inputs rin;
    rin.n = 500, rin.u = ru.data(), rin.v = rv.data();
    eval::TextureCache cache;
    eval::CompileOptions co;
    co.textures = &cache;
    co.texture_roots = {dir.string()};
    auto a = test::run_roots(m, {c}, rin), b = test::run_roots(m, {baked}, rin, co);
    for (size_t i = 0; i < 500; ++i)
        for (int ch = 0; ch < 3; ++ch) REQUIRE(b[0][ch][i] == Approx(a[0][ch][i]).margin(0.006));
    // Metadata.
    CHECK(im.spec.get_string_attribute("closure_lod:target") == "basecolor");
    CHECK(im.spec.get_string_attribute("closure_lod:colorspace") == "lin_rec709");
    CHECK(im.spec.get_string_attribute("closure_lod:expression").find("sin(") != std::string::npos);
    CHECK(im.spec.get_string_attribute("compression") == "zip");
}

TEST_CASE("a 1x1 bake works", "[bake]") {
    fs::path dir = fresh_dir("one");
    Material m;
    BakeResult r = bake::bake(m, {{analytic(m), "c"}}, options(dir, 1));
    Image im = read(r.summary.textures.at(0).path);
    CHECK(im.w == 1);
    CHECK(im.h == 1);
    CHECK(im.at(0, 0, 0) == Approx(0.5f + 0.5f * std::sin(3.0f)).margin(1e-3));
    CHECK(im.at(0, 0, 1) == Approx(0.25f).margin(1e-3));
}

TEST_CASE("a resolution over the cap is refused and writes nothing", "[bake]") {
    fs::path dir = fresh_dir("cap");
    Material m;
    BakeOptions o = options(dir, 16384);
    REQUIRE_THROWS_WITH(bake::bake(m, {{analytic(m), "c"}}, o), Catch::Contains("exceeds the cap of 8192"));
    o.resolution = 0;
    o.screen_size = 5000;  // -> 8192 fits
    o.max_resolution = 4096;
    REQUIRE_THROWS_WITH(bake::bake(m, {{analytic(m), "c"}}, o), Catch::Contains("8192") && Catch::Contains("cap of 4096"));
    CHECK(fs::is_empty(dir));
}

TEST_CASE("resolution follows texel density and screen size as powers of two", "[bake]") {
    BakeOptions o;
    std::string why;
    o.screen_size = 300;
    CHECK(choose_resolution(o, 0, 0, &why) == 512);
    CHECK(choose_resolution(o, 4.0, 0.25, &why) == 1024);  // charts cover a quarter of the square
    o.screen_size = 0;
    o.texel_density = 100;  // 100 texels per unit, a 2 x 2 quad on the whole UV square
    CHECK(choose_resolution(o, 4.0, 1.0, &why) == 256);
    CHECK(why.find("texel density") != std::string::npos);
    REQUIRE_THROWS_WITH(choose_resolution(o, 0, 0), Catch::Contains("needs a mesh"));
    o.texel_density = 0;
    CHECK(choose_resolution(o, 0, 0, &why) == 1024);
}

TEST_CASE("NaN and Inf are never written: counted, replaced and reported", "[bake]") {
    fs::path dir = fresh_dir("nan");
    Material m;
    TermId u = m.global(GlobalId::u), v = m.global(GlobalId::v);
    // exp(200 u) overflows for u > 0.44; exp(200u) - exp(200v) is NaN where both do.
    TermId eu = m.apply(Fn::Exp, {m.apply(Fn::Mul, {m.const_float(200.0f), u})});
    TermId ev = m.apply(Fn::Exp, {m.apply(Fn::Mul, {m.const_float(200.0f), v})});
    TermId nan = m.apply(Fn::Sub, {eu, ev});
    // Inf where u > 0.5, else u: the finite values fit half, so the file stays half.
    TermId inf = m.call(Fn::Select, Type::Float, {m.apply(Fn::Gt, {u, m.const_float(0.5f)}), eu, u});
    BakeResult r = bake::bake(m, {{nan, "n"}, {inf, "e"}}, options(dir, 16));
    REQUIRE(r.summary.textures.size() == 2);
    const BakedTexture& tn = r.summary.textures[0];
    const BakedTexture& te = r.summary.textures[1];
    CHECK(tn.nonfinite > 0);
    CHECK(te.nonfinite == 16 * 8);  // the right half of every row
    CHECK(r.summary.nonfinite == tn.nonfinite + te.nonfinite);
    CHECK(r.summary.report().find("NaN/Inf samples replaced") != std::string::npos);
    Image e = read(te.path);
    CHECK(e.format == OIIO::TypeDesc::HALF);
    for (float x : e.px) REQUIRE(std::isfinite(x));
    CHECK(e.at(15, 0, 0) == 65504.0f);  // Inf -> the largest half
    CHECK(e.at(2, 0, 0) == Approx(2.5f / 16).margin(1e-3));
    Image n = read(tn.path);
    for (float x : n.px) REQUIRE(std::isfinite(x));
    CHECK(n.at(15, 15, 0) == 0.0f);  // NaN -> 0
}

TEST_CASE("values beyond half's range switch the texture to float, or clamp when half is forced", "[bake]") {
    fs::path dir = fresh_dir("range");
    Material m;
    TermId big = m.apply(Fn::Mul, {m.global(GlobalId::u), m.const_float(1e6f)});
    BakeResult r = bake::bake(m, {{big, "big"}}, options(dir, 8));
    CHECK(r.summary.textures[0].is_float);
    CHECK(r.summary.textures[0].format_reason.find("exceed half") != std::string::npos);
    Image im = read(r.summary.textures[0].path);
    CHECK(im.format == OIIO::TypeDesc::FLOAT);
    CHECK(im.at(7, 0, 0) == Approx(1e6f * 15.0f / 16.0f));
    BakeOptions o = options(dir, 8);
    o.format = PixelFormat::Half;
    o.material_name = "forced";
    BakeResult h = bake::bake(m, {{big, "big"}}, o);
    CHECK_FALSE(h.summary.textures[0].is_float);
    CHECK(h.summary.textures[0].clamped > 0);
    CHECK(read(h.summary.textures[0].path).at(7, 0, 0) == 65504.0f);
    // Tiny values band in half: float.
    BakedImage tiny;
    tiny.width = 4, tiny.height = 1, tiny.channels = 1, tiny.px = {1e-6f, 2e-6f, 3e-6f, 0.5f};
    std::string why;
    CHECK(needs_float(tiny, &why));
    CHECK(why.find("smallest normal") != std::string::npos);
}

TEST_CASE("constants stay constants; constant input textures fold", "[bake]") {
    fs::path dir = fresh_dir("const");
    {  // a constant 0.25 grey EXR
        std::vector<float> px(16 * 16 * 3, 0.25f);
        cl::test::write_float_image((dir / "grey.exr").string(), 16, 16, 3, px.data());
    }
    Material m;
    TermId u = m.global(GlobalId::u), v = m.global(GlobalId::v);
    TermId grey = m.call(Fn::Texture, Type::Color, {m.const_string("grey.exr"), u, v});
    TermId scaled = m.apply(Fn::Mul, {grey, m.const_float(2.0f)});  // folds to 0.5 once the texture folds
    TermId tinted = m.apply(Fn::Mul, {grey, u});                     // stays uv-varying
    BakeResult r = bake::bake(m, {{scaled, "flat"}, {tinted, "ramp"}, {m.const_float(0.3f), "k"}}, options(dir, 8));
    REQUIRE(r.summary.constants.size() == 2);
    CHECK(r.summary.constants[0].name == "flat");
    CHECK(r.summary.constants[0].value[0] == Approx(0.5f));
    CHECK(r.summary.constants[1].value[0] == Approx(0.3f));
    REQUIRE(r.summary.textures.size() == 1);
    CHECK(r.summary.textures[0].name == "ramp");
    CHECK(r.summary.folded_textures.size() == 1);
    CHECK_FALSE(fs::exists(dir / "mat_flat.exr"));
    auto map = r.substitution_map();
    CHECK(m.is_const(map.at(scaled)));
    // The ramp no longer reads grey.exr: its expression is u * 0.25.
    Image im = read(r.summary.textures[0].path);
    CHECK(im.at(3, 0, 0) == Approx(0.25f * 3.5f / 8.0f).margin(1e-4));
    CHECK(im.spec.get_string_attribute("closure_lod:expression").find("texture") == std::string::npos);
}

TEST_CASE("missing textures and root escapes fail the bake with the location and write nothing", "[bake]") {
    fs::path dir = fresh_dir("missing");
    Material m;
    m.source_path = "brick.osl";
    SourceLoc at{1, 21, 7};
    TermId u = m.global(GlobalId::u), v = m.global(GlobalId::v);
    TermId good = analytic(m);
    TermId missing = m.call(Fn::Texture, Type::Color, {m.const_string("nope.exr", at), u, v}, at);
    REQUIRE_THROWS_WITH(bake::bake(m, {{good, "a"}, {missing, "b"}}, options(dir, 8)),
                        Catch::Contains("brick.osl:21:7: error: cannot open texture 'nope.exr'"));
    TermId escape = m.call(Fn::Texture, Type::Color, {m.const_string("../../../etc/passwd", at), u, v}, at);
    BakeOptions o = options(dir, 8);
    o.compile.texture_roots = {dir.string()};
    REQUIRE_THROWS_WITH(bake::bake(m, {{good, "a"}, {escape, "b"}}, o),
                        Catch::Contains("brick.osl:21:7: error:") && Catch::Contains("escapes the allowed texture roots"));
    CHECK(fs::is_empty(dir));
}

TEST_CASE("a failed write leaves no partial file", "[bake]") {
    fs::path dir = fresh_dir("failwrite");
    fs::create_directories(dir / "mat_c.exr" / "blocker");  // the target name is a non-empty folder
    Material m;
    REQUIRE_THROWS_WITH(bake::bake(m, {{analytic(m), "c"}}, options(dir, 8)), Catch::Contains("cannot write the texture"));
    size_t files = 0;
    for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
    CHECK(files == 0);  // no temporary left behind
}

TEST_CASE("position-dependent targets need a mesh or the planar approximation", "[bake]") {
    fs::path dir = fresh_dir("position");
    Material m;
    m.source_path = "p.osl";
    SourceLoc at{1, 5, 2};
    TermId px = m.call(Fn::Comp, Type::Float, {m.global(GlobalId::P), m.const_int(0)}, at);
    REQUIRE_THROWS_WITH(bake::bake(m, {{px, "px"}}, options(dir, 8)),
                        Catch::Contains("p.osl:5:2: error: bake target 'px' depends on the position"));
    BakeOptions o = options(dir, 8);
    o.planar = true;
    BakeResult r = bake::bake(m, {{px, "px"}}, o);
    Image im = read(r.summary.textures[0].path);
    CHECK(im.at(5, 2, 0) == Approx(5.5f / 8.0f).margin(1e-3));  // P.x = u
}

TEST_CASE("mesh bakes rasterise P and N in UV space and dilate the charts", "[bake]") {
    fs::path dir = fresh_dir("mesh");
    // A 2 x 2 quad in the plane z = 1 whose UVs cover [0.25, 0.75]^2.
    std::string obj = write_obj(dir / "quad.obj",
                                "v -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
                                "vt 0.25 0.25\nvt 0.75 0.25\nvt 0.75 0.75\nvt 0.25 0.75\n"
                                "vn 0 0 1\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n");
    Material m;
    TermId P = m.global(GlobalId::P), N = m.global(GlobalId::N);
    TermId px = m.component(P, 0);
    TermId nz = m.component(N, 2);
    BakeOptions o = options(dir, 16);
    o.mesh_path = obj;
    o.padding = 2;
    BakeResult r = bake::bake(m, {{px, "px"}, {nz, "nz"}}, o);
    CHECK(r.summary.texels == 64);  // 8 x 8 texel centres inside the chart
    Image im = read(r.summary.textures[0].path);
    // Texel 6 has u = 6.5/16: inside, P.x = (u - 0.5) * 4.
    CHECK(im.at(6, 8, 0) == Approx((6.5f / 16 - 0.5f) * 4).margin(1e-3));
    CHECK(im.at(3, 8, 0) == Approx(im.at(4, 8, 0)).margin(1e-3));  // one ring of padding copies the edge
    CHECK(im.at(0, 8, 0) == 0.0f);  // beyond the padding: untouched
    // N.z is 1 on every covered texel: its bake comes out constant and folds.
    REQUIRE(r.summary.textures.size() == 1);
    REQUIRE(r.summary.constants.size() == 1);
    CHECK(r.summary.constants[0].name == "nz");
    CHECK(r.summary.constants[0].baked);
    CHECK(r.summary.constants[0].value[0] == 1.0f);
    // Texel density: the quad has area 4 on a UV area 0.25, so 10/unit needs 40 -> 64.
    o.resolution = 0;
    o.texel_density = 10;
    o.material_name = "dens";
    CHECK(bake::bake(m, {{px, "px"}}, o).summary.resolution == 64);
}

TEST_CASE("UDIM tiles the mesh uses are baked as separate files", "[bake]") {
    fs::path dir = fresh_dir("udim");
    std::string obj = write_obj(dir / "two.obj",
                                "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 2 0 0\nv 3 0 0\nv 3 1 0\n"
                                "vt 0.1 0.1\nvt 0.9 0.1\nvt 0.9 0.9\nvt 1.1 0.1\nvt 1.9 0.1\nvt 1.9 0.9\n"
                                "f 1/1 2/2 3/3\nf 4/4 5/5 6/6\n");
    Material m;
    BakeOptions o = options(dir, 8);
    o.mesh_path = obj;
    BakeResult r = bake::bake(m, {{m.global(GlobalId::u), "u"}}, o);
    const BakedTexture& t = r.summary.textures.at(0);
    CHECK(t.udims == std::vector<int>{1001, 1002});
    CHECK(t.path == (dir / "mat_u.<UDIM>.exr").string());
    REQUIRE(t.files.size() == 2);
    Image b = read(t.files[1]);
    CHECK(b.at(6, 1, 0) == Approx(1.0f + 6.5f / 8.0f).margin(2e-3));  // u includes the tile offset
}

TEST_CASE("bakes are identical for any thread count, with stratified supersampling", "[bake]") {
    fs::path dir = fresh_dir("determinism");
    Material m;
    TermId n = m.call(Fn::Noise, Type::Float, {m.const_string("perlin"), m.global(GlobalId::u),
                                               m.apply(Fn::Mul, {m.global(GlobalId::v), m.const_float(7.0f)})});
    TermId f = m.apply(Fn::Mul, {n, m.const_float(3.0f)});
    BakeOptions o = options(dir, 32);
    o.spp = 4;
    o.threads = 1;
    o.material_name = "one";
    BakeResult a = bake::bake(m, {{f, "n"}}, o);
    o.threads = 2;
    o.material_name = "two";
    BakeResult b = bake::bake(m, {{f, "n"}}, o);
    Image ia = read(a.summary.textures[0].path), ib = read(b.summary.textures[0].path);
    CHECK(ia.px == ib.px);
    // Supersampling averages: the 4-sample texel differs from the centre sample.
    o.spp = 1;
    o.material_name = "centre";
    Image ic = read(bake::bake(m, {{f, "n"}}, o).summary.textures[0].path);
    CHECK(ic.px != ia.px);
}

TEST_CASE("compression and mip-mapped output", "[bake]") {
    fs::path dir = fresh_dir("formats");
    Material m;
    TermId c = analytic(m);
    for (auto [comp, name] : {std::pair{Compression::Piz, "piz"}, std::pair{Compression::None, "none"}}) {
        BakeOptions o = options(dir, 32);
        o.compression = comp;
        o.material_name = name;
        Image im = read(bake::bake(m, {{c, "c"}}, o).summary.textures[0].path);
        CHECK(im.spec.get_string_attribute("compression") == name);
    }
    BakeOptions o = options(dir, 64);
    o.mipmap = true;
    o.material_name = "mip";
    std::string p = bake::bake(m, {{c, "c"}}, o).summary.textures[0].path;
    auto in = OIIO::ImageInput::open(p);
    REQUIRE(in);
    CHECK(in->spec().tile_width == 64);
    int levels = 1;
    while (in->seek_subimage(0, levels)) ++levels;
    CHECK(levels == 7);
}
