#include "eval/texture.h"

#include <OpenImageIO/imageio.h>
#include <OpenImageIO/Imath.h>
#include <OpenImageIO/texture.h>

#include <atomic>
#include <bit>
#include <cmath>
#include <deque>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <unordered_map>

#include "eval/clones.h"
#include "eval/color.h"
#include "eval/evaluator.h"
#include "eval/exr_planes.h"
#include "eval/huge_pages.h"

namespace cl::eval {

namespace fs = std::filesystem;

bool wrap_from_name(const std::string& n, Wrap& w) {
    if (n == "default") w = Wrap::Default;
    else if (n == "black") w = Wrap::Black;
    else if (n == "clamp") w = Wrap::Clamp;
    else if (n == "periodic") w = Wrap::Periodic;
    else if (n == "mirror") w = Wrap::Mirror;
    else return false;
    return true;
}

bool interp_from_name(const std::string& n, Interp& i) {
    if (n == "closest") i = Interp::Closest;
    else if (n == "linear" || n == "bilinear") i = Interp::Linear;
    else if (n == "cubic" || n == "bicubic") i = Interp::Cubic;
    else if (n == "smartcubic" || n == "smartbicubic") i = Interp::SmartCubic;
    else return false;
    return true;
}

namespace {

bool inside(const fs::path& p, const fs::path& root) {
    auto [rit, pit] = std::mismatch(root.begin(), root.end(), p.begin(), p.end());
    (void)pit;
    return rit == root.end();
}

fs::path canonical_root(const std::string& r) {
    std::error_code ec;
    fs::path c = fs::weakly_canonical(fs::absolute(r.empty() ? "." : r), ec);
    if (ec) c = fs::absolute(r).lexically_normal();
    // Drop a trailing empty element ("dir/") so prefix comparison works.
    if (!c.empty() && c.filename().empty()) c = c.parent_path();
    return c;
}

OIIO::TextureOpt::Wrap to_oiio(Wrap w) {
    switch (w) {
        case Wrap::Default: return OIIO::TextureOpt::WrapDefault;
        case Wrap::Black: return OIIO::TextureOpt::WrapBlack;
        case Wrap::Clamp: return OIIO::TextureOpt::WrapClamp;
        case Wrap::Periodic: return OIIO::TextureOpt::WrapPeriodic;
        case Wrap::Mirror: return OIIO::TextureOpt::WrapMirror;
    }
    return OIIO::TextureOpt::WrapDefault;
}

OIIO::TextureOpt::InterpMode to_oiio(Interp i) {
    switch (i) {
        case Interp::Closest: return OIIO::TextureOpt::InterpClosest;
        case Interp::Linear: return OIIO::TextureOpt::InterpBilinear;
        case Interp::Cubic: return OIIO::TextureOpt::InterpBicubic;
        case Interp::SmartCubic: return OIIO::TextureOpt::InterpSmartBicubic;
    }
    return OIIO::TextureOpt::InterpBilinear;
}

OIIO::TextureOpt make_opt(const TextureOptions& o) {
    OIIO::TextureOpt t;
    t.swrap = to_oiio(o.swrap);
    t.twrap = to_oiio(o.twrap);
    t.interpmode = to_oiio(o.interp);
    t.sblur = o.sblur, t.tblur = o.tblur;
    t.swidth = o.swidth, t.twidth = o.twidth;
    t.rwrap = to_oiio(o.rwrap);
    t.rblur = o.rblur, t.rwidth = o.rwidth;
    t.fill = o.fill;
    t.firstchannel = o.firstchannel;
    t.missingcolor = o.has_missing ? o.missing : nullptr;
    return t;
}

// The per-point options of lane i over the call's constant ones.
void apply_lane(const LaneOptions& l, size_t i, OIIO::TextureOpt& t) {
    if (l.sblur) t.sblur = l.sblur[i];
    if (l.tblur) t.tblur = l.tblur[i];
    if (l.rblur) t.rblur = l.rblur[i];
    if (l.swidth) t.swidth = l.swidth[i];
    if (l.twidth) t.twidth = l.twidth[i];
    if (l.rwidth) t.rwidth = l.rwidth[i];
}

}  // namespace

bool resolve_texture_path(const std::string& name, const std::vector<std::string>& roots, std::string& path,
                          std::string& error) {
    std::vector<fs::path> rs;
    for (const std::string& r : roots) rs.push_back(canonical_root(r));
    if (rs.empty()) rs.push_back(canonical_root("."));
    fs::path n(name);
    std::error_code ec;
    fs::path first_inside;
    for (const fs::path& r : rs) {
        fs::path cand = n.is_absolute() ? n : r / n;
        fs::path c = fs::weakly_canonical(cand, ec);
        if (ec) c = cand.lexically_normal();
        if (!inside(c, r)) continue;
        if (first_inside.empty()) first_inside = c;
        if (fs::exists(c, ec)) {
            path = c.string();
            return true;
        }
    }
    if (!first_inside.empty()) {  // allowed but missing: the caller reports "cannot open"
        path = first_inside.string();
        return true;
    }
    std::string list;
    for (const fs::path& r : rs) list += (list.empty() ? "" : ", ") + r.string();
    error = "texture path '" + name + "' escapes the allowed texture roots (" + list + ")";
    return false;
}

struct TextureCache::Impl {
    struct Entry {
        TextureInfo info;
        OIIO::TextureSystem::TextureHandle* handle = nullptr;
        std::mutex mu;
        bool resident_tried = false;
        // Level-0 texels as stored, one plane per channel; allocated without zeroing
        // (the decode writes every texel), so that no pass over it precedes the decode.
        std::unique_ptr<float[]> raw;
        size_t raw_size = 0;
        std::map<const ColorTransform*, std::vector<float>> converted;  // planes converted by cc
        // level0_magnitudes of `raw`, once scanned.
        std::optional<std::array<float, 4>> magnitudes;
    };
    std::shared_ptr<const ColorConfig> color;
    OIIO::TextureSystem* ts = nullptr;
    mutable std::mutex mu;
    std::deque<Entry> entries;  // stable addresses
    std::unordered_map<std::string, int> by_path;
    std::atomic<size_t> direct{0}, filtered{0}, magnitude_scans{0};

