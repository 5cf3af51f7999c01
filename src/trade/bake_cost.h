#pragma once
// The bake cost of one LOD level: its varying closure arguments baked with the
// project's baker (bake/baker.h) at the resolution the scene's screen size requires,
// timed, and the texture memory they take. A level whose arguments all fold to
// constants costs nothing and is recorded as "constant".
#include <string>

#include "algebra/material.h"

namespace cl::trade {

struct BakeCost {
    std::string status;        // "constant", "baked", or "error: <why>"
    double seconds = 0;        // wall time of bake() (0 when constant)
    size_t texture_bytes = 0;  // uncompressed texels of every baked file (half 2 B, float 4 B per channel)
    int textures = 0;          // files written
    int resolution = 0;        // texels across, chosen from the screen size
};

struct BakeCostOptions {
    int screen_pixels = 0;   // pixels across the object (trade/scene_footprint.h)
    std::string mesh_path;   // OBJ of the object, or "" for the planar approximation
    int threads = 0;         // 0: all cores
    std::string label;       // material name in file names and messages
};

// Bakes a copy of `level` into a temporary folder that is removed afterwards.
BakeCost measure_bake_cost(const Material& level, const BakeCostOptions& opt);

}  // namespace cl::trade
