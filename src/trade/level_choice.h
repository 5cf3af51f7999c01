#pragma once
// Choosing the LOD level a scene requires: the cheapest level of a measured trade
// (trade.h) whose error in that scene is within a bound, with the reasons.
#include <string>
#include <vector>

#include "trade/trade.h"

namespace cl::trade {

// Which measured error the bound applies to.
enum class ErrorMetric {
    RelmseBias,  // noise-free relMSE against the reference (Monte Carlo noise separated)
    Flip,        // HDR-FLIP mean against the reference (includes the noise floor)
};
// "relmse_bias" / "flip"; false for anything else.
bool error_metric_from_name(const std::string& name, ErrorMetric& metric);
const char* error_metric_name(ErrorMetric metric);

// What "cheapest" means.
enum class CostOrder {
    Chain,    // the LOD sequence order: each level is a rewrite to a smaller normal form
    Shading,  // measured ns per sample in the tracer (noisy on a loaded machine)
};
bool cost_order_from_name(const std::string& name, CostOrder& order);
const char* cost_order_name(CostOrder order);

struct LevelVerdict {
    std::string level;
    double error = 0;        // the chosen metric
    double cost = 0;         // rank in the chain or ns per sample
    bool within = false;     // error <= bound (the original always is: it is the reference)
};

struct LevelChoice {
    size_t chosen = 0;  // index into MaterialTrade::levels (0: the original)
    ErrorMetric metric = ErrorMetric::RelmseBias;
    CostOrder order = CostOrder::Chain;
    double max_error = 0;
    std::vector<LevelVerdict> verdicts;  // one per level, in the trade's order
    std::string reason;                  // one sentence: why this level
};

// Requires t.ok. Among the levels within the bound, the one of lowest cost; ties
// go to the later (simpler) level in the chain.
LevelChoice choose_level(const MaterialTrade& t, double max_error, ErrorMetric metric, CostOrder order);

// A table of every level (error, significance, cost columns, bake) and the choice.
std::string format_choice(const MaterialTrade& t, const LevelChoice& c);

}  // namespace cl::trade
