#pragma once
// Float planes to interleaved half texels, the last step before the EXR encoder.
//
// Each value is clamped to half's finite range (+-65504) and rounded to nearest
// even: the same bits as Imath::half of the clamped value (a NaN, which the
// evaluator never returns, becomes -65504). On CPUs with F16C the conversion runs
// eight values per instruction (chosen at run time); elsewhere it is Imath's.
#include <cstddef>
#include <cstdint>

namespace cl::bake {

constexpr float kHalfMax = 65504.0f;

// dst[i * channels + c] = half(clamp(planes[c][i])) for i < n, c < channels (1..4).
void planes_to_half(const float* const* planes, int channels, size_t n, uint16_t* dst);

// The scalar form, for one value (the reference of the batched one).
uint16_t float_to_half_clamped(float x);

// Whether the CPU (and OS) run AVX with F16C: what half_simd.h's helpers need.
bool have_f16c();

}  // namespace cl::bake
