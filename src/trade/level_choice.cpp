#include "trade/level_choice.h"

#include <fmt/format.h>

namespace cl::trade {

bool error_metric_from_name(const std::string& name, ErrorMetric& metric) {
    if (name == "relmse_bias") metric = ErrorMetric::RelmseBias;
    else if (name == "flip") metric = ErrorMetric::Flip;
    else return false;
    return true;
}

const char* error_metric_name(ErrorMetric metric) {
    return metric == ErrorMetric::Flip ? "flip" : "relmse_bias";
}

bool cost_order_from_name(const std::string& name, CostOrder& order) {
    if (name == "chain") order = CostOrder::Chain;
    else if (name == "shading") order = CostOrder::Shading;
    else return false;
    return true;
}

const char* cost_order_name(CostOrder order) { return order == CostOrder::Shading ? "shading" : "chain"; }

LevelChoice choose_level(const MaterialTrade& t, double max_error, ErrorMetric metric, CostOrder order) {
    LevelChoice c;
    c.metric = metric;
    c.order = order;
    c.max_error = max_error;
    for (size_t i = 0; i < t.levels.size(); ++i) {
        const LevelMeasure& l = t.levels[i];
        LevelVerdict v;
        v.level = l.level;
        v.error = metric == ErrorMetric::Flip ? l.flip_mean : l.relmse_bias;
        v.cost = order == CostOrder::Shading ? l.ns_per_sample : double(t.levels.size() - i);
        v.within = i == 0 || v.error <= max_error;
        c.verdicts.push_back(v);
    }
    for (size_t i = 1; i < c.verdicts.size(); ++i)
        if (c.verdicts[i].within && c.verdicts[i].cost <= c.verdicts[c.chosen].cost) c.chosen = i;
    const LevelVerdict& v = c.verdicts[c.chosen];
    const char* what = metric == ErrorMetric::Flip ? "HDR-FLIP" : "relMSE bias";
    if (c.chosen == 0) {
        c.reason = fmt::format("no simplified level has {} <= {:g}; the original is kept", what, max_error);
    } else {
        c.reason = fmt::format("{} is the cheapest level ({} order) with {} {:.4g} <= {:g}", v.level,
                               cost_order_name(order), what, v.error, max_error);
    }
    return c;
}

std::string format_choice(const MaterialTrade& t, const LevelChoice& c) {
    std::string s = fmt::format("{}: levels measured in the scene (the object is {} pixels across)\n", t.material,
                                t.screen_pixels);
    std::string notes;
    s += fmt::format("  {:<20} {:>12} {:>4} {:>10} {:>5} {:>6} {:>10} {:>8} {:>10} {:>11} {:>10}  {}\n", "level",
                     "relMSE bias", "sig", "FLIP", "lobes", "terms", "rewrite us", "ns/smp", "speed-up", "bake ms",
                     "tex bytes", "verdict");
    for (size_t i = 0; i < t.levels.size(); ++i) {
        const LevelMeasure& l = t.levels[i];
        const LevelVerdict& v = c.verdicts[i];
        std::string bake = l.bake.status == "baked" ? fmt::format("{:.2f}", l.bake.seconds * 1e3)
                           : l.bake.status == "constant"                   ? std::string("constant")
                           : l.bake.status.empty()                         ? std::string("-")
                                                                           : std::string("error");
        if (bake == "error") notes += fmt::format("  bake of {}: {}\n", l.level, l.bake.status);
        std::string verdict = i == c.chosen ? "CHOSEN" : (v.within ? "within" : "over");
        s += fmt::format("  {:<20} {:>12.4g} {:>4} {:>10.4f} {:>5} {:>6} {:>10.2f} {:>8.1f} {:>9.2f}x {:>11} {:>10}  {}\n",
                         l.level, l.relmse_bias, l.bias_significant ? "yes" : "no", l.flip_mean, l.lobes, l.terms,
                         l.simplify_us, l.ns_per_sample, l.speedup, bake, l.bake.texture_bytes, verdict);
    }
    s += notes;
    s += fmt::format("  bound: {} <= {:g}; {}\n", error_metric_name(c.metric), c.max_error, c.reason);
    return s;
}

}  // namespace cl::trade
