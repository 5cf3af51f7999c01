#include "render/environment.h"

#include <cmath>
#include <cstddef>
#include <cstring>

#include "render/fast_angles.h"
#include "render/sampling.h"

namespace cl::render {
namespace {

// size_t to float through a signed conversion: one instruction instead of the unsigned
// sequence, and the same value for counts below 2^63.
inline float to_float(size_t k) { return float(int64_t(k)); }

}  // namespace

Environment Environment::constant(Rgb radiance) {
    Environment e;
    if (max_comp(radiance) > 0) {
        e.kind_ = Kind::Constant;
        e.constant_ = vmax(radiance, 0.0f);
    }
    return e;
}

Environment Environment::latlong(ImageRgb map, float scale) {
    Environment e;
    if (map.width < 1 || map.height < 2 || !(scale > 0)) return e;
    e.kind_ = Kind::LatLong;
    e.scale_ = scale;
    e.width_ = map.width, e.height_ = map.height;
    const int w = map.width, h = map.height;
    std::vector<float> lum(size_t(w) * size_t(h));
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) lum[size_t(j) * size_t(w) + size_t(i)] = std::max(0.0f, luminance(map.at(i, j)));
    e.cells_.resize(size_t(w) * size_t(h - 1));
    std::vector<float> weights(static_cast<size_t>(w)), row_sums(static_cast<size_t>(h - 1));
    std::vector<AliasEntry> entries(static_cast<size_t>(w));
    for (int j = 0; j + 1 < h; ++j) {
        // Solid angle of the row band (times a constant): cos(theta_j) - cos(theta_j+1).
        float band = std::cos(kPi * j / (h - 1)) - std::cos(kPi * (j + 1) / (h - 1));
        for (int i = 0; i < w; ++i) {
            int i1 = (i + 1) % w;
            float m = 0.25f * (lum[size_t(j) * size_t(w) + size_t(i)] + lum[size_t(j) * size_t(w) + size_t(i1)] +
                               lum[size_t(j + 1) * size_t(w) + size_t(i)] + lum[size_t(j + 1) * size_t(w) + size_t(i1)]);
            weights[size_t(i)] = m * std::max(band, 0.0f);
        }
        row_sums[size_t(j)] = float(build_alias_table(weights.data(), size_t(w), entries.data()));
        for (int i = 0; i < w; ++i) {
            Cell& c = e.cells_[size_t(j) * size_t(w) + size_t(i)];
            const int i1 = (i + 1) % w;
            const Rgb corner[4] = {map.at(i, j), map.at(i1, j), map.at(i, j + 1), map.at(i1, j + 1)};
            for (int k = 0; k < 4; ++k)
                for (int ch = 0; ch < 3; ++ch) c.texel[k][ch] = corner[k][ch];
            c.entry = entries[size_t(i)];
        }
    }
    e.rows_.resize(size_t(h - 1));
    build_alias_table(row_sums.data(), row_sums.size(), e.rows_.data());
    const size_t nx = size_t(w), ny = size_t(h - 1);
    e.fnx_ = float(nx), e.fny_ = float(ny), e.fcells_ = float(nx * ny), e.half_texel_ = 0.5f / float(w);
    e.densities_.resize(nx * ny);
    for (size_t j = 0; j < ny; ++j)
        for (size_t i = 0; i < nx; ++i)
            e.densities_[j * nx + i] = e.rows_[j].prob * e.cells_[j * nx + i].entry.prob * float(nx * ny);
    const double row_step = M_PI / double(ny), column_step = 2.0 * M_PI / double(nx);
    e.angle_tables_ = row_step <= AngleSteps::kMaxStep && column_step <= AngleSteps::kMaxStep;
    if (e.angle_tables_) {
        e.row_angles_ = AngleSteps(0.0, row_step, ny);
        e.column_angles_ = AngleSteps(0.5 * column_step, column_step, nx);
    }
    return e;
}

// Inline in its three callers: the texel weights stay in registers.
[[gnu::always_inline]] inline Rgb Environment::lookup(float u, float v) const {
    const int w = width_, h = height_;
    // fnx_ and fny_ are float(w) and float(h - 1): the same products without two
    // int-to-float conversions per call.
    float xc = u * fnx_ - 0.5f, yc = v * fny_;
    // floor by truncation (xc >= -0.5 and yc >= 0 here): exact, and without SSE4.1's
    // roundss it is a few instructions shorter than std::floor.
    int i0 = int(xc);
    if (xc < float(i0)) --i0;
    float fx = xc - float(i0);
    int j0 = std::min(int(yc), h - 2);
    float fy = yc - float(j0);
    // u in [0, 1 + 0.5 / w] (eval: [0, 1]; sample: up to half a texel over) puts i0 in
    // [-1, w]: one wrap either way is the modulo there; the modulo itself only off
    // [-w, 2w) (the same value everywhere).
    int i0w = i0 < 0 ? i0 + w : (i0 < w ? i0 : i0 - w);
    if (unsigned(i0w) >= unsigned(w)) [[unlikely]]
        i0w = ((i0 % w) + w) % w;
    const Cell& c = cells_[size_t(j0) * size_t(w) + size_t(i0w)];
    // The three channels in the lanes of one SSE register, each lane the scalar
    // expression (t0 (1 - fx) + t1 fx) (1 - fy) + ... as before: the same bits. A texel
    // is loaded with the next float of the cell (lane 3, unused; the last one reads the
    // alias entry's first field, inside the cell).
    using F4 = float __attribute__((vector_size(16)));
    constexpr size_t kTexel = sizeof(c.texel[0]);
    static_assert(offsetof(Cell, texel) + 3 * kTexel + sizeof(F4) <= sizeof(Cell));
    const char* bytes = reinterpret_cast<const char*>(c.texel);
    auto texel = [bytes](int k) {
        F4 t;
        std::memcpy(&t, bytes + size_t(k) * kTexel, sizeof t);
        return t;
    };
    const F4 top = texel(0) * (1 - fx) + texel(1) * fx;
    const F4 bottom = texel(2) * (1 - fx) + texel(3) * fx;
    F4 r = (top * (1 - fy) + bottom * fy) * scale_;
    r = r < 0.0f ? F4{} : r;  // vmax(r, 0): NaN stays NaN, as std::max(NaN, 0)
    return {r[0], r[1], r[2]};
}

