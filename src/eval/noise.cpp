// GCC will not if-convert (so not vectorise) a loop whose float->int conversions
// it must not speculate under -ftrapping-math. Nothing here reads floating-point
// exception flags, and the option changes no value, so it is off for this file.
// (Before the includes: the functions inlined here must carry the same options.)
#pragma GCC optimize("no-trapping-math")
#include "eval/noise.h"

#include "eval/clones.h"
#include "eval/gabor.h"
#include "eval/noise_hash.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace cl::eval {

namespace {
using namespace nh;

inline uint32_t fbits(float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    return u;
}

// floor to int, safe for any float (huge values saturate, NaN gives 0). Written
// with a truncating conversion rather than std::floor, which is a library call
// without SSE4.1 and would keep the batched loops below from vectorising.
inline int ifloor(float x) {
    // std::max(lo, NaN) is lo; the select then maps NaN to 0.
    const float c = std::min(1073741824.0f, std::max(-1073741824.0f, x));
    const float y = x == x ? c : 0.0f;
    const int i = static_cast<int>(y);
    return i - (y < static_cast<float>(i) ? 1 : 0);
}
inline int wrapi(int i, int p) {
    int r = i % p;
    return r < 0 ? r + p : r;
}
inline int iperiod(float p) { return std::max(1, static_cast<int>(std::lround(std::clamp(p, 1.0f, 1e9f)))); }

inline float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }
inline float lerp(float t, float a, float b) { return a + t * (b - a); }

// ---- Perlin's improved noise: gradients ------------------------------------------
// The products are formed before the sign is chosen ((-a) * b == -(a * b) exactly),
// so the selects pick between computed values: GCC if-converts and vectorises that,
// but will not speculate a multiply that sits inside one arm of a select.
inline float grad1(uint32_t h, float x) {
    float gx = float(1 + (h & 7)) * x;
    return (h & 8) ? -gx : gx;
}
inline float grad2(uint32_t h, float x, float y) {
    h &= 7;
    float u = h < 4 ? x : y, v = h < 4 ? y : x;
    float v2 = 2.0f * v;
    return ((h & 1) ? -u : u) + ((h & 2) ? -v2 : v2);
}
inline float grad3(uint32_t h, float x, float y, float z) {
    h &= 15;  // the 12 cube edges, 4 repeated (Perlin 2002)
    float u = h < 8 ? x : y;
    float v = h < 4 ? y : (h == 12 || h == 14 ? x : z);
    return ((h & 1) ? -u : u) + ((h & 2) ? -v : v);
}
inline float grad4(uint32_t h, float x, float y, float z, float w) {
    h &= 31;
    float u = h < 24 ? x : y, v = h < 16 ? y : z, t = h < 8 ? z : w;
    return ((h & 1) ? -u : u) + ((h & 2) ? -v : v) + ((h & 4) ? -t : t);
}

// Lattice coordinate i, wrapped when periodic.
struct Lattice {
    int i0, i1;
    float f;
};
inline Lattice lattice(float x, bool periodic, float period) {
    int i = ifloor(x);
    Lattice l{i, i + 1, x - float(i)};
    if (periodic) {
        int p = iperiod(period);
        l.i0 = wrapi(l.i0, p), l.i1 = wrapi(l.i1, p);
    }
    return l;
}

// Scale factors that bring each dimension's extreme values to about +-1 (the
// values OSL uses for the same gradient sets).
constexpr float kPerlinScale[5] = {0.0f, 0.2500f, 0.6616f, 0.9820f, 0.8344f};

