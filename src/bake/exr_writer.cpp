#include "bake/exr_writer.h"

#include <Imath/half.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <cfloat>
#include <cmath>

#include "core/atomic_file.h"

namespace cl::bake {

namespace {

constexpr float kHalfMax = 65504.0f;
constexpr float kHalfMinNormal = 6.103515625e-05f;  // 2^-14

const char* compression_name(Compression c) {
    switch (c) {
        case Compression::Zip: return "zip";
        case Compression::Piz: return "piz";
        case Compression::None: return "none";
    }
    return "zip";
}

bool is_marker(float x) { return x == FLT_MAX || x == -FLT_MAX; }

struct Stats {
    float max_abs = 0;
    size_t nonzero = 0, tiny = 0, markers = 0, over_half = 0;
};

// One parallel pass over the texels (bakes are large; this must not be serial).
Stats scan(const std::vector<float>& px) {
    return tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, px.size(), 1 << 16), Stats{},
        [&](const tbb::blocked_range<size_t>& r, Stats s) {
            for (size_t i = r.begin(); i < r.end(); ++i) {
                float x = px[i];
                if (is_marker(x)) {
                    ++s.markers;
                    continue;
                }
                float a = std::fabs(x);
                s.max_abs = std::max(s.max_abs, a);
                s.nonzero += a > 0;
                s.tiny += a > 0 && a < kHalfMinNormal;
                s.over_half += a > kHalfMax;
            }
            return s;
        },
        [](Stats a, const Stats& b) {
            a.max_abs = std::max(a.max_abs, b.max_abs);
            a.nonzero += b.nonzero, a.tiny += b.tiny, a.markers += b.markers, a.over_half += b.over_half;
            return a;
        });
}

bool decide(const Stats& st, std::string* reason) {
    if (st.max_abs > kHalfMax) {
        if (reason) *reason = fmt::format("float: values up to {:g} exceed half's 65504", st.max_abs);
        return true;
    }
    if (st.nonzero > 0 && double(st.tiny) > 0.01 * double(st.nonzero)) {
        if (reason)
            *reason = fmt::format("float: {:.1f}% of the values lie below half's smallest normal 2^-14 and would band",
                                  100.0 * double(st.tiny) / double(st.nonzero));
        return true;
    }
    if (reason) *reason = fmt::format("half: values within +-{:g}", st.max_abs);
    return false;
}

}  // namespace

bool needs_float(const BakedImage& img, std::string* reason) { return decide(scan(img.px), reason); }

ExrWriteReport write_exr(const std::string& path, BakedImage& img, const ExrWriteOptions& opt) {
    ExrWriteReport rep;
    std::string why;
    const Stats st = scan(img.px);
    bool want_float = decide(st, &why);
    switch (opt.format) {
        case PixelFormat::Auto: rep.is_float = want_float, rep.reason = why; break;
        case PixelFormat::Float: rep.is_float = true, rep.reason = "float (requested)"; break;
        case PixelFormat::Half:
            rep.is_float = false;
            rep.reason = want_float ? "half (requested; " + why + ": clamped)" : "half (requested)";
            break;
    }
    rep.infinite = st.markers;
    rep.clamped = rep.is_float ? 0 : st.over_half;
    const int nc = img.channels;
    OIIO::ImageSpec spec(img.width, img.height, nc, rep.is_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF);
    if (nc == 1) spec.channelnames = {"Y"};
    else if (nc == 3) spec.channelnames = {"R", "G", "B"};
    spec.attribute("compression", compression_name(opt.compression));
    for (const auto& [k, v] : opt.metadata) spec.attribute(k, v);

    // Replacement of markers and the half conversion in one parallel pass: the
    // encoder then only compresses.
    std::vector<Imath::half> halves;
    const void* data = img.px.data();
    OIIO::TypeDesc data_type = OIIO::TypeDesc::FLOAT;
    if (!rep.is_float) halves.resize(img.px.size());
    const bool to_half = !rep.is_float;
    const bool fix = st.markers > 0 || (to_half && st.over_half > 0);
    if (fix || to_half) {
        const float fmax = rep.is_float ? FLT_MAX : kHalfMax;
        tbb::parallel_for(tbb::blocked_range<size_t>(0, img.px.size(), 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
            for (size_t i = r.begin(); i < r.end(); ++i) {
                float x = img.px[i];
                if (fix) {
                    if (is_marker(x)) x = x > 0 ? fmax : -fmax;
                    else if (to_half) x = std::clamp(x, -kHalfMax, kHalfMax);
                    img.px[i] = x;
                }
                if (to_half) halves[i] = Imath::half(x);
            }
        });
    }
    if (to_half) {
        data = halves.data();
        data_type = OIIO::TypeDesc::HALF;
    }

    std::string err = write_atomic_with(path, [&](const std::string& tmp) -> std::string {
        if (opt.mipmap) {
            OIIO::ImageBuf buf(spec, const_cast<void*>(data));
            OIIO::ImageSpec config;
            config.tile_width = config.tile_height = 64;
            config.set_format(spec.format);
            config.attribute("compression", compression_name(opt.compression));
            for (const auto& [k, v] : opt.metadata) config.attribute(k, v);
            if (!OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, buf, tmp, config)) {
                std::string e = OIIO::geterror();
                return e.empty() ? "make_texture failed" : e;
            }
            return "";
        }
        auto out = OIIO::ImageOutput::create(tmp);
        if (!out) return OIIO::geterror();
        if (!out->open(tmp, spec)) return out->geterror();
        if (!out->write_image(data_type, data)) return out->geterror();
        if (!out->close()) return out->geterror();
        return "";
    });
    if (!err.empty()) throw BakeError(path + ": error: cannot write the texture: " + err, true);
    return rep;
}

}  // namespace cl::bake
