#pragma once
// Helpers shared by the eval tests: temporary folders, load a shader, evaluate roots
// of a Material at given inputs.
#include <catch2/catch.hpp>

#include <array>
#include <filesystem>
#include <cmath>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <vector>

#include <unistd.h>

#include "algebra/material.h"
#include "eval/evaluator.h"
#include "frontend/frontend.h"

namespace cl::test {

// <tmp>/cl_test_<tag>_<pid>, created on first use and kept for the whole run (one
// per process, so that parallel test runs do not share files).
inline std::filesystem::path process_temp_dir(const std::string& tag) {
    std::filesystem::path p = std::filesystem::temp_directory_path() / ("cl_test_" + tag + "_" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p;
}

// process_temp_dir(tag) / name, emptied: a fresh folder for one test.
inline std::filesystem::path fresh_temp_dir(const std::string& tag, const std::string& name) {
    std::filesystem::path d = process_temp_dir(tag) / name;
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

// Loads a shader file; the test stops there, with the diagnostics, if it does not load.
inline std::unique_ptr<Material> load_shader(const std::filesystem::path& file, SourceManager& sm) {
    Diagnostics diag(sm);
    auto m = load_shader_file(file.string(), sm, diag);
    INFO(diag.format_all());
    REQUIRE(m);
    return m;
}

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

// Random lanes for u, v, P, N and I, uniform in [lo, hi] and drawn in that order from a
// std::mt19937 seeded with seed, with `in` pointing at them: the set-up the lane tests
// share. Not copyable: `in` points into the members.
struct RandomLanes {
    std::vector<float> u, v, P[3], N[3], I[3];
    eval::Inputs in;
    RandomLanes(size_t n, uint32_t seed, float lo, float hi) {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> d(lo, hi);
        auto fill = [&](std::vector<float>& x) {
            x.resize(n);
            for (float& f : x) f = d(rng);
        };
        fill(u), fill(v);
        for (auto* t : {P, N, I})
            for (int c = 0; c < 3; ++c) fill(t[c]);
        in.n = n, in.u = u.data(), in.v = v.data();
        for (int c = 0; c < 3; ++c) in.P[c] = P[c].data(), in.N[c] = N[c].data(), in.I[c] = I[c].data();
    }
    RandomLanes(const RandomLanes&) = delete;
    RandomLanes& operator=(const RandomLanes&) = delete;
};

// Range, mean and standard deviation of a noise function over random points of
// [-width, width]^4: the sweep the noise and gabor range tests share.
struct RangeStats {
    float lo = 1e30f, hi = -1e30f;
    double sum = 0, sum2 = 0;
    size_t n = 0;
    void add(float x) {
        lo = std::min(lo, x), hi = std::max(hi, x);
        sum += x, sum2 += double(x) * x;
        ++n;
    }
    double mean() const { return sum / double(n); }
    double sd() const { return std::sqrt(std::max(0.0, sum2 / double(n) - mean() * mean())); }
};

// f(const float p[4]) -> float, at n points drawn by a std::mt19937 seeded with seed.
template <class F>
RangeStats sample_range(F&& f, size_t n, float width, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(-width, width);
    RangeStats r;
    for (size_t i = 0; i < n; ++i) {
        const float p[4] = {d(rng), d(rng), d(rng), d(rng)};
        r.add(f(p));
    }
    return r;
}

}  // namespace cl::test