// One dimension count at a time, so that a loop over lanes (noise_batch) has no
// dispatch inside and vectorises; perlin() below is the same code for one point.
template <int D>
[[gnu::always_inline]] inline float perlin_d(const float* p, const float* per, bool periodic, uint32_t s) {
    float r = 0.0f;
    if constexpr (D == 1) {
        Lattice x = lattice(p[0], periodic, per ? per[0] : 1.0f);
        r = lerp(fade(x.f), grad1(hash1(x.i0, s), x.f), grad1(hash1(x.i1, s), x.f - 1.0f));
    } else if constexpr (D == 2) {
        Lattice x = lattice(p[0], periodic, per ? per[0] : 1.0f);
        Lattice y = lattice(p[1], periodic, per ? per[1] : 1.0f);
        float u = fade(x.f), v = fade(y.f);
        float n00 = grad2(hash2(x.i0, y.i0, s), x.f, y.f);
        float n10 = grad2(hash2(x.i1, y.i0, s), x.f - 1, y.f);
        float n01 = grad2(hash2(x.i0, y.i1, s), x.f, y.f - 1);
        float n11 = grad2(hash2(x.i1, y.i1, s), x.f - 1, y.f - 1);
        r = lerp(v, lerp(u, n00, n10), lerp(u, n01, n11));
    } else if constexpr (D == 3) {
        Lattice x = lattice(p[0], periodic, per ? per[0] : 1.0f);
        Lattice y = lattice(p[1], periodic, per ? per[1] : 1.0f);
        Lattice z = lattice(p[2], periodic, per ? per[2] : 1.0f);
        float u = fade(x.f), v = fade(y.f), w = fade(z.f);
        auto g = [&](int i, int j, int k) {
            return grad3(hash3(i ? x.i1 : x.i0, j ? y.i1 : y.i0, k ? z.i1 : z.i0, s), x.f - float(i), y.f - float(j),
                         z.f - float(k));
        };
        r = lerp(w, lerp(v, lerp(u, g(0, 0, 0), g(1, 0, 0)), lerp(u, g(0, 1, 0), g(1, 1, 0))),
                 lerp(v, lerp(u, g(0, 0, 1), g(1, 0, 1)), lerp(u, g(0, 1, 1), g(1, 1, 1))));
    } else {
        Lattice x = lattice(p[0], periodic, per ? per[0] : 1.0f);
        Lattice y = lattice(p[1], periodic, per ? per[1] : 1.0f);
        Lattice z = lattice(p[2], periodic, per ? per[2] : 1.0f);
        Lattice t = lattice(p[3], periodic, per ? per[3] : 1.0f);
        float f[4] = {fade(x.f), fade(y.f), fade(z.f), fade(t.f)};
        float c[16];
#pragma GCC unroll 16
        for (int m = 0; m < 16; ++m) {
            int i = m & 1, j = (m >> 1) & 1, k = (m >> 2) & 1, l = m >> 3;
            c[m] = grad4(hash4(i ? x.i1 : x.i0, j ? y.i1 : y.i0, k ? z.i1 : z.i0, l ? t.i1 : t.i0, s),
                         x.f - i, y.f - j, z.f - k, t.f - l);
        }
        // Reduce one axis at a time.
#pragma GCC unroll 4
        for (int axis = 0, len = 16; axis < 4; ++axis, len /= 2)
#pragma GCC unroll 8
            for (int m = 0; m < len / 2; ++m) c[m] = lerp(f[axis], c[2 * m], c[2 * m + 1]);
        r = c[0];
    }
    return std::min(std::max(r * kPerlinScale[D], -1.0f), 1.0f);
}

float perlin(int dims, const float* p, const float* per, bool periodic, uint32_t s) {
    switch (dims) {
        case 1: return perlin_d<1>(p, per, periodic, s);
        case 2: return perlin_d<2>(p, per, periodic, s);
        case 3: return perlin_d<3>(p, per, periodic, s);
        default: return perlin_d<4>(p, per, periodic, s);
    }
}

// Non-periodic perlin over lanes: the loop body is perlin_d<D> inlined, branch-free
// (selects), so GCC vectorises it. uperlin maps the result as noise1 does.
// (The range is a template parameter: a select between a computed and a plain value
// inside the loop is a branch GCC will not if-convert under -ftrapping-math.)
template <int D, bool Unsigned>
void perlin_lanes(size_t n, const float* const p[4], uint32_t seed, float* __restrict out) {
    const float* __restrict p0 = p[0];
    const float* __restrict p1 = p[D > 1 ? 1 : 0];
    const float* __restrict p2 = p[D > 2 ? 2 : 0];
    const float* __restrict p3 = p[D > 3 ? 3 : 0];
    for (size_t i = 0; i < n; ++i) {
        const float q[4] = {p0[i], p1[i], p2[i], p3[i]};
        const float r = perlin_d<D>(q, nullptr, false, seed);
        if constexpr (Unsigned) out[i] = 0.5f * (r + 1.0f);
        else out[i] = r;
    }
}

template <int D>
void perlin_lanes(size_t n, const float* const p[4], uint32_t seed, bool unsigned_range, float* out) {
    if (unsigned_range) perlin_lanes<D, true>(n, p, seed, out);
    else perlin_lanes<D, false>(n, p, seed, out);
}

