#include "render/distribution.h"

#include <algorithm>
#include <cmath>

namespace cl::render {

Distribution1D::Distribution1D(const std::vector<float>& weights) : pdf_(weights.size()), cdf_(weights.size() + 1) {
    double sum = 0;
    for (float w : weights) sum += (std::isfinite(w) && w > 0) ? w : 0.0;
    total_ = sum;
    cdf_[0] = 0;
    for (size_t i = 0; i < weights.size(); ++i) {
        double w = (std::isfinite(weights[i]) && weights[i] > 0) ? weights[i] : 0.0;
        double p = sum > 0 ? w / sum : 1.0 / double(weights.size());
        pdf_[i] = float(p);
        cdf_[i + 1] = cdf_[i] + p;
    }
    if (!weights.empty()) cdf_.back() = 1.0;
    // The guide: the entry found for u = k/n, by the same search sample() uses.
    const size_t n = pdf_.size();
    guide_.resize(n + 1);
    for (size_t k = 0; k <= n; ++k) {
        auto it = std::upper_bound(cdf_.begin() + 1, cdf_.end(), double(k) / double(std::max<size_t>(n, 1)));
        guide_[k] = uint32_t(std::min<size_t>(size_t(it - cdf_.begin()) - 1, n ? n - 1 : 0));
    }
}

size_t Distribution1D::sample(float u, float* prob, float* u_remapped) const {
    // First entry whose cdf upper bound exceeds u; skips zero-probability entries.
    // u*n is exact in double (24-bit u, n < 2^29), so u lies between guide points k
    // and k+1 up to the rounding of k/n in the guide; a bracket that misses the entry
    // (cdf values within that rounding) falls back to the whole CDF.
    const size_t n = pdf_.size();
    size_t k = std::min(size_t(std::max(0.0, double(u) * double(n))), n - 1);
    size_t lo = guide_[k], hi = std::min<size_t>(guide_[k + 1] + 1, n - 1);
    const auto last = cdf_.begin() + long(hi) + 2;
    auto it = std::upper_bound(cdf_.begin() + long(lo) + 1, last, double(u));
    // The bracket holds the answer iff cdf[lo] <= u and some entry in it exceeds u;
    // otherwise (and for NaN) the whole CDF is searched, as before.
    if (it == last || (lo > 0 && cdf_[lo] > double(u))) it = std::upper_bound(cdf_.begin() + 1, cdf_.end(), double(u));
    size_t i = std::min<size_t>(size_t(it - cdf_.begin()) - 1, n - 1);
    while (pdf_[i] == 0 && i + 1 < pdf_.size()) ++i;
    *prob = pdf_[i];
    if (u_remapped) {
        double r = pdf_[i] > 0 ? (double(u) - cdf_[i]) / double(pdf_[i]) : 0.5;
        *u_remapped = float(std::clamp(r, 0.0, 0.99999994));
    }
    return i;
}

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