    // The level-0 planes converted by cc, loaded on first use; null when the file
    // cannot be held (too large, or a window the direct path does not handle).
    const float* resident(Entry& e, const ColorTransform* cc) {
        std::lock_guard<std::mutex> lock(e.mu);
        const size_t npix = size_t(e.info.width) * size_t(e.info.height);
        const int nc = e.info.channels;
        if (!e.resident_tried) {
            e.resident_tried = true;
            constexpr size_t kMaxResidentTexels = size_t(1) << 26;  // 64 Mtexels: 768 MB of float RGB at most
            if (e.info.full_window && npix > 0 && npix <= kMaxResidentTexels) {
                // OpenEXR files decode straight into the planes (exr_planes.h). Other
                // scanline files are decoded a band of rows at a time and split into
                // planes while the band is in cache (no full-size interleaved copy);
                // tiled ones (MIP-mapped textures) are read whole.
                auto in = OIIO::ImageInput::open(e.info.path);
                const int w = e.info.width, h = e.info.height;
                std::unique_ptr<float[]> planes(new float[npix * size_t(nc)]);
                advise_huge_pages(planes.get(), npix * size_t(nc) * sizeof(float));
                const bool exr = in && std::string(in->format_name()) == "openexr" &&
                                 in->spec().channelnames.size() == size_t(nc) &&
                                 read_exr_planes(e.info.path, in->spec().channelnames, w, h, planes.get());
                const int band_rows = exr ? 0 : in && in->spec().tile_width == 0 ? 128 : h;
                std::vector<float> band(size_t(w) * size_t(band_rows) * size_t(nc));
                bool ok = in != nullptr;
                for (int y0 = 0; ok && !exr && y0 < h; y0 += band_rows) {
                    const int y1 = std::min(h, y0 + band_rows);
                    ok = band_rows == h ? in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, band.data())
                                        : in->read_scanlines(0, 0, y0, y1, 0, 0, nc, OIIO::TypeDesc::FLOAT, band.data());
                    const size_t m = size_t(y1 - y0) * size_t(w), first = size_t(y0) * size_t(w);
                    for (int c = 0; ok && c < nc; ++c) {
                        float* __restrict dst = planes.get() + size_t(c) * npix + first;
                        const float* __restrict src = band.data() + c;
                        for (size_t i = 0; i < m; ++i) dst[i] = src[i * size_t(nc)];
                    }
                }
                if (ok) e.raw = std::move(planes), e.raw_size = npix * size_t(nc);
                if (in) in->close();
            }
        }
        if (!e.raw) return nullptr;
        if (!cc || nc < 3) return e.raw.get();
        auto it = e.converted.find(cc);
        if (it == e.converted.end()) {
            // ColorTransform works on interleaved pixels: convert in chunks.
            std::vector<float> planes(e.raw_size);
            constexpr size_t kChunk = 4096;
            std::vector<float> tmp(kChunk * 3);
            for (size_t i0 = 0; i0 < npix; i0 += kChunk) {
                const size_t m = std::min(kChunk, npix - i0);
                for (size_t i = 0; i < m; ++i)
                    for (int c = 0; c < 3; ++c) tmp[i * 3 + c] = e.raw[size_t(c) * npix + i0 + i];
                cc->apply(tmp.data(), m, 3);
                for (size_t i = 0; i < m; ++i)
                    for (int c = 0; c < 3; ++c) planes[size_t(c) * npix + i0 + i] = tmp[i * 3 + c];
            }
            std::copy(e.raw.get() + 3 * npix, e.raw.get() + e.raw_size, planes.begin() + std::ptrdiff_t(3 * npix));
            it = e.converted.emplace(cc, std::move(planes)).first;
        }
        return it->second.data();
    }
};