// ---- simplex noise (Gustavson, "Simplex noise demystified", 2005) ------------------
float simplex(int dims, const float* p, uint32_t s) {
    switch (dims) {
        case 1: {
            int i0 = ifloor(p[0]);
            float x0 = p[0] - float(i0), x1 = x0 - 1.0f;
            float t0 = 1.0f - x0 * x0, t1 = 1.0f - x1 * x1;
            t0 *= t0, t1 *= t1;
            float n = t0 * t0 * grad1(hash1(i0, s), x0) + t1 * t1 * grad1(hash1(i0 + 1, s), x1);
            return std::clamp(0.395f * n, -1.0f, 1.0f);
        }
        case 2: {
            const float F2 = 0.366025403f, G2 = 0.211324865f;
            float sk = (p[0] + p[1]) * F2;
            int i = ifloor(p[0] + sk), j = ifloor(p[1] + sk);
            float t = float(i + j) * G2;
            float x0 = p[0] - (float(i) - t), y0 = p[1] - (float(j) - t);
            int i1 = x0 > y0 ? 1 : 0, j1 = 1 - i1;
            float xs[3] = {x0, x0 - i1 + G2, x0 - 1.0f + 2.0f * G2};
            float ys[3] = {y0, y0 - j1 + G2, y0 - 1.0f + 2.0f * G2};
            int di[3] = {0, i1, 1}, dj[3] = {0, j1, 1};
            float n = 0.0f;
            for (int c = 0; c < 3; ++c) {
                float tt = 0.5f - xs[c] * xs[c] - ys[c] * ys[c];
                if (tt > 0.0f) {
                    tt *= tt;
                    // 2D gradients: the 8 directions of grad2, halved to unit-ish length.
                    n += tt * tt * 0.5f * grad2(hash2(i + di[c], j + dj[c], s), xs[c], ys[c]);
                }
            }
            return std::clamp(70.0f * n, -1.0f, 1.0f);
        }
        case 3: {
            const float F3 = 1.0f / 3.0f, G3 = 1.0f / 6.0f;
            float sk = (p[0] + p[1] + p[2]) * F3;
            int i = ifloor(p[0] + sk), j = ifloor(p[1] + sk), k = ifloor(p[2] + sk);
            float t = float(i + j + k) * G3;
            float x0 = p[0] - (float(i) - t), y0 = p[1] - (float(j) - t), z0 = p[2] - (float(k) - t);
            // Rank the offsets to find the simplex: corner steps along the largest first.
            int rx = (x0 >= y0) + (x0 >= z0), ry = (y0 > x0) + (y0 >= z0), rz = (z0 > x0) + (z0 > y0);
            float n = 0.0f;
            for (int c = 0; c < 4; ++c) {
                int oi = c == 0 ? 0 : c == 3 ? 1 : (rx >= 3 - c), oj = c == 0 ? 0 : c == 3 ? 1 : (ry >= 3 - c),
                    ok = c == 0 ? 0 : c == 3 ? 1 : (rz >= 3 - c);
                float x = x0 - oi + c * G3, y = y0 - oj + c * G3, z = z0 - ok + c * G3;
                float tt = 0.6f - x * x - y * y - z * z;
                if (tt > 0.0f) {
                    tt *= tt;
                    n += tt * tt * grad3(hash3(i + oi, j + oj, k + ok, s) % 12, x, y, z);
                }
            }
            return std::clamp(32.0f * n, -1.0f, 1.0f);
        }
        default: {
            const float F4 = 0.309016994f, G4 = 0.138196601f;
            float sk = (p[0] + p[1] + p[2] + p[3]) * F4;
            int ii[4], r[4] = {0, 0, 0, 0};
            float x0[4];
            float t = 0.0f;
            for (int a = 0; a < 4; ++a) ii[a] = ifloor(p[a] + sk), t += float(ii[a]);
            t *= G4;
            for (int a = 0; a < 4; ++a) x0[a] = p[a] - (float(ii[a]) - t);
            for (int a = 0; a < 4; ++a)
                for (int b = a + 1; b < 4; ++b) (x0[a] > x0[b] ? r[a] : r[b])++;
            float n = 0.0f;
            for (int c = 0; c < 5; ++c) {
                int o[4];
                float x[4], d = 0.6f;
                for (int a = 0; a < 4; ++a) {
                    o[a] = c == 0 ? 0 : c == 4 ? 1 : (r[a] >= 4 - c);
                    x[a] = x0[a] - o[a] + c * G4;
                    d -= x[a] * x[a];
                }
                if (d > 0.0f) {
                    d *= d;
                    n += d * d *
                         grad4(hash4(ii[0] + o[0], ii[1] + o[1], ii[2] + o[2], ii[3] + o[3], s), x[0], x[1], x[2],
                               x[3]);
                }
            }
            return std::clamp(27.0f * n, -1.0f, 1.0f);
        }
    }
}

