#include "trade/scene_level.h"

#include <algorithm>

#include "bake/material_bake.h"
#include "rewrite/rewriter.h"

namespace cl::trade {

SceneLevel choose_scene_level(const std::string& file, std::unique_ptr<Material> original,
                              const std::vector<const rw::RuleSet*>& sets, const SceneLevelRequest& req) {
    SceneLevel l;
    l.trade = measure_material(file, sets, req.measure);
    if (!l.trade.ok) return l;
    l.choice = choose_level(l.trade, req.max_error, req.metric, req.order);
    // measure_material keeps images, not materials: rewrite the chosen level again (deterministic).
    if (l.choice.chosen == 0)
        l.material = std::move(original);
    else
        l.material = std::make_unique<Material>(rw::rewrite(*original, *sets[l.choice.chosen - 1], {}).material);
    return l;
}

void apply_scene_bake_defaults(const MaterialTrade& t, bake::BakeOptions& o) {
    if (o.resolution <= 0 && o.texel_density <= 0 && o.screen_size <= 0) o.screen_size = std::max(1, t.film_screen_pixels);
    if (o.mesh_path.empty() && !o.planar) {
        o.mesh_path = t.mesh_path;
        o.planar = t.mesh_path.empty();
    }
}

void bake_scene_level(SceneLevel& l, bake::BakeOptions o, const std::vector<std::string>& only) {
    apply_scene_bake_defaults(l.trade, o);
    bake::BakeResult r = bake::bake_material(*l.material, o, only);
    l.bake = std::move(r.summary);
}

}  // namespace cl::trade
