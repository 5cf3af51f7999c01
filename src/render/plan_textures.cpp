#include "render/plan_textures.h"

#include <cfloat>
#include <algorithm>
#include <array>
#include <cmath>

#include <OpenImageIO/texture.h>

#include "eval/program.h"
#include "render/bilerp4.h"

namespace cl::render {
namespace {

using eval::Wrap;

// The wrap mode OIIO applies for `w`; Default is the file's "wrapmodes" (black when
// the file names none), as OIIO's TextureSystem resolves it. False: not handled here.
bool wrap_mode(Wrap w, bool t_axis, const eval::TextureCache& cache, const std::string& path, int& mode) {
    using OT = OIIO::TextureOpt;
    int code = OT::WrapBlack;
    switch (w) {
        case Wrap::Black: code = OT::WrapBlack; break;
        case Wrap::Clamp: code = OT::WrapClamp; break;
        case Wrap::Periodic: code = OT::WrapPeriodic; break;
        case Wrap::Mirror: return false;
        case Wrap::Default: {
            const char* modes = nullptr;
            if (cache.system()->get_texture_info(OIIO::ustring(path), 0, OIIO::ustring("wrapmodes"),
                                                 OIIO::TypeString, &modes) &&
                modes) {
                OT::Wrap s = OT::WrapDefault, t = OT::WrapDefault;
                OT::parse_wrapmodes(modes, s, t);
                code = t_axis ? t : s;
                if (code == OT::WrapDefault) code = OT::WrapBlack;
            }
            break;
        }
    }
    mode = code;
    return code == OT::WrapBlack || code == OT::WrapClamp || code == OT::WrapPeriodic;
}

// |x| <= bound, false for NaN.
inline bool within(float x, float bound) { return std::fabs(x) <= bound; }

}  // namespace

std::optional<PlanTextures> PlanTextures::recognise(const eval::Program& program) {
    const eval::Program::Impl& p = *program.impl();
    const uint32_t in_u = p.input_base() + eval::kInU, in_v = p.input_base() + eval::kInV;
    PlanTextures pt;
    pt.bounded_ = true;  // until a result channel's texels (or fill) exceed kBound
    for (const eval::Instr& ins : p.code) {
        if (ins.op == uint16_t(eval::Opc::Store)) {
            // The stored register must be a lookup's result.
            bool found = false;
            for (uint32_t l = 0; l < pt.lookups_.size() && !found; ++l)
                for (int c = 0; c < pt.lookups_[l].channels && !found; ++c)
                    if (pt.lookups_[l].dest[c] == ins.s[0]) {
                        pt.stores_.push_back(Store{ins.aux, 3 * l + uint32_t(c)});
                        found = true;
                    }
            if (!found) return std::nullopt;
            continue;
        }
        if (ins.op != uint16_t(eval::Opc::Texture) || ins.s[0] != in_u || ins.s[1] != in_v) return std::nullopt;
        const eval::TextureOpDesc& td = p.texture_ops[ins.aux];
        const eval::TextureOptions& o = td.opt;
        if (td.has_derivs || td.color || o.interp != eval::Interp::Linear || o.sblur != 0 || o.tblur != 0)
            return std::nullopt;
        const eval::TextureInfo& info = td.cache->info(td.id);
        if (!info.found || info.channels > 4) return std::nullopt;
        Lookup lk;
        int s_mode, t_mode;
        if (!wrap_mode(o.swrap, false, *td.cache, info.path, s_mode) ||
            !wrap_mode(o.twrap, true, *td.cache, info.path, t_mode))
            return std::nullopt;
        auto to_mode = [](int code) {
            return code == OIIO::TextureOpt::WrapPeriodic ? WrapMode::Periodic
                   : code == OIIO::TextureOpt::WrapClamp  ? WrapMode::Clamp
                                                          : WrapMode::Black;
        };
        lk.swrap = to_mode(s_mode);
        lk.twrap = to_mode(t_mode);
        lk.planes = td.cache->level0(td.id, nullptr);
        if (lk.planes.channels == 0) return std::nullopt;
        // The file's texel magnitudes, scanned once per file by the cache (many plans
        // may share one texture).
        const std::array<float, 4> magnitude = td.cache->level0_magnitudes(td.id);
        lk.channels = td.channels;
        lk.fill = o.fill;
        // Channel selection as the evaluator's direct path: a grey file is replicated
        // (OIIO's gray_to_rgb), channels past the file's end get the fill value.
        for (int c = 0; c < td.channels; ++c) {
            int src = o.firstchannel + c;
            if (lk.planes.channels == 1 && o.firstchannel == 0) src = 0;
            const bool from_file = src < lk.planes.channels;
            lk.chan[c] = from_file ? lk.planes.plane[src] : nullptr;
            lk.dest[c] = ins.d[c];
            pt.bounded_ = pt.bounded_ && within(from_file ? magnitude[size_t(src)] : lk.fill, kBound);
        }
        pt.lookups_.push_back(lk);
    }
    if (pt.lookups_.empty()) return std::nullopt;
    const Lookup& first = pt.lookups_[0];
    pt.direct_ = pt.bounded_ && pt.lookups_.size() == 1 && pt.stores_.size() == size_t(first.channels);
    for (size_t k = 0; k < pt.stores_.size() && pt.direct_; ++k)
        pt.direct_ = pt.stores_[k].out == k && pt.stores_[k].src == k;
    pt.direct_rgb_ = pt.direct_ && first.channels == 3 && first.chan[0] && first.chan[1] && first.chan[2];
    return pt;
}

namespace {

// The evaluator's contract for a stored value: NaN -> 0, +-Inf -> +-FLT_MAX.
inline float scrub(float r) {
    if (std::isnan(r)) return 0.0f;
    if (std::isinf(r)) return r > 0 ? FLT_MAX : -FLT_MAX;
    return r;
}

// What a store writes: scrubbed, unless the lookups are bounded (PlanTextures::bounded_).
inline float stored(float r, bool bounded) { return bounded ? r : scrub(r); }

// Far outside [0, 1] the texel index leaves int range: the evaluator handles those.
inline bool in_range(float u, float v) { return std::fabs(u) < 1e6f && std::fabs(v) < 1e6f; }

}  // namespace

// Inlined into both runs: the batched one keeps the lookup's fields in registers.
template <bool kRgb>
[[gnu::always_inline]] inline bool PlanTextures::lookup(const Lookup& lk, float u, float v, float* res) {
    const int w = lk.planes.width, h = lk.planes.height;
    // README 1.3 / OIIO st_to_texel: x = s W - 0.5, in float.
    const float x = u * float(w) - 0.5f, y = v * float(h) - 0.5f;
    // Beyond 2^23 texels the index leaves exact float (and soon int) range: the
    // evaluator handles those. Below, floor by truncation is exact; without SSE4.1's
    // roundss, std::floor is a libm call.
    if (!(std::fabs(x) < 0x1p23f && std::fabs(y) < 0x1p23f)) return false;
    int x0 = int(x), y0 = int(y);
    x0 -= x < float(x0) ? 1 : 0;
    y0 -= y < float(y0) ? 1 : 0;
    const float fx = x - float(x0), fy = y - float(y0);
    // Texel weights; a black-wrapped texel outside the image weighs 0.
    const float wx[2] = {1.0f - fx, fx}, wy[2] = {1.0f - fy, fy};
    // OIIO's bilerp: (1 - fy) ((1 - fx) t00 + fx t01) + fy ((1 - fx) t10 + fx t11).
    auto bilerp = [&](float t00, float t01, float t10, float t11) {
        return wy[0] * (wx[0] * t00 + wx[1] * t01) + wy[1] * (wx[0] * t10 + wx[1] * t11);
    };
    // All four texels inside the image (most lookups): no wrap mode applies, so no
    // per-texel wrapping, inside flags or selects; the same texels and arithmetic.
    // (unsigned: one compare tests both 0 <= x0 and x0 + 1 < w.)
    if (unsigned(x0) < unsigned(w - 1) && unsigned(y0) < unsigned(h - 1)) {
        const size_t row = size_t(y0) * size_t(w) + size_t(x0);
        auto texel_bilerp = [&](const float* plane) {
            const float* t = plane + row;
            return bilerp(t[0], t[1], t[w], t[w + 1]);
        };
        if constexpr (kRgb) {
            for (int c = 0; c < 3; ++c) res[c] = texel_bilerp(lk.chan[c]);
        } else {
            for (int c = 0; c < lk.channels; ++c) res[c] = lk.chan[c] ? texel_bilerp(lk.chan[c]) : lk.fill;
        }
        return true;
    }
    int ix[2] = {x0, x0 + 1}, iy[2] = {y0, y0 + 1};
    bool in_x[2] = {true, true}, in_y[2] = {true, true};
    auto wrap = [](int i, int n, WrapMode m, bool& inside) {
        if (i >= 0 && i < n) return i;
        if (m == WrapMode::Periodic) return ((i % n) + n) % n;
        if (m == WrapMode::Clamp) return i < 0 ? 0 : n - 1;
        inside = false;
        return 0;
    };
    for (int k = 0; k < 2; ++k) {
        ix[k] = wrap(ix[k], w, lk.swrap, in_x[k]);
        iy[k] = wrap(iy[k], h, lk.twrap, in_y[k]);
    }
    // The four texels' offsets, shared by the channels; an outside texel reads as 0.
    size_t offset[2][2];
    bool inside[2][2], all_inside = true;
    for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) {
            offset[a][b] = size_t(iy[a]) * size_t(w) + size_t(ix[b]);
            inside[a][b] = in_y[a] && in_x[b];
            all_inside = all_inside && inside[a][b];
        }
    for (int c = 0; c < (kRgb ? 3 : lk.channels); ++c) {
        if (!kRgb && !lk.chan[c]) {
            res[c] = lk.fill;
            continue;
        }
        const float* plane = lk.chan[c];
        float t[2][2];
        for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b)
                t[a][b] = all_inside || inside[a][b] ? plane[offset[a][b]] : 0.0f;
        res[c] = bilerp(t[0][0], t[0][1], t[1][0], t[1][1]);
    }
    return true;
}

