#pragma once
// `closure-lod simplify FILE --max-error E --scene S.json`: measure the LOD sequence of
// FILE in the scene (trade/trade.h), keep the cheapest level whose error is within E
// (trade/level_choice.h) and write it, with a table of why on stderr. With --bake DIR
// the chosen level is baked (trade/scene_level.h) at the object's screen footprint
// on the scene's film unless --res, --texel-density or --screen-size is given.
#include <CLI/CLI.hpp>

#include <string>

#include "cli/bake_options.h"

namespace cl::cli {

struct MaxErrorArgs {
    double max_error = -1;  // < 0: not asked for
    std::string scene, metric = "relmse_bias", cost = "chain";
    int spp = 16, width = 0, height = 0, threads = 0;
    bool given() const { return max_error >= 0; }
};

// Adds --max-error, --scene, --error-metric, --cost-order, --measure-spp,
// --measure-width, --measure-height and --measure-threads to `app`.
void add_max_error_options(CLI::App& app, MaxErrorArgs& a);

// FILE is the shader; OUT ("" = stdout) receives the chosen level as OSL and, with
// `json`, OUT.json (or stdout without OUT) the measurements, the choice and the bake.
// `bake` (when bake.given()) bakes the chosen level first; OUT is written only after
// the bake succeeded.
int run_simplify_max_error(const std::string& file, const std::string& out, bool json, const MaxErrorArgs& a,
                           const BakeCliArgs& bake);

}  // namespace cl::cli
