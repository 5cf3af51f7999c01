#pragma once
// Discrete distributions sampled in O(1) by alias tables: the triangles of area lights
// (world.h) and the cells of environment maps (environment.h).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace cl::render {

// A discrete distribution sampled in O(1) by Walker's alias method (Vose's
// construction): entry k = floor(u n) keeps itself with probability q, else gives its
// alias. One table read per sample, wherever u falls, so a large table costs one
// cache miss instead of a search. Unlike CDF inversion the map from u to entries is
// not monotonic, which only matters to stratified samplers (the tracer's is not).
struct AliasEntry {
    float q = 1;         // probability of keeping this entry
    uint32_t alias = 0;  // the entry given otherwise
    float prob = 0;      // this entry's own probability
    float alias_prob = 0;  // prob of `alias`, read with the entry (no second miss)
};

// Samples the alias table whose entry k is at(k) (an AliasEntry, wherever it is
// stored): returns the chosen entry and its probability; `u` is remapped to [0, 1)
// within the choice.
template <class At>
size_t sample_alias(size_t n, float u, At&& at, float* prob, float* u_remapped) {
    // u n is exact in double (24-bit u, n < 2^29): its fraction is the second choice.
    // Signed conversions (n < 2^63): one instruction each, where size_t's take a
    // branch and a fix-up; the same values.
    const double dn = double(int64_t(n));
    double x = (u > 0 ? double(u) : 0.0) * dn;
    size_t k = x < dn ? size_t(int64_t(x)) : n - 1;
    float f = float(x - double(int64_t(k)));
    f = f < 0x1.fffffep-1f ? f : 0x1.fffffep-1f;  // below 1 after rounding
    const AliasEntry& e = at(k);
    float r;
    size_t i;
    if (f < e.q) {
        i = k, *prob = e.prob, r = f / e.q;
    } else {
        i = e.alias, *prob = e.alias_prob, r = (f - e.q) / (1.0f - e.q);
    }
    *u_remapped = r > 0 ? (r < 0x1.fffffep-1f ? r : 0x1.fffffep-1f) : 0.0f;
    return i;
}

// Fills table[0 .. n) for the weights w[0 .. n) (>= 0; all zero: uniform). Entries of
// zero weight are never returned. Returns the sum of the weights.
double build_alias_table(const float* w, size_t n, AliasEntry* table);
// sample_alias over a plain array.
inline size_t sample_alias_table(const AliasEntry* table, size_t n, float u, float* prob, float* u_remapped) {
    return sample_alias(n, u, [table](size_t k) -> const AliasEntry& { return table[k]; }, prob, u_remapped);
}

}  // namespace cl::render
