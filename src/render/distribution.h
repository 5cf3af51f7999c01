#pragma once
// Piecewise-constant 1D and 2D distributions, for sampling environment maps and
// the triangles of area lights. Sampling inverts the CDF by binary search, started
// from a guide table (Chen and Asau 1974): guide_[k] is the entry that u = k/n falls
// in, so the search covers only the entries between two guide points. The result is
// exactly that of a search over the whole CDF.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace cl::render {

class Distribution1D {
public:
    Distribution1D() = default;
    // Weights must be >= 0; an all-zero input becomes uniform so sampling stays defined.
    explicit Distribution1D(const std::vector<float>& weights);
    size_t size() const { return pdf_.size(); }
    double total() const { return total_; }
    // Discrete: returns the index and its probability; `u` is remapped to [0,1) within it.
    size_t sample(float u, float* prob, float* u_remapped = nullptr) const;
    float prob(size_t i) const { return pdf_[i]; }

private:
    std::vector<float> pdf_;   // probability of each entry
    std::vector<double> cdf_;  // size() + 1 entries, cdf_[0] = 0, cdf_.back() = 1
    std::vector<uint32_t> guide_;  // size() + 1 entries: the entry of u = k / size()
    double total_ = 0;
};

// A 2D distribution over a nx x ny grid of cells of the unit square (x fastest).
class Distribution2D {
public:
    Distribution2D() = default;
    Distribution2D(const std::vector<float>& weights, size_t nx, size_t ny);
    // Samples a point of [0,1)^2; returns the density with respect to area on the square.
    void sample(float u1, float u2, float* x, float* y, float* density) const;
    float density(float x, float y) const;
    bool empty() const { return nx_ == 0; }

private:
    size_t nx_ = 0, ny_ = 0;
    Distribution1D rows_;
    std::vector<Distribution1D> cols_;
};

}  // namespace cl::render
