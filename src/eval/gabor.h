#pragma once
// OSL's gabor noise: sparse convolution of Gabor kernels (a cosine under a Gaussian
// envelope), after Lagae et al., "Procedural Noise using Sparse Gabor Convolution"
// (SIGGRAPH 2009), with the random phase of Lagae et al. 2011, as OSL's
// noise("gabor", ...) and pnoise("gabor", ...) define it:
//  - bandwidth b (clamped to [0.01, 100]) sets the envelope: a = 2 (2^b - 1) / (2^b + 1)
//    sqrt(pi / ln 2); kernels are cut where the envelope falls to 0.02 of its peak,
//    at radius r = sqrt(-ln 0.02 / pi) / a, and the grid cells are r wide;
//  - impulses (clamped to [1, 32]) is the mean number of kernels in a sphere of
//    radius r; each cell draws a Poisson count from a generator seeded by its hash;
//  - anisotropic 0: each kernel has a random unit frequency direction (isotropic);
//    1: every kernel has `direction` (its length is the frequency); 2 (hybrid): a
//    random direction in the xy plane with the length of `direction`;
//  - the sum is scaled as OSL scales it (1 / (6 sqrt(variance)), variance
//    1 / (4 sqrt(2) a^3), times 1/sqrt(density)), so the values fill about [-1, 1].
// 1-D and 2-D gabor noise are the 3-D noise at z = 0 (as in OSL); a triple result is
// three noises with seeds 0, 1, 2.
//
// Differences from OSL (documented in README.md):
//  - The cell hash and generator seeding are ours (values differ from OSL's, the
//    statistics do not).
//  - do_filter has no effect: OSL filters with the ray differentials of P, and the
//    evaluator has none; OSL turns filtering off too when the differentials vanish.
//  - The result is clamped to [-1, 1], like the other signed noises here.
//  - Periodic gabor repeats with the given period in P (any period > 0): the cells
//    along a periodic axis are resized so that a whole number of them spans the
//    period, with the impulse density unchanged. OSL wraps the cell index instead,
//    which repeats every period * r.
#include <cstddef>
#include <cstdint>

namespace cl::eval {

struct GaborOptions {
    int anisotropic = 0;  // 0 isotropic, 1 anisotropic, 2 hybrid
    float direction[3] = {1.0f, 0.0f, 0.0f};
    float bandwidth = 1.0f;
    float impulses = 16.0f;
    bool do_filter = true;  // accepted; no effect without differentials (see above)
};

// Gabor noise at n points: p[d] for d < dims (1..3) point to n floats; when periodic,
// period[d] too (a period <= 0 or not finite leaves that axis unbounded). out[c]
// for c < channels (1 or 3).
void gabor_batch(const GaborOptions& opt, int dims, bool periodic, int channels, size_t n, const float* const p[4],
                 const float* const period[4], float* const out[3]);

// One point (the same values as gabor_batch).
float gabor1(const GaborOptions& opt, int dims, const float* p, const float* period, bool periodic, uint32_t seed);

}  // namespace cl::eval
