#pragma once
// Directional-albedo tables for lobes without a closed form (rough diffuse models,
// microfacet with F = 1, sheen, phong, ward). Each table is a 32 x 32 grid over
// (cos_i, parameter), computed by deterministic stratified Monte Carlo over the lobe's
// own sampling routine, and read with bilinear interpolation. The albedo steers lobe
// selection and the 1 - albedo(top) weight of layer(); it is never used where the
// exact BSDF value matters, so the ~0.3% table error only adds noise.
//
// The tables are compiled in (albedo_table_data.inc): computing all of them costs
// ~390 M instructions, which a render used to pay on one thread at its first hit.
// compute_albedo_table() is the generator; test_albedo_table holds the stored tables
// to it and rewrites the file when asked (see there).
#include <cstdint>
#include <vector>

namespace cl::render {

enum class AlbedoTableId : uint8_t {
    GGX,           // param = sqrt(alpha)
    Beckmann,      // param = sqrt(alpha)
    OrenNayar,     // OSL oren_nayar, param = sigma / (1 + sigma)
    MxOrenNayar,   // MaterialX oren_nayar_diffuse_bsdf, param = roughness
    Burley,        // param = roughness
    Sheen,         // param = roughness
    Phong,         // param = log(1 + exponent) / log(1 + 1e4)
    Ward,          // param = sqrt(alpha)
    Count
};

constexpr int kAlbedoRes = 32;

// Albedo at (cos_i, param), both clamped to [0, 1], from the stored table.
float tabulated_albedo(AlbedoTableId id, float cos_i, float param);

// The table of `id` computed afresh: kAlbedoRes^2 values, [param][cos_i].
std::vector<float> compute_albedo_table(AlbedoTableId id);

// The stored table of `id` (kAlbedoRes^2 values, [param][cos_i]).
const float* stored_albedo_table(AlbedoTableId id);

}  // namespace cl::render
