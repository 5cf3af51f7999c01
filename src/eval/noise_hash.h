#pragma once
// The lattice hash of the noise family (noise.cpp, gabor.cpp): Bob Jenkins' lookup3
// mix and final (public domain), the hash family of OSL's cellnoise and hashnoise.
// The seed (triple channel) is folded into the initial state so that up to three
// keys need only the final mix.
#include <cstdint>

namespace cl::eval::nh {

inline uint32_t rotl(uint32_t x, int k) { return (x << k) | (x >> (32 - k)); }

inline void bjmix(uint32_t& a, uint32_t& b, uint32_t& c) {
    a -= c, a ^= rotl(c, 4), c += b;
    b -= a, b ^= rotl(a, 6), a += c;
    c -= b, c ^= rotl(b, 8), b += a;
    a -= c, a ^= rotl(c, 16), c += b;
    b -= a, b ^= rotl(a, 19), a += c;
    c -= b, c ^= rotl(b, 4), b += a;
}

inline uint32_t bjfinal(uint32_t a, uint32_t b, uint32_t c) {
    c ^= b, c -= rotl(b, 14);
    a ^= c, a -= rotl(c, 11);
    b ^= a, b -= rotl(a, 25);
    c ^= b, c -= rotl(b, 16);
    a ^= c, a -= rotl(c, 4);
    b ^= a, b -= rotl(a, 14);
    c ^= b, c -= rotl(b, 24);
    return c;
}

inline uint32_t init(int nkeys, uint32_t seed) { return 0xdeadbeefu + (uint32_t(nkeys) << 2) + 13u + seed * 0x9e3779b9u; }

inline uint32_t hash1(uint32_t x, uint32_t seed) { uint32_t s = init(1, seed); return bjfinal(s + x, s, s); }
inline uint32_t hash2(uint32_t x, uint32_t y, uint32_t seed) {
    uint32_t s = init(2, seed);
    return bjfinal(s + x, s + y, s);
}
inline uint32_t hash3(uint32_t x, uint32_t y, uint32_t z, uint32_t seed) {
    uint32_t s = init(3, seed);
    return bjfinal(s + x, s + y, s + z);
}
inline uint32_t hash4(uint32_t x, uint32_t y, uint32_t z, uint32_t w, uint32_t seed) {
    uint32_t a = init(4, seed), b = a, c = a;
    a += x, b += y, c += z;
    bjmix(a, b, c);
    return bjfinal(a + w, b, c);
}

inline float bits_to_01(uint32_t h) { return float(h >> 8) * (1.0f / 16777216.0f); }  // [0, 1)

}  // namespace cl::eval::nh
