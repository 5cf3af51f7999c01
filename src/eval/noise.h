#pragma once
// OSL's noise family, implemented from the published algorithms:
//   perlin / snoise     Perlin's improved gradient noise (SIGGRAPH 2002), signed, [-1, 1]
//   uperlin / noise     the same mapped to [0, 1]
//   simplex             Perlin's simplex noise as described by Gustavson (2005), [-1, 1]
//   usimplex            the same mapped to [0, 1]
//   cell / cellnoise    a hash of floor(p), piecewise constant, [0, 1)
//   hash                a hash of the exact float bits of p, [0, 1)
// in 1 (float), 2 (float, float), 3 (point) and 4 (point, float) dimensions, with
// float or triple results (a triple is three noises with different hash seeds), and
// periodic versions (pnoise, psnoise) of every kind; gabor noise is in gabor.h.
//
// Differences from OSL:
//  - The lattice hash is Bob Jenkins' lookup3 final mix, the family OSL uses, but
//    gradient selection and seeds are ours, so values differ from OSL bit-wise; the
//    statistics (range, mean, smoothness, period) are the same.
//  - Signed results are clamped to [-1, 1] (OSL's scale factors keep perlin within
//    it in practice; the clamp makes it a guarantee).
//  - Periodic simplex noise blends the noise at x and x - period (see noise.cpp): the
//    simplex lattice has no axis-aligned period.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace cl::eval {

enum class NoiseKind : uint8_t { Perlin, UPerlin, Simplex, USimplex, Cell, Hash, Gabor };

// The OSL name of a noise ("perlin", "snoise", "uperlin", "noise", "simplex",
// "usimplex", "cell", "cellnoise", "hash", "hashnoise", "gabor"); nullopt if unknown.
std::optional<NoiseKind> noise_kind_from_name(std::string_view name);
std::string_view noise_kind_name(NoiseKind k);

// Scalar noise at one point. p[0..dims), period[0..dims) (ignored unless periodic;
// rounded to an integer >= 1, except gabor's), seed selects the channel of a triple
// result (0..2). Gabor noise takes its default options here (gabor.h for others).
float noise1(NoiseKind k, int dims, const float* p, const float* period, bool periodic, uint32_t seed);

// Batched: out[c][i] for c < channels and i < n. p[d] and period[d] point to n floats.
void noise_batch(NoiseKind k, int dims, bool periodic, int channels, size_t n, const float* const p[4],
                 const float* const period[4], float* const out[3]);

}  // namespace cl::eval
