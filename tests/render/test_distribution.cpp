// The alias tables (area-light triangles, the environment's cells) must draw each entry
// with its probability and never a zero one.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "render/distribution.h"

using namespace cl::render;

// The alias table returns each entry with its probability: u on a fine regular grid
// (K points per slot) reproduces the probabilities to within the grid's resolution,
// zero-weight entries are never returned, and the remapped u stays in [0, 1).
TEST_CASE("alias table: frequencies equal probabilities, zero weights never drawn", "[distribution]") {
    std::mt19937 gen(11);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    std::vector<std::vector<float>> cases;
    cases.push_back({1.0f});
    cases.push_back({0.0f, 0.0f, 1.0f, 0.0f});
    cases.push_back(std::vector<float>(37, 0.0f));  // all zero: uniform
    {
        std::vector<float> sky(512);
        for (size_t i = 0; i < sky.size(); ++i) sky[i] = (i % 97 < 40) ? 0.0f : std::exp(-0.01f * float(i % 97));
        sky[300] = 1e6f;
        cases.push_back(sky);
    }
    {
        std::vector<float> rnd(1000);
        for (float& x : rnd) x = uni(gen) < 0.3f ? 0.0f : uni(gen);
        cases.push_back(rnd);
    }
    for (const auto& w : cases) {
        const size_t n = w.size();
        std::vector<AliasEntry> table(n);
        double sum = build_alias_table(w.data(), n, table.data());
        double expect_sum = 0;
        for (float x : w) expect_sum += x;
        CHECK(sum == Approx(expect_sum));
        const size_t K = 1000, M = n * K;
        std::vector<size_t> count(n, 0);
        bool remap_ok = true, prob_ok = true;
        for (size_t m = 0; m < M; ++m) {
            float u = float((double(m) + 0.5) / double(M)), p, r;
            size_t i = sample_alias_table(table.data(), n, u, &p, &r);
            ++count[i];
            remap_ok = remap_ok && r >= 0.0f && r < 1.0f;
            prob_ok = prob_ok && p == table[i].prob;
        }
        INFO("distribution of " << n << " entries");
        CHECK(remap_ok);
        CHECK(prob_ok);
        double err = 0;
        size_t zero_drawn = 0;
        for (size_t i = 0; i < n; ++i) {
            err += std::fabs(double(count[i]) / double(M) - double(table[i].prob));
            if (expect_sum > 0 && w[i] == 0 && count[i] > 0) ++zero_drawn;
            if (expect_sum > 0) CHECK(table[i].prob == Approx(w[i] / expect_sum).margin(1e-7));
        }
        CHECK(err < 2.0 / double(K));
        CHECK(zero_drawn == 0);
    }
}
