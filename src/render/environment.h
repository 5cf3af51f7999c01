#pragma once
// The environment: nothing, a constant radiance, or a lat-long map with the mapping
// of the reference README 1.4 (u = atan2(dx, -dz) / 2pi, v = acos(dy) / pi; columns
// texel-centred and periodic, rows POLE-ALIGNED: row 0 on +Y, row H-1 on -Y).
//
// Importance sampling: the bilinear patches between texel centres (W x (H-1) cells in
// (u, v), offset by half a column) are chosen with probability proportional to the
// mean luminance of their four corner texels times the solid angle of the row (O(1)
// alias tables, distribution.h), then a point is drawn uniformly in (u, v). A patch
// whose corners are all black is never chosen and has zero radiance, so the estimator
// is unbiased.
#include "render/angle_steps.h"
#include "render/distribution.h"
#include "render/image.h"

namespace cl::render {

class Environment {
public:
    Environment() = default;
    static Environment constant(Rgb radiance);
    static Environment latlong(ImageRgb map, float scale);

    // False for a black environment: escaping rays get 0 and no light is sampled.
    bool present() const { return kind_ != Kind::None; }
    // Radiance seen when looking along the unit direction d.
    Rgb eval(Vec3 d) const;
    // Draws a direction; returns its radiance, sets the solid-angle pdf (0 = failed).
    Rgb sample(float u1, float u2, Vec3* d, float* pdf) const;
    float pdf(Vec3 d) const;
    // eval(d) and pdf(d) together, sharing the direction's mapping (a path that escapes).
    Rgb eval(Vec3 d, float* pdf) const;

private:
    // One bilinear patch between four texel centres, with its sampling entry: the
    // lookup, the density and the alias choice of a cell read one cache line.
    struct alignas(64) Cell {
        float texel[4][3];  // (i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1), columns wrapped
        AliasEntry entry;   // the cell's conditional alias entry within its row
    };
    // The map's bilinear radiance at u in [0, 1] (columns) and v in [0, 1] (rows).
    Rgb lookup(float u, float v) const;
    // Density on the (x, y) square of the cells (x offset by half a column).
    float density(float x, float y) const;
    enum class Kind { None, Constant, LatLong } kind_ = Kind::None;
    Rgb constant_;
    int width_ = 0, height_ = 0;  // of the map; cells are width x (height - 1)
    float scale_ = 1;
    // float(width), float(height - 1), float(cells) and 0.5 / width: the same values
    // the hot calls computed per call (conversions from size_t are a dozen instructions).
    float fnx_ = 0, fny_ = 0, fcells_ = 0, half_texel_ = 0;
    std::vector<Cell> cells_;
    std::vector<AliasEntry> rows_;  // the marginal over the cell rows
    // density() of every cell, precomputed: an escaping path's MIS weight reads one
    // float from this table (in cache) instead of a row entry and a line of cells_.
    std::vector<float> densities_;
    // sin, cos of theta at the cell rows (pi j / (H - 1)) and of phi at the cell columns
    // (2 pi (i + 1/2) / W): a sample's angles from its cell's plus its offset in the
    // cell. Only where the cells are at most AngleSteps::kMaxStep wide (else empty).
    AngleSteps row_angles_, column_angles_;
    bool angle_tables_ = false;
};

}  // namespace cl::render
