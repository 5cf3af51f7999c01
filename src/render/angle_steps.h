#pragma once
// sin and cos of start + step (i + f) for a whole i in [0, n) and f in [0, 1): the
// lat-long environment's angles, a row's or column's own plus a fraction of one step.
// Each step's (sin, cos) is a table entry computed in double at load, the fraction's
// a short Taylor polynomial, joined by the angle-addition formulas: a dozen operations
// instead of a full sincos with its range reduction, as accurate (below 1e-7) while
// the step is at most kMaxStep.
#include <cmath>
#include <cstddef>
#include <vector>

namespace cl::render {

class AngleSteps {
public:
    // Above this step the polynomials below lose accuracy (their first omitted terms are
    // step^7 / 5040 and step^8 / 40320: 1.2e-8 and 3.8e-10 here).
    static constexpr double kMaxStep = 0.25;

    AngleSteps() = default;
    AngleSteps(double start, double step, size_t n) : step_(float(step)), table_(n) {
        for (size_t i = 0; i < n; ++i) {
            const double a = start + step * double(i);
            table_[i] = {float(std::sin(a)), float(std::cos(a))};
        }
    }
    void at(size_t i, float f, float* s, float* c) const {
        const float d = f * step_, d2 = d * d;
        const float sd = d + d * d2 * (-1.0f / 6 + d2 * (1.0f / 120));
        const float cd = 1.0f + d2 * (-0.5f + d2 * (1.0f / 24 + d2 * (-1.0f / 720)));
        const SinCos& t = table_[i];
        *s = t.s * cd + t.c * sd;
        *c = t.c * cd - t.s * sd;
    }

private:
    struct SinCos {
        float s, c;
    };
    float step_ = 0;
    std::vector<SinCos> table_;
};

}  // namespace cl::render
