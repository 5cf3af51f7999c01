#include "render/distribution.h"

#include <algorithm>
#include <cmath>

namespace cl::render {

double build_alias_table(const float* w, size_t n, AliasEntry* table) {
    if (n == 0) return 0;
    double sum = 0;
    for (size_t i = 0; i < n; ++i) sum += (std::isfinite(w[i]) && w[i] > 0) ? w[i] : 0.0;
    // Scaled probabilities n p_i: "small" entries (< 1) are topped up by "large" ones.
    std::vector<double> scaled(n);
    std::vector<uint32_t> small, large;
    size_t heaviest = 0;
    for (size_t i = 0; i < n; ++i) {
        double wi = (std::isfinite(w[i]) && w[i] > 0) ? w[i] : 0.0;
        double p = sum > 0 ? wi / sum : 1.0 / double(n);
        table[i].prob = float(p);
        scaled[i] = p * double(n);
        (scaled[i] < 1.0 ? small : large).push_back(uint32_t(i));
        if (scaled[i] > scaled[heaviest]) heaviest = i;
    }
    while (!small.empty() && !large.empty()) {
        uint32_t s = small.back(), l = large.back();
        small.pop_back();
        table[s].q = float(scaled[s]);
        table[s].alias = l;
        scaled[l] -= 1.0 - scaled[s];
        if (scaled[l] < 1.0) {
            large.pop_back();
            small.push_back(l);
        }
    }
    // What is left is 1 up to rounding; a zero-weight entry left over by rounding
    // still must never be returned, so it hands everything to the heaviest entry.
    for (uint32_t i : large) table[i].q = 1.0f, table[i].alias = i;
    for (uint32_t i : small) {
        bool zero = table[i].prob == 0;
        table[i].q = zero ? 0.0f : 1.0f;
        table[i].alias = zero ? uint32_t(heaviest) : i;
    }
    for (size_t i = 0; i < n; ++i) table[i].alias_prob = table[table[i].alias].prob;
    return sum;
}

}  // namespace cl::render
