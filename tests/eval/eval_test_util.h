#pragma once
// Helpers shared by the eval tests: evaluate roots of a Material at given inputs.
#include <array>
#include <span>
#include <vector>

#include "algebra/material.h"
#include "eval/evaluator.h"

namespace cl::test {

// out[root][channel][point]
using Outputs = std::vector<std::array<std::vector<float>, 3>>;

inline Outputs run_roots(const eval::Program& p, const eval::Inputs& in, size_t* nonfinite = nullptr) {
    Outputs out(p.root_count());
    std::vector<std::array<float*, 3>> ptr(p.root_count());
    for (size_t r = 0; r < out.size(); ++r)
        for (int c = 0; c < 3; ++c) {
            out[r][c].assign(in.n, -777.0f);
            ptr[r][c] = out[r][c].data();
        }
    eval::Evaluator e;
    e.run(p, in, std::span<float* const[3]>(reinterpret_cast<float* const(*)[3]>(ptr.data()), ptr.size()));
    if (nonfinite) *nonfinite = e.nonfinite_count();
    return out;
}

inline Outputs run_roots(const Material& m, std::vector<TermId> roots, const eval::Inputs& in,
                         const eval::CompileOptions& opt = {}) {
    eval::Program p = eval::Program::compile(m, roots, opt);
    return run_roots(p, in);
}

}  // namespace cl::test
