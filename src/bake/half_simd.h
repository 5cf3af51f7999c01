#pragma once
// Eight texels at a time to half, for code compiled with AVX and F16C (callers carry
// [[gnu::target("avx,f16c")]] or wider, and check the CPU first: half_rows.h's
// have_f16c). The same bits as half_rows.h's scalar form: clamp to +-65504 (NaN
// takes the bound, as the SSE min/max do), round to nearest even.
// Shared by planes_to_half and by the hand-written ceilings in tests/bench.
#include <immintrin.h>

#include <array>
#include <cstdint>

#include "bake/half_rows.h"

namespace cl::bake::simd {

// The byte shuffles that interleave eight texels of three channels (three vectors of
// eight halves) into three output vectors: output vector k, channel c.
struct Rgb8Masks {
    alignas(16) uint8_t m[3][3][16];
};
inline constexpr Rgb8Masks kRgb8 = [] {
    Rgb8Masks r{};
    for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c)
            for (int j = 0; j < 8; ++j) {
                const int p = 8 * k + j;  // half index in the 24 of the output
                const bool mine = p % 3 == c;
                r.m[k][c][2 * j] = mine ? uint8_t(2 * (p / 3)) : 0x80;
                r.m[k][c][2 * j + 1] = mine ? uint8_t(2 * (p / 3) + 1) : 0x80;
            }
    return r;
}();

[[gnu::target("avx,f16c")]] inline __m128i half8(__m256 v) {
    v = _mm256_min_ps(_mm256_max_ps(v, _mm256_set1_ps(-kHalfMax)), _mm256_set1_ps(kHalfMax));
    return _mm256_cvtps_ph(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
}

// dst[0..24): eight RGB texels, interleaved.
[[gnu::target("avx,f16c")]] inline void store_rgb8(__m256 r, __m256 g, __m256 b, uint16_t* dst) {
    const __m128i hr = half8(r), hg = half8(g), hb = half8(b);
    __m128i* d = reinterpret_cast<__m128i*>(dst);
    for (int k = 0; k < 3; ++k) {
        auto mask = [k](int c) { return _mm_load_si128(reinterpret_cast<const __m128i*>(kRgb8.m[k][c])); };
        _mm_storeu_si128(d + k, _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(hr, mask(0)), _mm_shuffle_epi8(hg, mask(1))),
                                             _mm_shuffle_epi8(hb, mask(2))));
    }
}

}  // namespace cl::bake::simd
