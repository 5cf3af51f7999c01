#pragma once
// The speed/accuracy trade of a material's LOD sequence, measured in one scene:
// for the original and each simplified level, what it costs (simplification time,
// lobes, terms, shading cost in the tracer) and what it loses (bias against the
// original with the Monte Carlo noise separated, HDR-FLIP, and the error at equal
// render time, where cheaper levels get more samples).
#include <string>
#include <vector>

#include "metrics/image.h"
#include "rewrite/rule_set.h"
#include "trade/bake_cost.h"

namespace cl::trade {

struct TradeOptions {
    std::string scene_path;      // its first object gets the material under test
    int spp = 16;                // samples per pixel at equal spp
    int width = 0, height = 0;   // 0: the scene's film
    int threads = 0;             // 0: all cores
    int reference_factor = 4;    // the original is also rendered at spp * factor as the reference
    int simplify_repeats = 50;   // rewrite timings: median over this many runs
    std::vector<std::string> targets;  // rule targets, richest first (default: the LOD chain)
    bool bake = true;            // measure each level's bake cost (trade/bake_cost.h)
    bool equal_time = true;      // also render each level at the original's time
};

struct LevelMeasure {
    std::string level;            // "original" or the target name
    std::string normal_form;      // the normal form reached ("" for the original)
    double simplify_us = 0;       // median rewrite time from the original to this target
    size_t lobes = 0;             // summands of the root closure
    size_t terms = 0;             // terms reachable from the root
    double render_seconds = 0;    // at equal spp (both seeds)
    double ns_per_sample = 0;     // thread-seconds per camera sample
    double ns_per_lobe_eval = 0;  // thread-seconds per lobe evaluation (render time / lobe evaluations)
    double lobe_evals_per_sample = 0;  // lobes the BSDFs evaluated per camera sample
    double speedup = 1;           // original ns/sample over this level's
    double relmse = 0;            // of the mean images, noise included
    double relmse_bias = 0;       // noise-free estimate against the reference
    bool bias_significant = false;
    double flip_mean = 0;         // HDR-FLIP mean against the reference
    int equal_time_spp = 0;
    double equal_time_relmse = 0; // relMSE against the reference at the original's time
    BakeCost bake;                // bake time and texture memory at the scene's screen size
};

struct MaterialTrade {
    std::string material;  // path
    bool ok = false;
    bool bad_input = false;  // the error is the input's (parse, scene), not a failure to measure
    std::string error;
    int screen_pixels = 0;   // pixels across the object on the measuring film: what the bake cost follows
    int film_screen_pixels = 0;  // the same on the scene's own film: what a bake for the scene needs
    std::string mesh_path;   // OBJ of the object ("" for a sphere or quad shape)
    std::vector<LevelMeasure> levels;
    std::vector<metrics::RgbImage> images;  // one per level (mean of the two seeds)
};

// Measures one material. Rule sets are loaded by the caller (one per target, in order).
MaterialTrade measure_material(const std::string& material_path, const std::vector<const rw::RuleSet*>& sets,
                               const TradeOptions& opt);

}  // namespace cl::trade
