#pragma once
// A triangle mesh seen from its UV parameterisation: loading (OBJ), rasterising
// triangles into a UDIM tile's texel grid, interpolating P and N at a UV point, and
// dilating baked charts so that MIP-maps and bilinear lookups do not bleed.
#include <cstdint>
#include <string>
#include <vector>

namespace cl::bake {

struct UvMesh {
    // Per triangle corner (3 per triangle): position, normal, uv.
    std::vector<float> P, N, uv;
    size_t triangles() const { return uv.size() / 6; }
    double world_area = 0;  // sum of triangle areas
    double uv_area = 0;     // sum of triangle areas in UV space
    std::vector<int> udims; // tiles touched, sorted (1001 = [0,1]^2)
};

// Loads an OBJ file (triangulated; faces without UVs are skipped, missing normals
// become face normals). Throws BakeError naming the file and the problem.
UvMesh load_obj(const std::string& path);

// Which triangle covers each texel centre of one tile, and where.
struct Coverage {
    int width = 0, height = 0;
    std::vector<int32_t> tri;  // per texel: triangle index, or -1
    size_t covered = 0;
};
Coverage rasterize(const UvMesh& mesh, int udim, int width, int height);

// P and N (normalised) of triangle t at the tile-local UV point (u, v) of tile
// `udim`, by the affine map of the triangle (extrapolated slightly outside it).
void interpolate(const UvMesh& mesh, int32_t t, int udim, float u, float v, float P[3], float N[3]);

// dP/du and dP/dv of triangle t: the derivatives of its affine map from UV to
// position (constant over the triangle); zero for a triangle degenerate in UV.
void surface_derivatives(const UvMesh& mesh, int32_t t, float dPdu[3], float dPdv[3]);

// Fills texels where mask == 0 that are within `padding` texels of a covered texel
// with the mean of their covered 8-neighbours, ring by ring; updates the mask.
void dilate(float* img, int width, int height, int channels, std::vector<uint8_t>& mask, int padding);

inline int udim_of(int tile_u, int tile_v) { return 1001 + tile_u + 10 * tile_v; }
inline int udim_u(int udim) { return (udim - 1001) % 10; }
inline int udim_v(int udim) { return (udim - 1001) / 10; }

}  // namespace cl::bake