bool PlanTextures::run(float u, float v, float* values) const {
    float res[kMaxLookups * 3];  // lookup l's channels at 3 l
    const size_t nl = lookups_.size();
    if (!in_range(u, v) || nl > kMaxLookups) return false;
    if (direct_rgb_) return lookup<true>(lookups_[0], u, v, values);
    if (direct_) return lookup<false>(lookups_[0], u, v, values);
    for (size_t l = 0; l < nl; ++l)
        if (!lookup<false>(lookups_[l], u, v, res + 3 * l)) return false;
    for (const Store& s : stores_) values[s.out] = stored(res[s.src], bounded_);
    return true;
}

void PlanTextures::run(const ShadingPoint* const* points, size_t n, float* out, size_t stride,
                       std::vector<uint32_t>& declined) const {
    const size_t nl = lookups_.size();
    if (nl > kMaxLookups) {
        for (size_t i = 0; i < n; ++i) declined.push_back(uint32_t(i));
        return;
    }
    if (direct_) {
        const Lookup& lk = lookups_[0];
        auto each_point = [&](size_t from, size_t to, auto&& one) {
            for (size_t i = from; i < to; ++i) {
                const float u = points[i]->u, v = points[i]->v;
                if (!(in_range(u, v) && one(u, v, out + i * stride))) declined.push_back(uint32_t(i));
            }
        };
        if (direct_rgb_) {
            auto one = [&lk](float s, float t, float* r) { return lookup<true>(lk, s, t, r); };
            // Groups of four interior points in packed registers (bilerp4.h, the same
            // bits); a group with any other point (border, wrap, decline) and the last
            // n % 4 points go one by one, in order. (Taking a mixed group's interior
            // points packed and the rest alone, or padding the last group, measured
            // more instructions per sample on uv_quad_quadrants, as the points of a
            // batch are neighbours: the non-interior ones come together.)
            size_t i = 0;
            if constexpr (kHaveBilerp4)
                for (; i + 4 <= n; i += 4) {
                    float u[4], v[4];
                    for (size_t k = 0; k < 4; ++k) u[k] = points[i + k]->u, v[k] = points[i + k]->v;
                    if (!bilerp_rgb4_interior(lk.chan, lk.planes.width, lk.planes.height, u, v, out + i * stride,
                                              stride))
                        each_point(i, i + 4, one);
                }
            each_point(i, n, one);
        } else {
            each_point(0, n, [&lk](float s, float t, float* r) { return lookup<false>(lk, s, t, r); });
        }
        return;
    }
    // Chunks of lanes, each lookup over all lanes of the chunk: the lookup's fields stay
    // in registers across the lanes.
    constexpr size_t kChunk = 64;
    float res[kChunk][kMaxLookups * 3];
    bool taken[kChunk];
    for (size_t i0 = 0; i0 < n; i0 += kChunk) {
        const size_t m = std::min(kChunk, n - i0);
        float u[kChunk], v[kChunk];
        for (size_t k = 0; k < m; ++k) {
            u[k] = points[i0 + k]->u, v[k] = points[i0 + k]->v;
            taken[k] = in_range(u[k], v[k]);
        }
        for (size_t l = 0; l < nl; ++l) {
            const Lookup& lk = lookups_[l];
            for (size_t k = 0; k < m; ++k)
                if (taken[k]) taken[k] = lookup<false>(lk, u[k], v[k], res[k] + 3 * l);
        }
        for (size_t k = 0; k < m; ++k) {
            if (!taken[k]) {
                declined.push_back(uint32_t(i0 + k));
                continue;
            }
            float* values = out + (i0 + k) * stride;
            for (const Store& s : stores_) values[s.out] = stored(res[k][s.src], bounded_);
        }
    }
}

}  // namespace cl::render
