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
    double median_equal_time_relmse = 0;
    double median_bake_ms = 0, median_texture_kib = 0;  // over the materials (constant levels count 0)
    size_t baked = 0;                                   // materials whose level needed textures
};

std::vector<LevelSummary> summarise_levels(const std::vector<MaterialTrade>& all);
std::string trade_csv(const std::vector<MaterialTrade>& all);
// The per-level summary as a Markdown table (also what the CLI prints).
std::string trade_summary_markdown(const std::vector<MaterialTrade>& all, const TradeOptions& opt);
std::string trade_json(const std::vector<MaterialTrade>& all, const TradeOptions& opt);
std::string trade_svg(const std::vector<MaterialTrade>& all);
// Returns "" or an error message.
std::string write_contact_sheet(const std::string& png_path, const std::vector<MaterialTrade>& all);

}  // namespace cl::trade
