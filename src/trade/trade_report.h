#pragma once
// Outputs of `closure-lod trade`: a CSV and a JSON table (one row per material and
// level, plus per-level medians and 95th percentiles), the trade curve as SVG (error
// against cost, each material's levels joined), and a contact sheet PNG in the manner
// of the paper's Figure 1 (the original large, each level smaller beside it, with the
// measured error under each).
#include <string>
#include <vector>

#include "trade/trade.h"

namespace cl::trade {

struct LevelSummary {
    std::string level;
    size_t count = 0;
    double median_relmse_bias = 0, p95_relmse_bias = 0;
    double median_flip = 0, p95_flip = 0;
    double median_speedup = 0, p95_speedup = 0;
};

std::vector<LevelSummary> summarise_levels(const std::vector<MaterialTrade>& all);
std::string trade_csv(const std::vector<MaterialTrade>& all);
std::string trade_json(const std::vector<MaterialTrade>& all, const TradeOptions& opt);
std::string trade_svg(const std::vector<MaterialTrade>& all);
// Returns "" or an error message.
std::string write_contact_sheet(const std::string& png_path, const std::vector<MaterialTrade>& all);

}  // namespace cl::trade
