#include "eval/texture.h"

#include <OpenImageIO/imageio.h>
#include <OpenImageIO/Imath.h>
#include <OpenImageIO/texture.h>

#include <atomic>
#include <bit>
#include <cmath>
#include <deque>
#include <filesystem>
#include <map>
#include <mutex>
#include <unordered_map>

#include "eval/color.h"
#include "eval/evaluator.h"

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
    t.fill = o.fill;
    t.firstchannel = o.firstchannel;
    t.missingcolor = o.has_missing ? o.missing : nullptr;
    return t;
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
        std::vector<float> level0;  // raw level-0 texels, interleaved
        std::map<const ColorTransform*, std::vector<float>> converted;
        std::vector<float> centres_x, centres_y;  // texel_center of every column and row
    };
    std::shared_ptr<const ColorConfig> color;
    OIIO::TextureSystem* ts = nullptr;
    mutable std::mutex mu;
    std::deque<Entry> entries;  // stable addresses
    std::unordered_map<std::string, int> by_path;
    std::atomic<size_t> direct{0}, filtered{0};

    // The level-0 texels converted by cc, loaded on first use; null when the file
    // cannot be held (too large, or a window the direct path does not handle).
    const float* resident(Entry& e, const ColorTransform* cc) {
        std::lock_guard<std::mutex> lock(e.mu);
        if (!e.resident_tried) {
            e.resident_tried = true;
            const size_t npix = size_t(e.info.width) * size_t(e.info.height);
            constexpr size_t kMaxResidentTexels = size_t(1) << 26;  // 64 Mtexels: 768 MB of float RGB at most
            if (e.info.full_window && npix > 0 && npix <= kMaxResidentTexels) {
                auto in = OIIO::ImageInput::open(e.info.path);
                if (in) {
                    std::vector<float> buf(npix * size_t(e.info.channels));
                    if (in->read_image(0, 0, 0, e.info.channels, OIIO::TypeDesc::FLOAT, buf.data())) e.level0.swap(buf);
                    in->close();
                }
            }
        }
        if (e.level0.empty()) return nullptr;
        if (!cc) return e.level0.data();
        auto it = e.converted.find(cc);
        if (it == e.converted.end()) {
            std::vector<float> c = e.level0;
            if (e.info.channels >= 3) cc->apply(c.data(), size_t(e.info.width) * e.info.height, e.info.channels);
            it = e.converted.emplace(cc, std::move(c)).first;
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
            e.info.full_window = spec.x == 0 && spec.y == 0 && spec.full_x == 0 && spec.full_y == 0 &&
                                 spec.full_width == spec.width && spec.full_height == spec.height && spec.depth == 1;
            e.info.colorspace = spec.get_string_attribute("oiio:ColorSpace");
            int levels = 1;
            while (in->seek_subimage(0, levels)) ++levels;
            e.info.levels = levels;
            in->close();
            e.handle = impl_->ts->get_texture_handle(OIIO::ustring(path));
            for (int x = 0; x < spec.width; ++x) e.centres_x.push_back(texel_center(x, spec.width));
            for (int y = 0; y < spec.height; ++y) e.centres_y.push_back(texel_center(y, spec.height));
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

namespace {

// x0 such that s[i] is the centre of texel x0 + i of a width-w row for every i, and
// y such that t[i] is the centre of row y; false otherwise. cx and cy hold the
// centres (texel_center) of the w columns and h rows.
// Not inlined: inside lookup() GCC gives up vectorising the comparison loop.
[[gnu::noinline]] bool texel_exact(const float* s, const float* t, size_t n, const std::vector<float>& cx,
                 const std::vector<float>& cy, int& x0, int& y) {
    const int w = static_cast<int>(cx.size()), h = static_cast<int>(cy.size());
    if (n == 0 || !(s[0] >= 0.0f && s[0] < 1.0f && t[0] >= 0.0f && t[0] < 1.0f)) return false;
    x0 = static_cast<int>(s[0] * float(w));
    y = static_cast<int>(t[0] * float(h));
    // Tolerate the rounding of s * w: test the neighbours of the guess.
    auto fix = [](int& i, int size, const std::vector<float>& c, float want) {
        for (int d : {0, -1, 1})
            if (i + d >= 0 && i + d < size && c[size_t(i + d)] == want) {
                i += d;
                return true;
            }
        return false;
    };
    if (!fix(x0, w, cx, s[0]) || !fix(y, h, cy, t[0])) return false;
    if (size_t(x0) + n > size_t(w)) return false;
    // Bitwise comparison (the centres are positive, so bits equal iff values equal):
    // integer compares vectorise, float ones with their NaN rules do not.
    const uint32_t t0 = std::bit_cast<uint32_t>(t[0]);
    const float* c = cx.data() + x0;
    uint32_t bad = 0;
    for (size_t i = 0; i < n; ++i)
        bad |= (std::bit_cast<uint32_t>(s[i]) ^ std::bit_cast<uint32_t>(c[i])) | (std::bit_cast<uint32_t>(t[i]) ^ t0);
    return bad == 0;
}

}  // namespace

bool TextureCache::lookup(int id, const TextureOptions& o, const ColorTransform* cc, size_t n, const float* s,
                          const float* t, const float* const* derivs, int nch, float* const* out,
                          std::string& error) {
    Impl::Entry& e = impl_->entries[size_t(id)];
    if (!e.info.found) {
        for (int c = 0; c < nch; ++c)
            for (size_t i = 0; i < n; ++i) out[c][i] = o.missing[std::min(c, 3)];
        return true;
    }
    // Direct path: texel centres of level 0, no blur; bilinear there is the texel.
    int x0 = 0, y = 0;
    if (!derivs && o.sblur == 0 && o.tblur == 0 && o.interp != Interp::Cubic && o.interp != Interp::SmartCubic &&
        texel_exact(s, t, n, e.centres_x, e.centres_y, x0, y)) {
        if (const float* px = impl_->resident(e, cc)) {
            const int fc = e.info.channels;
            const float* row = px + (size_t(y) * size_t(e.info.width) + size_t(x0)) * size_t(fc);
            if (fc == 3 && nch == 3 && o.firstchannel == 0) {
                // The common RGB case in one pass.
                float* __restrict r = out[0];
                float* __restrict g = out[1];
                float* __restrict b = out[2];
                for (size_t i = 0; i < n; ++i) r[i] = row[3 * i], g[i] = row[3 * i + 1], b[i] = row[3 * i + 2];
            } else {
                for (int c = 0; c < nch; ++c) {
                    int src = o.firstchannel + c;
                    if (fc == 1 && o.firstchannel == 0 && nch == 3) src = 0;  // gray_to_rgb, as OIIO
                    float* dst = out[c];
                    if (src < fc) {
                        for (size_t i = 0; i < n; ++i) dst[i] = row[i * size_t(fc) + size_t(src)];
                    } else {
                        for (size_t i = 0; i < n; ++i) dst[i] = o.fill;
                    }
                }
            }
            impl_->direct += n;
            return true;
        }
    }
    OIIO::TextureOpt opt = make_opt(o);
    OIIO::TextureSystem::Perthread* thread = impl_->ts->get_perthread_info();
    float r[4] = {0, 0, 0, 0};
    const int nq = std::min(nch, 4);
    for (size_t i = 0; i < n; ++i) {
        float dsdx = 0, dtdx = 0, dsdy = 0, dtdy = 0;
        if (derivs) dsdx = derivs[0][i], dtdx = derivs[1][i], dsdy = derivs[2][i], dtdy = derivs[3][i];
        if (!impl_->ts->texture(e.handle, thread, opt, s[i], t[i], dsdx, dtdx, dsdy, dtdy, nq, r)) {
            error = impl_->ts->geterror();
            if (error.empty()) error = "texture lookup failed";
            return false;
        }
        if (cc && nq >= 3) cc->apply(r, 1, 4);
        for (int c = 0; c < nq; ++c) out[c][i] = r[c];
    }
    impl_->filtered += n;
    return true;
}

bool TextureCache::environment(int id, const TextureOptions& o, const ColorTransform* cc, size_t n,
                               const float* const R[3], int nch, float* const* out, std::string& error) {
    Impl::Entry& e = impl_->entries[size_t(id)];
    if (!e.info.found) {
        for (int c = 0; c < nch; ++c)
            for (size_t i = 0; i < n; ++i) out[c][i] = o.missing[std::min(c, 3)];
        return true;
    }
    OIIO::TextureOpt opt = make_opt(o);
    OIIO::TextureSystem::Perthread* thread = impl_->ts->get_perthread_info();
    float r[4] = {0, 0, 0, 0};
    const int nq = std::min(nch, 4);
    const Imath::V3f zero(0, 0, 0);
    for (size_t i = 0; i < n; ++i) {
        Imath::V3f d(R[0][i], R[1][i], R[2][i]);
        if (!impl_->ts->environment(e.handle, thread, opt, d, zero, zero, nq, r)) {
            error = impl_->ts->geterror();
            if (error.empty()) error = "environment lookup failed";
            return false;
        }
        if (cc && nq >= 3) cc->apply(r, 1, 4);
        for (int c = 0; c < nq; ++c) out[c][i] = r[c];
    }
    impl_->filtered += n;
    return true;
}

const float* TextureCache::level0(int id, const ColorTransform* cc) {
    Impl::Entry& e = impl_->entries[size_t(id)];
    if (!e.info.found) return nullptr;
    return impl_->resident(e, cc);
}

void TextureCache::invalidate_all() {
    std::lock_guard<std::mutex> lock(impl_->mu);
    impl_->ts->invalidate_all(true);
    impl_->entries.clear();
    impl_->by_path.clear();
}

size_t TextureCache::direct_lanes() const { return impl_->direct; }
size_t TextureCache::filtered_lanes() const { return impl_->filtered; }

}  // namespace cl::eval
