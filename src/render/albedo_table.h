#pragma once
// Directional-albedo tables for lobes without a closed form (rough diffuse models,
// microfacet with F = 1, sheen, phong, ward). Each table is a 32 x 32 grid over
// (cos_i, parameter) filled once, on first use, by deterministic stratified Monte Carlo
// over the lobe's own sampling routine, and read with bilinear interpolation. The
// albedo steers lobe selection and the 1 - albedo(top) weight of layer(); it is never
// used where the exact BSDF value matters, so the ~0.3% table error only adds noise.
#include <array>
#include <cstdint>
#include <functional>

namespace cl::render {

enum class AlbedoTableId : uint8_t {
    GGX,           // param = sqrt(alpha)
    Beckmann,      // param = sqrt(alpha)
    OrenNayar,     // OSL oren_nayar, param = sigma / (1 + sigma)... see albedo_table.cpp
    MxOrenNayar,   // MaterialX oren_nayar_diffuse_bsdf, param = roughness
    Burley,        // param = roughness
    Sheen,         // param = roughness
    Phong,         // param = log(1 + exponent) / log(1 + 1e4)
    Ward,          // param = sqrt(alpha)
    Count
};

constexpr int kAlbedoRes = 32;

// Albedo at (cos_i, param), both clamped to [0, 1].
float tabulated_albedo(AlbedoTableId id, float cos_i, float param);

}  // namespace cl::render