[[gnu::always_inline]] inline float Environment::density(float x, float y) const {
    const size_t nx = size_t(width_);
    // Clamped in float, so the conversion is one signed instruction (and NaN reads 0).
    const size_t i = size_t(int(std::min(std::max(0.0f, x) * fnx_, fnx_ - 1.0f)));
    const size_t j = size_t(int(std::min(std::max(0.0f, y) * fny_, fny_ - 1.0f)));
    return densities_[j * nx + i];
}

Rgb Environment::eval(Vec3 d) const {
    if (kind_ == Kind::None) return Rgb(0.0f);
    if (kind_ == Kind::Constant) return constant_;
    float u = fast_atan2(d.x, -d.z) * (1.0f / kTwoPi);
    u = wrap_turn(u);
    float v = fast_acos(std::min(1.0f, std::max(-1.0f, d.y))) * kInvPi;
    return lookup(u, v);
}

Rgb Environment::eval(Vec3 d, float* pdf) const {
    *pdf = 0;
    if (kind_ == Kind::None) return Rgb(0.0f);
    if (kind_ == Kind::Constant) {
        *pdf = 0.25f * kInvPi;
        return constant_;
    }
    // The same expressions as eval(d) and pdf(d), each computed once.
    float ua = fast_atan2(d.x, -d.z) * (1.0f / kTwoPi);
    float cy = std::min(1.0f, std::max(-1.0f, d.y));
    float v = fast_acos(cy) * kInvPi;
    float x = ua - half_texel_;
    x -= floor_exact(x);
    float st = safe_sqrt(1.0f - cy * cy);
    if (st > 1e-7f) *pdf = density(x, v) / (2.0f * kPi * kPi * st);
    return lookup(wrap_turn(ua), v);
}

Rgb Environment::sample(float u1, float u2, Vec3* d, float* pdf) const {
    *pdf = 0;
    if (kind_ == Kind::None) return Rgb(0.0f);
    if (kind_ == Kind::Constant) {
        float z = 1.0f - 2.0f * u1, r = safe_sqrt(1.0f - z * z), sp, cp;
        sincos_turns(u2, &sp, &cp);
        *d = Vec3(r * cp, z, r * sp);
        *pdf = 0.25f * kInvPi;
        return constant_;
    }
    // The row from the marginal, then the cell within it (one line of cells_).
    const size_t nx = size_t(width_), ny = size_t(height_ - 1);
    float prow, pcol, rx, ry;
    size_t j = sample_alias_table(rows_.data(), ny, u2, &prow, &ry);
    const Cell* row = &cells_[j * nx];
    size_t i = sample_alias(nx, u1, [row](size_t k) -> const AliasEntry& { return row[k].entry; }, &pcol, &rx);
    float x = (to_float(i) + rx) / fnx_, y = (to_float(j) + ry) / fny_;
    float density = prow * pcol * fcells_;
    float u = x + half_texel_;
    // theta = pi y = 2 pi (y / 2), phi = 2 pi u (u <= 1 + 0.5 / W: sincos_turns's range),
    // from the cell's angles where there are tables.
    float st, ct, sp, cp;
    if (angle_tables_)
        row_angles_.at(j, ry, &st, &ct);
    else
        sincos_turns(0.5f * y, &st, &ct);
    if (!(st > 1e-7f) || !(density > 0)) return Rgb(0.0f);
    if (angle_tables_)
        column_angles_.at(i, rx, &sp, &cp);
    else
        sincos_turns(u, &sp, &cp);
    *d = Vec3(sp * st, ct, -cp * st);
    *pdf = density / (2.0f * kPi * kPi * st);
    // The map at the sampled (u, v) itself: no mapping back from d (atan2, acos).
    return lookup(u, y);
}

float Environment::pdf(Vec3 d) const {
    if (kind_ == Kind::None) return 0.0f;
    if (kind_ == Kind::Constant) return 0.25f * kInvPi;
    float u = fast_atan2(d.x, -d.z) * (1.0f / kTwoPi);
    float x = u - half_texel_;
    x -= floor_exact(x);
    float cy = std::min(1.0f, std::max(-1.0f, d.y));
    float y = fast_acos(cy) * kInvPi;
    float st = safe_sqrt(1.0f - cy * cy);
    if (!(st > 1e-7f)) return 0.0f;
    return density(x, y) / (2.0f * kPi * kPi * st);
}

}  // namespace cl::render
