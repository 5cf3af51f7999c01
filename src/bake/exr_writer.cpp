#include "bake/exr_writer.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <stdexcept>

#include "bake/half_rows.h"
#include "core/atomic_file.h"

namespace cl::bake {

namespace {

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

// One parallel pass over the texels (bakes are large; this must not be serial).
ValueStats scan(const std::vector<float>& px) {
    return tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, px.size(), 1 << 16), ValueStats{},
        [&](const tbb::blocked_range<size_t>& r, ValueStats s) {
            s.add(px.data() + r.begin(), r.size());
            return s;
        },
        [](ValueStats a, const ValueStats& b) {
            a.merge(b);
            return a;
        });
}

}  // namespace

void ValueStats::add(const float* x, size_t n) {
    // Counts as selects (no branches), and the maximum over eight independent lanes
    // (max does not depend on the order), so that the loop vectorises. Chunks keep the
    // 32-bit lane counters from overflowing.
    constexpr size_t kLanes = 8, kChunk = size_t(1) << 24;
    float mx = max_abs;
    size_t nz = 0, tn = 0, mk = 0, ov = 0;
    for (size_t c0 = 0; c0 < n; c0 += kChunk) {
        const size_t c1 = std::min(n, c0 + kChunk);
        float lmx[kLanes];
        uint32_t lnz[kLanes] = {}, ltn[kLanes] = {}, lmk[kLanes] = {}, lov[kLanes] = {};
        for (size_t j = 0; j < kLanes; ++j) lmx[j] = mx;
        size_t i = c0;
        for (; i + kLanes <= c1; i += kLanes)
            for (size_t j = 0; j < kLanes; ++j) {
                const float v = x[i + j];
                const bool m = is_marker(v);
                const float a = std::fabs(v);
                const float cand = m ? 0.0f : a;
                lmx[j] = lmx[j] < cand ? cand : lmx[j];
                lnz[j] += !m && a > 0;
                ltn[j] += !m && a > 0 && a < kHalfMinNormal;
                lov[j] += !m && a > kHalfMax;
                lmk[j] += m;
            }
        for (; i < c1; ++i) {
            const float v = x[i];
            const bool m = is_marker(v);
            const float a = std::fabs(v);
            mx = std::max(mx, m ? 0.0f : a);
            nz += !m && a > 0;
            tn += !m && a > 0 && a < kHalfMinNormal;
            ov += !m && a > kHalfMax;
            mk += m;
        }
        for (size_t j = 0; j < kLanes; ++j) {
            mx = std::max(mx, lmx[j]);
            nz += lnz[j], tn += ltn[j], mk += lmk[j], ov += lov[j];
        }
    }
    max_abs = mx, nonzero += nz, tiny += tn, markers += mk, over_half += ov;
}

void ValueStats::merge(const ValueStats& o) {
    max_abs = std::max(max_abs, o.max_abs);
    nonzero += o.nonzero, tiny += o.tiny, markers += o.markers, over_half += o.over_half;
}

bool decide_float(const ValueStats& st, std::string* reason) {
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

namespace {
}  // namespace

bool needs_float(const BakedImage& img, std::string* reason) {
    return decide_float(img.half ? img.half_stats : scan(img.px), reason);
}

ExrWriteReport write_exr(const std::string& path, BakedImage& img, const ExrWriteOptions& opt) {
    ExrWriteReport rep;
    std::string why;
    const ValueStats st = img.half ? img.half_stats : scan(img.px);
    bool want_float = decide_float(st, &why);
    switch (opt.format) {
        case PixelFormat::Auto: rep.is_float = want_float, rep.reason = why; break;
        case PixelFormat::Float: rep.is_float = true, rep.reason = "float (requested)"; break;
        case PixelFormat::Half:
            rep.is_float = false;
            rep.reason = want_float ? "half (requested; " + why + ": clamped)" : "half (requested)";
            break;
    }
    if (img.half && rep.is_float) throw std::logic_error("write_exr: a half image whose values need float");
    rep.infinite = st.markers;
    rep.clamped = rep.is_float ? 0 : st.over_half;
    const int nc = img.channels;
    OIIO::ImageSpec spec(img.width, img.height, nc, rep.is_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF);
    if (nc == 1) spec.channelnames = {"Y"};
    else if (nc == 3) spec.channelnames = {"R", "G", "B"};
    spec.attribute("compression", compression_name(opt.compression));
    for (const auto& [k, v] : opt.metadata) spec.attribute(k, v);

    // Markers need no replacement in float (they are the largest finite value
    // already); the half conversion clamps them and out-of-range values to +-65504
    // (half_rows.h), in one parallel pass, so that the encoder only compresses.
    const void* data = img.px.data();
    OIIO::TypeDesc data_type = OIIO::TypeDesc::FLOAT;
    std::unique_ptr<uint16_t[]> halves;
    if (img.half) {
        data = img.half.get();
        data_type = OIIO::TypeDesc::HALF;
    } else if (!rep.is_float) {
        halves.reset(new uint16_t[img.px.size()]);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, img.px.size(), 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
            const float* src = img.px.data() + r.begin();
            planes_to_half(&src, 1, r.size(), halves.get() + r.begin());
        });
        data = halves.get();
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