TextureCache::TextureCache(std::shared_ptr<const ColorConfig> color) : impl_(std::make_unique<Impl>()) {
    impl_->color = color ? std::move(color) : ColorConfig::process();
    // A private TextureSystem per cache; the process() cache is the shared one.
    impl_->ts = OIIO::TextureSystem::create(false);
    impl_->ts->attribute("gray_to_rgb", 1);
    impl_->ts->attribute("max_memory_MB", 1024.0f);
}

TextureCache::~TextureCache() { OIIO::TextureSystem::destroy(impl_->ts); }

TextureCache& TextureCache::process() {
    static TextureCache cache;
    return cache;
}

OIIO::TextureSystem* TextureCache::system() const { return impl_->ts; }

int TextureCache::open(const std::string& path) {
    std::lock_guard<std::mutex> lock(impl_->mu);
    auto it = impl_->by_path.find(path);
    if (it != impl_->by_path.end()) return it->second;
    Impl::Entry& e = impl_->entries.emplace_back();
    e.info.path = path;
    std::error_code ec;
    if (fs::is_regular_file(path, ec)) {
        auto in = OIIO::ImageInput::open(path);
        if (in) {
            const OIIO::ImageSpec& spec = in->spec();
            e.info.found = true;
            e.info.width = spec.width, e.info.height = spec.height, e.info.channels = spec.nchannels;
            e.info.depth = std::max(1, spec.depth);
            e.info.full_window = spec.x == 0 && spec.y == 0 && spec.full_x == 0 && spec.full_y == 0 &&
                                 spec.full_width == spec.width && spec.full_height == spec.height && spec.depth == 1;
            e.info.colorspace = spec.get_string_attribute("oiio:ColorSpace");
            int levels = 1;
            while (in->seek_subimage(0, levels)) ++levels;
            e.info.levels = levels;
            in->close();
            e.handle = impl_->ts->get_texture_handle(OIIO::ustring(path));
        }
    }
    int id = static_cast<int>(impl_->entries.size() - 1);
    impl_->by_path.emplace(path, id);
    return id;
}

const TextureInfo& TextureCache::info(int id) const {
    std::lock_guard<std::mutex> lock(impl_->mu);
    return impl_->entries[size_t(id)].info;
}

std::shared_ptr<const ColorTransform> TextureCache::color_transform(int id, const TextureOptions& opt) const {
    const TextureInfo& i = info(id);
    std::string space = opt.colorspace.empty() ? i.colorspace : opt.colorspace;
    // Files that do not declare a space are scene-linear data (EXR's convention).
    return impl_->color->to_linear(space);
}

bool TextureCache::direct_allowed(const TextureOptions& o, bool has_derivs) {
    return !has_derivs && o.sblur == 0 && o.tblur == 0 && (o.interp == Interp::Linear || o.interp == Interp::Closest);
}