// Periodic simplex noise. The simplex lattice is skewed, so no lattice translation
// is an axis-aligned period: instead each periodic axis blends the noise at y and at
// y - period (y = x wrapped into [0, period)), weighted cos / sin of (pi/2) fade(y /
// period). The weights' squares sum to 1, so the variance of the blend of two
// independent values is kept, and their slopes vanish at both ends, so the result
// is as smooth across the wrap as inside it. 2^dims evaluations.
float psimplex(int dims, const float* p, const float* per, uint32_t s) {
    float y[4], w0[4], w1[4], pd[4];
    for (int d = 0; d < dims; ++d) {
        pd[d] = float(iperiod(per[d]));
        const float q = std::isfinite(p[d]) ? p[d] : 0.0f;
        y[d] = q - pd[d] * std::floor(q / pd[d]);
        if (!(y[d] < pd[d])) y[d] = 0.0f;  // rounding at the top end of the period
        const float t = 0.5f * 3.14159265f * fade(y[d] / pd[d]);
        w0[d] = std::cos(t), w1[d] = std::sin(t);
    }
    float sum = 0.0f;
    for (int corner = 0; corner < (1 << dims); ++corner) {
        float q[4], w = 1.0f;
        for (int d = 0; d < dims; ++d) {
            const bool shifted = (corner >> d) & 1;
            q[d] = shifted ? y[d] - pd[d] : y[d];
            w *= shifted ? w1[d] : w0[d];
        }
        if (w != 0.0f) sum += w * simplex(dims, q, s);
    }
    return std::clamp(sum, -1.0f, 1.0f);
}

float cell(int dims, const float* p, const float* per, bool periodic, uint32_t s) {
    int c[4] = {0, 0, 0, 0};
    for (int d = 0; d < dims; ++d) {
        c[d] = ifloor(p[d]);
        if (periodic && per) c[d] = wrapi(c[d], iperiod(per[d]));
    }
    uint32_t h = dims == 1 ? hash1(c[0], s)
                 : dims == 2 ? hash2(c[0], c[1], s)
                 : dims == 3 ? hash3(c[0], c[1], c[2], s)
                             : hash4(c[0], c[1], c[2], c[3], s);
    return bits_to_01(h);
}

// Cell noise for one dimension count (the lane loops below inline it).
template <int D>
[[gnu::always_inline]] inline float cell_d(const float* p, uint32_t s) {
    const int c0 = ifloor(p[0]);
    if constexpr (D == 1) return bits_to_01(hash1(uint32_t(c0), s));
    const int c1 = ifloor(p[1]);
    if constexpr (D == 2) return bits_to_01(hash2(uint32_t(c0), uint32_t(c1), s));
    const int c2 = ifloor(p[D > 2 ? 2 : 1]);
    return bits_to_01(hash3(uint32_t(c0), uint32_t(c1), uint32_t(c2), s));
}

// Non-periodic cell noise over lanes, branch-free like perlin_lanes; the same values
// as cell() (the same floor and hash of the same integers).
template <int D>
void cell_lanes(size_t n, const float* const p[4], uint32_t seed, float* __restrict out) {
    const float* __restrict p0 = p[0];
    const float* __restrict p1 = p[D > 1 ? 1 : 0];
    const float* __restrict p2 = p[D > 2 ? 2 : 0];
    for (size_t i = 0; i < n; ++i) {
        const float q[3] = {p0[i], p1[i], p2[i]};
        out[i] = cell_d<D>(q, seed);
    }
}

// Periodic hash noise (OSL's phashnoise) hashes p wrapped into [0, period): equal
// for p and p + period whenever the wrapped floats are equal (exactly representable
// points, as for any hash of float bits).
float hashf(int dims, const float* p, const float* per, bool periodic, uint32_t s) {
    uint32_t b[4] = {0, 0, 0, 0};
    for (int d = 0; d < dims; ++d) {
        float q = p[d];
        if (periodic && per) {
            const float pd = float(iperiod(per[d]));
            q = q - pd * std::floor(q / pd);
            if (!(q < pd)) q = 0.0f;
        }
        b[d] = fbits(q == 0.0f ? 0.0f : q);  // -0 hashes like +0
    }
    // A different stream from cell(): hash the bits under a shifted seed.
    uint32_t seed = s + 0x51ed27u;
    uint32_t h = dims == 1 ? hash1(b[0], seed)
                 : dims == 2 ? hash2(b[0], b[1], seed)
                 : dims == 3 ? hash3(b[0], b[1], b[2], seed)
                             : hash4(b[0], b[1], b[2], b[3], seed);
    return bits_to_01(h);
}

}  // namespace

