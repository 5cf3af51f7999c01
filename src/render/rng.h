#pragma once
// The tracer's random numbers: PCG32 (O'Neill 2014), seeded per pixel so that an image
// does not depend on how pixels are spread over threads.
#include <cstdint>

namespace cl::render {

// A 64-bit mix (splitmix64 finaliser) used to derive independent seeds from indices.
inline uint64_t mix64(uint64_t x) {
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ull;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebull;
    x ^= x >> 31;
    return x;
}

class Rng {
public:
    Rng() { seed(0, 0); }
    Rng(uint64_t seed_value, uint64_t stream) { seed(seed_value, stream); }
    // A generator for pixel `index` of a render with `seed`: distinct streams per pixel.
    static Rng for_pixel(uint64_t render_seed, uint64_t index) {
        return Rng(mix64(render_seed * 0x9e3779b97f4a7c15ull + index), mix64(index ^ render_seed));
    }
    void seed(uint64_t seed_value, uint64_t stream) {
        state_ = 0;
        inc_ = (stream << 1u) | 1u;
        next_u32();
        state_ += seed_value;
        next_u32();
    }
    uint32_t next_u32() {
        uint64_t old = state_;
        state_ = old * kMul + inc_;
        uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
        uint32_t rot = uint32_t(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
    }
    // Uniform in [0, 1): 24 random mantissa bits, so 1.0 is never returned.
    float next() { return float(next_u32() >> 8) * 0x1p-24f; }
    // The state after n more draws, without their outputs: state <- A^n state + (A^(n-1)
    // + ... + A + 1) inc (mod 2^64), the same bits as n calls of next(). For draws whose
    // values nothing reads (a mirror's direction uses no random number).
    template <int N>
    void skip() {
        static_assert(N >= 0);
        constexpr Jump j = jump(N);
        state_ = state_ * j.mul + inc_ * j.add;
    }

private:
    static constexpr uint64_t kMul = 6364136223846793005ull;
    struct Jump {
        uint64_t mul, add;
    };
    static constexpr Jump jump(int n) {
        Jump j{1, 0};
        for (int i = 0; i < n; ++i) j = {j.mul * kMul, j.add * kMul + 1};
        return j;
    }

    uint64_t state_ = 0, inc_ = 1;
};

}  // namespace cl::render