namespace {

// The lanes of texel_exact: nonzero unless s[i] * fw - 0.5 is x0 + i and t[i] is t[0]
// for every lane. Bitwise comparison: integer compares vectorise, float ones with
// their NaN rules do not; both sides are non-negative, so equal bits mean equal
// values. Built for AVX2 too (clones.h): this runs once per batch of every direct
// texture lookup. Not inlined: inside a larger function GCC gives up vectorising it.
CL_AVX2_CLONES_NOINLINE uint32_t texel_mismatch(const float* s, const float* t, int m, float fw, int x0) {
    const uint32_t t0 = std::bit_cast<uint32_t>(t[0]);
    uint32_t bad = 0;
    for (int i = 0; i < m; ++i)
        bad |= (std::bit_cast<uint32_t>(s[i] * fw - 0.5f) ^ std::bit_cast<uint32_t>(float(x0 + i))) |
               (std::bit_cast<uint32_t>(t[i]) ^ t0);
    return bad;
}

// The loop of the lookups that go to OIIO one point at a time (texture3d, environment):
// `lookup(i, nq, r)` fills r with nq <= 4 channels of point i; then the colour transform,
// and the channels written out.
template <class Lookup>
bool lookup_per_point(size_t n, int nch, const ColorTransform* cc, float* const* out, Lookup&& lookup) {
    float r[4] = {0, 0, 0, 0};
    const int nq = std::min(nch, 4);
    for (size_t i = 0; i < n; ++i) {
        if (!lookup(i, nq, r)) return false;
        if (cc && nq >= 3) cc->apply(r, 1, 4);
        for (int c = 0; c < nq; ++c) out[c][i] = r[c];
    }
    return true;
}

}  // namespace

// OIIO maps s to texel space as s * width - 0.5 (texturesys st_to_texel, in float)
// and weighs texels i and i + 1 by the fraction of that. When it is an integer for
// every lane, bilinear (and closest) filtering returns texel i itself.
bool TextureCache::texel_exact(const float* s, const float* t, size_t n, int w, int h, int& x0, int& y) {
    if (n == 0 || w <= 0 || h <= 0) return false;
    const float fw = float(w), fh = float(h);
    const float sx = s[0] * fw - 0.5f, ty = t[0] * fh - 0.5f;
    if (!(sx >= 0.0f && ty >= 0.0f && sx < fw && ty < fh)) return false;
    x0 = static_cast<int>(sx), y = static_cast<int>(ty);
    if (float(x0) != sx || float(y) != ty || size_t(x0) + n > size_t(w)) return false;
    // An int index: a size_t to float conversion does not vectorise (no SSE2 form).
    return texel_mismatch(s, t, static_cast<int>(n), fw, x0) == 0;
}

// OIIO reports a file's read error once, to the thread that met it first: another
// thread failing on the same broken file gets an empty message, so the path is always
// named here (the message would otherwise depend on the thread timing).
namespace {

// A missing file with a missingcolor (OSL's rule): that colour at every point. True,
// the lookup's success.
bool fill_missing(const TextureOptions& o, size_t n, int nch, float* const* out) {
    for (int c = 0; c < nch; ++c) std::fill(out[c], out[c] + n, o.missing[std::min(c, 3)]);
    return true;
}

}  // namespace

std::string TextureCache::lookup_error(const std::string& path, const char* what) const {
    std::string why = impl_->ts->geterror();
    while (!why.empty() && why.back() == '\n') why.pop_back();
    if (why.empty()) return std::string("cannot read ") + what + " \"" + path + "\"";
    if (why.find(path) == std::string::npos) why = std::string("cannot read ") + what + " \"" + path + "\": " + why;
    return why;
}

bool TextureCache::lookup(int id, const TextureOptions& o, const ColorTransform* cc, size_t n, const float* s,
                          const float* t, const float* const* derivs, int nch, float* const* out,
                          std::string& error, const LaneOptions* lane) {
    Impl::Entry& e = impl_->entries[size_t(id)];
    if (!e.info.found) return fill_missing(o, n, nch, out);
    OIIO::TextureOpt opt = make_opt(o);
    OIIO::TextureSystem::Perthread* thread = impl_->ts->get_perthread_info();
    float r[4] = {0, 0, 0, 0};
    const int nq = std::min(nch, 4);
    for (size_t i = 0; i < n; ++i) {
        if (lane) apply_lane(*lane, i, opt);
        float dsdx = 0, dtdx = 0, dsdy = 0, dtdy = 0;
        if (derivs) dsdx = derivs[0][i], dtdx = derivs[1][i], dsdy = derivs[2][i], dtdy = derivs[3][i];
        if (!impl_->ts->texture(e.handle, thread, opt, s[i], t[i], dsdx, dtdx, dsdy, dtdy, nq, r)) {
            error = lookup_error(e.info.path, "texture");
            return false;
        }
        if (cc && nq >= 3) cc->apply(r, 1, 4);
        for (int c = 0; c < nq; ++c) out[c][i] = r[c];
    }
    impl_->filtered += n;
    return true;
}

