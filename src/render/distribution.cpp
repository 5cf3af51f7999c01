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

Distribution2D::Distribution2D(const std::vector<float>& weights, size_t nx, size_t ny) : nx_(nx), ny_(ny) {
    std::vector<float> row_sums(ny);
    cols_.reserve(ny);
    for (size_t j = 0; j < ny; ++j) {
        std::vector<float> row(weights.begin() + long(j * nx), weights.begin() + long((j + 1) * nx));
        cols_.emplace_back(row);
        row_sums[j] = float(cols_.back().total());
    }
    rows_ = Distribution1D(row_sums);
}

void Distribution2D::sample(float u1, float u2, float* x, float* y, float* density) const {
    float prow, pcol, ry, rx;
    size_t j = rows_.sample(u2, &prow, &ry);
    size_t i = cols_[j].sample(u1, &pcol, &rx);
    *x = (float(i) + rx) / float(nx_);
    *y = (float(j) + ry) / float(ny_);
    *density = prow * pcol * float(nx_ * ny_);
}

float Distribution2D::density(float x, float y) const {
    size_t i = std::min(size_t(std::max(0.0f, x) * float(nx_)), nx_ - 1);
    size_t j = std::min(size_t(std::max(0.0f, y) * float(ny_)), ny_ - 1);
    return rows_.prob(j) * cols_[j].prob(i) * float(nx_ * ny_);
}

}  // namespace cl::render
