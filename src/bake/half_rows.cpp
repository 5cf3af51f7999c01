#include "bake/half_rows.h"

#include <Imath/half.h>
#include <cpuid.h>
#include <immintrin.h>

#include <algorithm>

#include "bake/half_simd.h"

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

[[gnu::target("avx,f16c")]] inline __m128i half8(const float* src) { return simd::half8(_mm256_loadu_ps(src)); }

[[gnu::target("avx,f16c")]] void planes_to_half_f16c(const float* const* planes, int nc, size_t n, uint16_t* dst) {
    size_t i = 0;
    if (nc == 1) {
        for (; i + 8 <= n; i += 8) _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + i), half8(planes[0] + i));
    } else if (nc == 3) {
        for (; i + 8 <= n; i += 8) {
            simd::store_rgb8(_mm256_loadu_ps(planes[0] + i), _mm256_loadu_ps(planes[1] + i),
                             _mm256_loadu_ps(planes[2] + i), dst + i * 3);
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

}  // namespace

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

uint16_t float_to_half_clamped(float x) { return Imath::half(clamp_half_range(x)).bits(); }

void planes_to_half(const float* const* planes, int channels, size_t n, uint16_t* dst) {
    channels = std::clamp(channels, 1, 4);
    if (have_f16c()) planes_to_half_f16c(planes, channels, n, dst);
    else planes_to_half_scalar(planes, channels, 0, n, dst);
}

}  // namespace cl::bake