bool TextureCache::lookup3d(int id, const TextureOptions& o, const ColorTransform* cc, size_t n,
                            const float* const P[3], int nch, float* const* out, std::string& error,
                            const LaneOptions* lane) {
    Impl::Entry& e = impl_->entries[size_t(id)];
    if (!e.info.found) return fill_missing(o, n, nch, out);
    OIIO::TextureOpt opt = make_opt(o);
    OIIO::TextureSystem::Perthread* thread = impl_->ts->get_perthread_info();
    const Imath::V3f zero(0, 0, 0);
    const bool ok = lookup_per_point(n, nch, cc, out, [&](size_t i, int nq, float* r) {
        if (lane) apply_lane(*lane, i, opt);
        const Imath::V3f p(P[0][i], P[1][i], P[2][i]);
        return impl_->ts->texture3d(e.handle, thread, opt, p, zero, zero, zero, nq, r);
    });
    if (!ok) {
        error = lookup_error(e.info.path, "texture3d");
        return false;
    }
    impl_->filtered += n;
    return true;
}

bool TextureCache::environment(int id, const TextureOptions& o, const ColorTransform* cc, size_t n,
                               const float* const R[3], int nch, float* const* out, std::string& error) {
    Impl::Entry& e = impl_->entries[size_t(id)];
    if (!e.info.found) return fill_missing(o, n, nch, out);
    OIIO::TextureOpt opt = make_opt(o);
    OIIO::TextureSystem::Perthread* thread = impl_->ts->get_perthread_info();
    const Imath::V3f zero(0, 0, 0);
    const bool ok = lookup_per_point(n, nch, cc, out, [&](size_t i, int nq, float* r) {
        const Imath::V3f d(R[0][i], R[1][i], R[2][i]);
        return impl_->ts->environment(e.handle, thread, opt, d, zero, zero, nq, r);
    });
    if (!ok) {
        error = lookup_error(e.info.path, "environment");
        return false;
    }
    impl_->filtered += n;
    return true;
}

TextureCache::Planes TextureCache::level0(int id, const ColorTransform* cc) {
    Planes p;
    Impl::Entry& e = impl_->entries[size_t(id)];
    if (!e.info.found) return p;
    const float* base = impl_->resident(e, cc);
    if (!base) return p;
    const size_t npix = size_t(e.info.width) * size_t(e.info.height);
    p.width = e.info.width, p.height = e.info.height, p.channels = std::min(e.info.channels, 4);
    for (int c = 0; c < p.channels; ++c) p.plane[c] = base + size_t(c) * npix;
    return p;
}

namespace {

// max |x| over n floats; NaN if one is NaN (a comparison with NaN is false, so the
// running maximum would skip it: it is flagged apart).
float largest_magnitude(const float* p, size_t n) {
    float m = 0;
    bool nan = false;
    for (size_t i = 0; i < n; ++i) {
        const float a = std::fabs(p[i]);
        m = a > m ? a : m;
        nan |= a != a;
    }
    return nan ? std::numeric_limits<float>::quiet_NaN() : m;
}

}  // namespace

std::array<float, 4> TextureCache::level0_magnitudes(int id) {
    std::array<float, 4> out = {0, 0, 0, 0};
    const Planes p = level0(id, nullptr);
    if (p.channels == 0) return out;
    Impl::Entry& e = impl_->entries[size_t(id)];
    std::lock_guard<std::mutex> lock(e.mu);
    if (!e.magnitudes) {
        const size_t npix = size_t(p.width) * size_t(p.height);
        for (int c = 0; c < p.channels; ++c) out[size_t(c)] = largest_magnitude(p.plane[c], npix);
        e.magnitudes = out;
        ++impl_->magnitude_scans;
    }
    return *e.magnitudes;
}

size_t TextureCache::magnitude_scans() const { return impl_->magnitude_scans; }

void TextureCache::add_direct(size_t n) { impl_->direct += n; }

void TextureCache::invalidate_all() {
    std::lock_guard<std::mutex> lock(impl_->mu);
    impl_->ts->invalidate_all(true);
    impl_->entries.clear();
    impl_->by_path.clear();
}

size_t TextureCache::direct_lanes() const { return impl_->direct; }
size_t TextureCache::filtered_lanes() const { return impl_->filtered; }

}  // namespace cl::eval