std::optional<NoiseKind> noise_kind_from_name(std::string_view n) {
    if (n == "perlin" || n == "snoise") return NoiseKind::Perlin;
    if (n == "uperlin" || n == "noise") return NoiseKind::UPerlin;
    if (n == "simplex") return NoiseKind::Simplex;
    if (n == "usimplex") return NoiseKind::USimplex;
    if (n == "cell" || n == "cellnoise") return NoiseKind::Cell;
    if (n == "hash" || n == "hashnoise") return NoiseKind::Hash;
    if (n == "gabor") return NoiseKind::Gabor;
    return std::nullopt;
}

std::string_view noise_kind_name(NoiseKind k) {
    switch (k) {
        case NoiseKind::Perlin: return "perlin";
        case NoiseKind::UPerlin: return "uperlin";
        case NoiseKind::Simplex: return "simplex";
        case NoiseKind::USimplex: return "usimplex";
        case NoiseKind::Cell: return "cell";
        case NoiseKind::Hash: return "hash";
        case NoiseKind::Gabor: return "gabor";
    }
    return "?";
}


float noise1(NoiseKind k, int dims, const float* p, const float* period, bool periodic, uint32_t seed) {
    dims = std::clamp(dims, 1, 4);
    switch (k) {
        case NoiseKind::Perlin: return perlin(dims, p, period, periodic, seed);
        case NoiseKind::UPerlin: return 0.5f * (perlin(dims, p, period, periodic, seed) + 1.0f);
        case NoiseKind::Simplex: return periodic ? psimplex(dims, p, period, seed) : simplex(dims, p, seed);
        case NoiseKind::USimplex:
            return 0.5f * ((periodic ? psimplex(dims, p, period, seed) : simplex(dims, p, seed)) + 1.0f);
        case NoiseKind::Cell: return cell(dims, p, period, periodic, seed);
        case NoiseKind::Hash: return hashf(dims, p, period, periodic, seed);
        case NoiseKind::Gabor: return gabor1(GaborOptions{}, std::min(dims, 3), p, period, periodic, seed);
    }
    return 0.0f;
}

// Cloned for AVX2 (clones.h): the lane loops' integer hashing then runs eight lanes
// per instruction, with the same values.
CL_AVX2_CLONES void noise_batch(
    NoiseKind k, int dims, bool periodic, int channels, size_t n, const float* const p[4], const float* const period[4],
    float* const out[3]) {
    dims = std::clamp(dims, 1, 4);
    if (k == NoiseKind::Gabor) {
        gabor_batch(GaborOptions{}, dims, periodic, channels, n, p, period, out);
        return;
    }
    if (k == NoiseKind::Cell && !periodic && dims <= 3) {
        for (int c = 0; c < channels; ++c) {
            const uint32_t seed = static_cast<uint32_t>(c);
            if (dims == 1) cell_lanes<1>(n, p, seed, out[c]);
            else if (dims == 2) cell_lanes<2>(n, p, seed, out[c]);
            else cell_lanes<3>(n, p, seed, out[c]);
        }
        return;
    }
    if ((k == NoiseKind::Perlin || k == NoiseKind::UPerlin) && !periodic) {
        const bool u = k == NoiseKind::UPerlin;
        for (int c = 0; c < channels; ++c) {
            const uint32_t seed = static_cast<uint32_t>(c);
            if (dims == 1) perlin_lanes<1>(n, p, seed, u, out[c]);
            else if (dims == 2) perlin_lanes<2>(n, p, seed, u, out[c]);
            else if (dims == 3) perlin_lanes<3>(n, p, seed, u, out[c]);
            else perlin_lanes<4>(n, p, seed, u, out[c]);
        }
        return;
    }
    for (int c = 0; c < channels; ++c) {
        float* o = out[c];
        for (size_t i = 0; i < n; ++i) {
            float q[4], per[4] = {1, 1, 1, 1};
            for (int d = 0; d < dims; ++d) q[d] = p[d][i];
            if (periodic)
                for (int d = 0; d < dims; ++d) per[d] = period[d][i];
            o[i] = noise1(k, dims, q, per, periodic, static_cast<uint32_t>(c));
        }
    }
}

}  // namespace cl::eval
