// The direct OpenEXR decode into planes (exr_planes.h) gives the texels OIIO reads,
// bit for bit, and declines what it does not handle.
#include <catch2/catch.hpp>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "eval/exr_planes.h"
#include "eval/texture.h"
#include "eval_test_util.h"

using namespace cl;
using namespace cl::eval;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() { return test::process_temp_dir("exr_planes"); }

// w x h texels of nc channels with varied values, a few of them extreme.
std::vector<float> pattern(int w, int h, int nc) {
    std::vector<float> px(size_t(w) * h * nc);
    for (size_t i = 0; i < px.size(); ++i) px[i] = std::sin(0.37f * float(i)) * float(1 + i % 5) * 3.1f;
    px[1] = std::numeric_limits<float>::infinity();
    px[2] = 1e-6f;  // a half denormal
    px[3] = -0.0f;
    return px;
}

std::string write(const std::string& name, int w, int h, int nc, OIIO::TypeDesc type, const char* comp,
                  int origin_x = 0) {
    const std::vector<float> px = pattern(w, h, nc);
    const std::string path = (temp_dir() / name).string();
    auto out = OIIO::ImageOutput::create(path);
    OIIO::ImageSpec spec(w, h, nc, type);
    spec.x = origin_x;
    spec.attribute("compression", comp);
    REQUIRE(out->open(path, spec));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    out->close();
    return path;
}

// What OIIO reads, split into planes.
std::vector<float> oiio_planes(const std::string& path, int& w, int& h, int& nc, std::vector<std::string>& names) {
    auto in = OIIO::ImageInput::open(path);
    REQUIRE(in);
    const OIIO::ImageSpec& s = in->spec();
    w = s.width, h = s.height, nc = s.nchannels, names = s.channelnames;
    std::vector<float> px(size_t(w) * h * nc), planes(px.size());
    REQUIRE(in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, px.data()));
    const size_t npix = size_t(w) * h;
    for (size_t i = 0; i < npix; ++i)
        for (int c = 0; c < nc; ++c) planes[size_t(c) * npix + i] = px[i * size_t(nc) + size_t(c)];
    return planes;
}

bool same_bits(const std::vector<float>& a, const float* b) { return std::memcmp(a.data(), b, a.size() * 4) == 0; }

}  // namespace

TEST_CASE("EXR files decode into planes with OIIO's bits", "[eval][texture][exr]") {
    struct Case {
        const char* name;
        int w, h, nc;
        OIIO::TypeDesc type;
        const char* comp;
    };
    const Case cases[] = {{"half_rgba_zip.exr", 37, 19, 4, OIIO::TypeDesc::HALF, "zip"},
                          {"float_rgb_none.exr", 33, 40, 3, OIIO::TypeDesc::FLOAT, "none"},
                          {"half_grey_piz.exr", 16, 9, 1, OIIO::TypeDesc::HALF, "piz"}};
    for (const Case& c : cases) {
        INFO(c.name);
        const std::string path = write(c.name, c.w, c.h, c.nc, c.type, c.comp);
        int w, h, nc;
        std::vector<std::string> names;
        const std::vector<float> want = oiio_planes(path, w, h, nc, names);
        std::vector<float> got(want.size(), -1.0f);
        REQUIRE(read_exr_planes(path, names, w, h, got.data()));
        CHECK(same_bits(want, got.data()));
        // The resident planes of the texture cache are the same.
        TextureCache cache;
        const TextureCache::Planes pl = cache.level0(cache.open(path), nullptr);
        REQUIRE(pl.channels == nc);
        const size_t npix = size_t(w) * h;
        for (int ch = 0; ch < nc; ++ch)
            CHECK(std::memcmp(pl.plane[ch], want.data() + size_t(ch) * npix, npix * 4) == 0);
    }
}

TEST_CASE("MIP-mapped, tiled EXR files give level 0", "[eval][texture][exr]") {
    const std::string flat = write("flat_for_tx.exr", 64, 32, 3, OIIO::TypeDesc::HALF, "zip");
    const std::string tx = (temp_dir() / "tiled.exr").string();
    OIIO::ImageBuf src(flat);
    OIIO::ImageSpec config;
    config.tile_width = config.tile_height = 16;
    REQUIRE(OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, src, tx, config));
    int w, h, nc;
    std::vector<std::string> names;
    const std::vector<float> want = oiio_planes(tx, w, h, nc, names);
    std::vector<float> got(want.size());
    REQUIRE(read_exr_planes(tx, names, w, h, got.data()));
    CHECK(same_bits(want, got.data()));
}

TEST_CASE("what the EXR decode does not handle is left to OIIO", "[eval][texture][exr]") {
    const std::string ok = write("plain.exr", 8, 8, 3, OIIO::TypeDesc::HALF, "zip");
    std::vector<float> buf(8 * 8 * 4);
    CHECK_FALSE(read_exr_planes(ok, {"R", "G", "Q"}, 8, 8, buf.data()));  // no such channel
    CHECK_FALSE(read_exr_planes(ok, {"R", "G", "B"}, 8, 4, buf.data()));  // another size
    const std::string offset = write("offset.exr", 8, 8, 3, OIIO::TypeDesc::HALF, "zip", 3);
    CHECK_FALSE(read_exr_planes(offset, {"R", "G", "B"}, 8, 8, buf.data()));  // data window not at 0
    CHECK_FALSE(read_exr_planes((temp_dir() / "missing.exr").string(), {"R"}, 8, 8, buf.data()));
    const std::string png = (temp_dir() / "not_exr.png").string();
    {
        auto out = OIIO::ImageOutput::create(png);
        OIIO::ImageSpec spec(4, 4, 3, OIIO::TypeDesc::UINT8);
        std::vector<uint8_t> px(4 * 4 * 3, 100);
        REQUIRE(out->open(png, spec));
        REQUIRE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
        out->close();
    }
    CHECK_FALSE(read_exr_planes(png, {"R", "G", "B"}, 4, 4, buf.data()));
}
