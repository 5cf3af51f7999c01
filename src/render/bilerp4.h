#pragma once
// Four interior bilinear RGB texel lookups at once (SSE2), for PlanTextures' batched
// `texture(...) * closure` path. Per lane it is PlanTextures::lookup's four-texel case
// with the same operations in the same order (x = u W - 0.5, floor by truncation,
// fx = x - x0, (1 - fy) ((1 - fx) t00 + fx t01) + fy ((1 - fx) t10 + fx t11)), each a
// single IEEE float operation in a packed register instead of a scalar one, so the
// results are bit for bit the scalar ones (no FMA contraction: baseline x86-64 has no
// FMA). Only the coordinate maths and the weighting are packed; the 12 texel loads per
// lane stay scalar (gathers).
#include <cstddef>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace cl::render {

#if defined(__SSE2__)
constexpr bool kHaveBilerp4 = true;

// Writes lane k's three channels to out[k * stride + c] and returns true when all four
// (u[k], v[k]) are within |.| < 1e6 and their four texels lie inside the w x h image
// (the cases where no wrap mode applies); otherwise returns false and writes nothing.
inline bool bilerp_rgb4_interior(const float* const chan[3], int w, int h, const float* u, const float* v,
                                 float* out, size_t stride) {
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    const __m128 U = _mm_loadu_ps(u), V = _mm_loadu_ps(v);
    // PlanTextures' in_range(u, v) (NaN compares false).
    __m128 ok = _mm_and_ps(_mm_cmplt_ps(_mm_and_ps(U, abs_mask), _mm_set1_ps(1e6f)),
                           _mm_cmplt_ps(_mm_and_ps(V, abs_mask), _mm_set1_ps(1e6f)));
    const __m128 half = _mm_set1_ps(0.5f);
    const __m128 X = _mm_sub_ps(_mm_mul_ps(U, _mm_set1_ps(float(w))), half);
    const __m128 Y = _mm_sub_ps(_mm_mul_ps(V, _mm_set1_ps(float(h))), half);
    const __m128 exact = _mm_set1_ps(0x1p23f);
    ok = _mm_and_ps(ok, _mm_and_ps(_mm_cmplt_ps(_mm_and_ps(X, abs_mask), exact),
                                   _mm_cmplt_ps(_mm_and_ps(Y, abs_mask), exact)));
    if (_mm_movemask_ps(ok) != 0xF) return false;
    // floor: truncate, then subtract 1 where that rounded up (the mask is -1 there).
    __m128i X0 = _mm_cvttps_epi32(X), Y0 = _mm_cvttps_epi32(Y);
    X0 = _mm_add_epi32(X0, _mm_castps_si128(_mm_cmplt_ps(X, _mm_cvtepi32_ps(X0))));
    Y0 = _mm_add_epi32(Y0, _mm_castps_si128(_mm_cmplt_ps(Y, _mm_cvtepi32_ps(Y0))));
    // 0 <= x0 < w - 1 and 0 <= y0 < h - 1.
    const __m128i minus1 = _mm_set1_epi32(-1);
    const __m128i inside = _mm_and_si128(
        _mm_and_si128(_mm_cmpgt_epi32(X0, minus1), _mm_cmplt_epi32(X0, _mm_set1_epi32(w - 1))),
        _mm_and_si128(_mm_cmpgt_epi32(Y0, minus1), _mm_cmplt_epi32(Y0, _mm_set1_epi32(h - 1))));
    if (_mm_movemask_ps(_mm_castsi128_ps(inside)) != 0xF) return false;
    const __m128 FX = _mm_sub_ps(X, _mm_cvtepi32_ps(X0)), FY = _mm_sub_ps(Y, _mm_cvtepi32_ps(Y0));
    const __m128 one = _mm_set1_ps(1.0f);
    const __m128 WX0 = _mm_sub_ps(one, FX), WY0 = _mm_sub_ps(one, FY);
    alignas(16) int xs[4], ys[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(xs), X0);
    _mm_store_si128(reinterpret_cast<__m128i*>(ys), Y0);
    size_t row[4];
    for (int k = 0; k < 4; ++k) row[k] = size_t(ys[k]) * size_t(w) + size_t(xs[k]);
    const size_t dw = size_t(w);
    alignas(16) float res[3][4];
    for (int c = 0; c < 3; ++c) {
        const float* p = chan[c];
        const float *t0 = p + row[0], *t1 = p + row[1], *t2 = p + row[2], *t3 = p + row[3];
        const __m128 T00 = _mm_setr_ps(t0[0], t1[0], t2[0], t3[0]);
        const __m128 T01 = _mm_setr_ps(t0[1], t1[1], t2[1], t3[1]);
        const __m128 T10 = _mm_setr_ps(t0[dw], t1[dw], t2[dw], t3[dw]);
        const __m128 T11 = _mm_setr_ps(t0[dw + 1], t1[dw + 1], t2[dw + 1], t3[dw + 1]);
        const __m128 top = _mm_add_ps(_mm_mul_ps(WX0, T00), _mm_mul_ps(FX, T01));
        const __m128 bottom = _mm_add_ps(_mm_mul_ps(WX0, T10), _mm_mul_ps(FX, T11));
        _mm_store_ps(res[c], _mm_add_ps(_mm_mul_ps(WY0, top), _mm_mul_ps(FY, bottom)));
    }
    for (int k = 0; k < 4; ++k)
        for (int c = 0; c < 3; ++c) out[size_t(k) * stride + size_t(c)] = res[c][k];
    return true;
}
#else
constexpr bool kHaveBilerp4 = false;

inline bool bilerp_rgb4_interior(const float* const*, int, int, const float*, const float*, float*, size_t) {
    return false;
}
#endif

}  // namespace cl::render
