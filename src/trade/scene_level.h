#pragma once
// The LOD level a scene requires, and its bake at the resolution the scene requires
// (Kettner 2017: model only what the scene needs). `closure-lod simplify --max-error
// E --scene S [--bake DIR]` is this: measure the LOD sequence in the scene (trade.h),
// keep the cheapest level within E (level_choice.h), and bake that level's varying
// arguments (bake/material_bake.h) at the object's screen footprint on the scene's
// film (scene_footprint.h) unless the caller fixed the resolution.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bake/baker.h"
#include "trade/level_choice.h"

namespace cl::trade {

struct SceneLevelRequest {
    TradeOptions measure;  // scene_path, spp, film, threads of the measuring renders
    double max_error = 0;
    ErrorMetric metric = ErrorMetric::RelmseBias;
    CostOrder order = CostOrder::Chain;
};

struct SceneLevel {
    MaterialTrade trade;                 // the measurements (trade.ok false: nothing else is set)
    LevelChoice choice;
    std::unique_ptr<Material> material;  // the chosen level, its locations in the caller's SourceManager
    std::optional<bake::BakeSummary> bake;  // set when a bake was asked for and done
};

// Measures `file` in the scene and keeps the chosen level, rewritten from `original`
// (the caller's parse of `file`, so that its errors come before the renders and its
// locations stay in the caller's SourceManager). Rule sets: one per target, in LOD order.
SceneLevel choose_scene_level(const std::string& file, std::unique_ptr<Material> original,
                              const std::vector<const rw::RuleSet*>& sets, const SceneLevelRequest& req);

// What a bake for the scene takes from the scene when `o` leaves it open: the screen
// size (the object's pixels across on the scene's film) when o has no resolution,
// texel density or screen size; the object's mesh when o has no mesh and is not
// planar, else the planar approximation (a sphere or quad shape has no UV mesh).
void apply_scene_bake_defaults(const MaterialTrade& t, bake::BakeOptions& o);

// Bakes l.material in place with `o` after apply_scene_bake_defaults (only the
// arguments named in `only`, when given) and sets l.bake. Throws bake::BakeError;
// bad options, the resolution cap and a missing mesh are found before anything is written.
void bake_scene_level(SceneLevel& l, bake::BakeOptions o, const std::vector<std::string>& only = {});

}  // namespace cl::trade
