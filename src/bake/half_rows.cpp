#include "bake/half_rows.h"

#include <Imath/half.h>
#include <cpuid.h>
#include <immintrin.h>

#include <algorithm>

namespace cl::bake {

namespace {

// Clamps as the SSE min/max instructions do (NaN takes the second operand), so the
// scalar tail and the vector body agree for every input.
inline float clamp_half_range(float x) {
    x = x > -kHalfMax ? x : -kHalfMax;
    return x < kHalfMax ? x : kHalfMax;
}

void planes_to_half_scalar(const float* const* planes, int nc, size_t begin, size_t n, uint16_t* dst) {
    for (size_t i = begin; i < n; ++i)
        for (int c = 0; c < nc; ++c) dst[i * size_t(nc) + size_t(c)] = float_to_half_clamped(planes[c][i]);
}

// The byte shuffles that interleave eight texels of three channels (three vectors
// of eight halves) into three output vectors: output vector k, channel c.
struct Rgb8Masks {
    alignas(16) uint8_t m[3][3][16];
    Rgb8Masks() {
        for (int k = 0; k < 3; ++k)
            for (int c = 0; c < 3; ++c)
                for (int j = 0; j < 8; ++j) {
                    const int p = 8 * k + j;  // half index in the 24 of the output
                    const bool mine = p % 3 == c;
                    m[k][c][2 * j] = mine ? uint8_t(2 * (p / 3)) : 0x80;
                    m[k][c][2 * j + 1] = mine ? uint8_t(2 * (p / 3) + 1) : 0x80;
                }
    }
};
const Rgb8Masks kRgb8;

// Eight texels at a time: clamp and convert each channel with F16C (round to
// nearest even, as Imath), then interleave (byte shuffles for RGB).
[[gnu::target("avx,f16c")]] inline __m128i half8(const float* src) {
    __m256 v = _mm256_loadu_ps(src);
    v = _mm256_min_ps(_mm256_max_ps(v, _mm256_set1_ps(-kHalfMax)), _mm256_set1_ps(kHalfMax));
    return _mm256_cvtps_ph(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
}

[[gnu::target("avx,f16c")]] inline __m128i mask(int k, int c) {
    return _mm_load_si128(reinterpret_cast<const __m128i*>(kRgb8.m[k][c]));
}

[[gnu::target("avx,f16c")]] void planes_to_half_f16c(const float* const* planes, int nc, size_t n, uint16_t* dst) {
    size_t i = 0;
    if (nc == 1) {
        for (; i + 8 <= n; i += 8) _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + i), half8(planes[0] + i));
    } else if (nc == 3) {
        for (; i + 8 <= n; i += 8) {
            const __m128i r = half8(planes[0] + i), g = half8(planes[1] + i), b = half8(planes[2] + i);
            __m128i* d = reinterpret_cast<__m128i*>(dst + i * 3);
            for (int k = 0; k < 3; ++k)
                _mm_storeu_si128(d + k, _mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(r, mask(k, 0)),
                                                                  _mm_shuffle_epi8(g, mask(k, 1))),
                                                     _mm_shuffle_epi8(b, mask(k, 2))));
        }
    } else {
        alignas(16) uint16_t h[4][8];
        for (; i + 8 <= n; i += 8) {
            for (int c = 0; c < nc; ++c) _mm_store_si128(reinterpret_cast<__m128i*>(h[c]), half8(planes[c] + i));
            uint16_t* d = dst + i * size_t(nc);
            for (int k = 0; k < 8; ++k)
                for (int c = 0; c < nc; ++c) d[k * nc + c] = h[c][k];
        }
    }
    planes_to_half_scalar(planes, nc, i, n, dst);
}

// AVX and F16C by CPUID, and the OS saving the YMM registers (XGETBV): clang has no
// __builtin_cpu_supports("f16c").
bool have_f16c() {
    static const bool yes = [] {
        unsigned a = 0, b = 0, c = 0, d = 0;
        if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
        const bool osxsave = c & (1u << 27), avx = c & (1u << 28), f16c = c & (1u << 29);
        if (!(osxsave && avx && f16c)) return false;
        unsigned lo = 0, hi = 0;
        __asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
        return (lo & 6u) == 6u;  // XMM and YMM state enabled
    }();
    return yes;
}

}  // namespace

uint16_t float_to_half_clamped(float x) { return Imath::half(clamp_half_range(x)).bits(); }

void planes_to_half(const float* const* planes, int channels, size_t n, uint16_t* dst) {
    channels = std::clamp(channels, 1, 4);
    if (have_f16c()) planes_to_half_f16c(planes, channels, n, dst);
    else planes_to_half_scalar(planes, channels, 0, n, dst);
}

}  // namespace cl::bake
