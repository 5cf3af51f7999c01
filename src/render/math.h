#pragma once
// Small vector maths for the tracer: a float triple used for points, directions and
// RGB values, an orthonormal frame, and the constants the lobes need.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace cl::render {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kInvPi = 0.31830988618379067154f;
constexpr float kTwoPi = 6.28318530717958647692f;

struct Vec3 {
    float x = 0, y = 0, z = 0;
    constexpr Vec3() = default;
    constexpr Vec3(float a, float b, float c) : x(a), y(b), z(c) {}
    constexpr explicit Vec3(float s) : x(s), y(s), z(s) {}
    float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};
using Rgb = Vec3;  // linear RGB radiance, weights and albedos

constexpr Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(Vec3 a, Vec3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
constexpr Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
constexpr Vec3 operator*(float s, Vec3 a) { return {a.x * s, a.y * s, a.z * s}; }
constexpr Vec3 operator/(Vec3 a, float s) { return a * (1.0f / s); }
inline Vec3& operator+=(Vec3& a, Vec3 b) { return a = a + b; }
inline Vec3& operator*=(Vec3& a, Vec3 b) { return a = a * b; }
inline Vec3& operator*=(Vec3& a, float s) { return a = a * s; }

constexpr float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(Vec3 a, Vec3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(Vec3 a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalize(Vec3 a) {
    float l2 = dot(a, a);
    return l2 > 0 ? a * (1.0f / std::sqrt(l2)) : Vec3(0, 0, 1);
}
inline float max_comp(Vec3 a) { return std::max(a.x, std::max(a.y, a.z)); }
inline float min_comp(Vec3 a) { return std::min(a.x, std::min(a.y, a.z)); }
inline float luminance(Rgb c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }
inline float average(Rgb c) { return (c.x + c.y + c.z) * (1.0f / 3.0f); }
inline bool is_black(Rgb c) { return c.x == 0 && c.y == 0 && c.z == 0; }
inline bool is_finite(Vec3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }
inline Vec3 vmax(Vec3 a, float s) { return {std::max(a.x, s), std::max(a.y, s), std::max(a.z, s)}; }
inline Vec3 vmin(Vec3 a, float s) { return {std::min(a.x, s), std::min(a.y, s), std::min(a.z, s)}; }
inline float clamp01(float x) { return std::min(1.0f, std::max(0.0f, x)); }
inline float safe_sqrt(float x) { return std::sqrt(std::max(0.0f, x)); }
// floor(x) for every float (the same value; -0 gives +0). Without SSE4.1's roundss,
// std::floor is a call into libm; this is a conversion, a compare and a select.
inline float floor_exact(float x) {
    if (!(std::fabs(x) < 8388608.0f)) return x;  // 2^23: already an integer (or NaN, Inf)
    const float t = float(int(x));
    return t > x ? t - 1.0f : t;
}
inline Vec3 reflect(Vec3 w, Vec3 n) { return 2.0f * dot(w, n) * n - w; }  // w points away

// Orthonormal frame around n (Duff et al. 2017, branchless and continuous except at z=-1).
struct Frame {
    Vec3 s, t, n;
    Frame() : s(1, 0, 0), t(0, 1, 0), n(0, 0, 1) {}
    explicit Frame(Vec3 nn) : n(nn) {
        float sign = std::copysign(1.0f, n.z);
        float a = -1.0f / (sign + n.z);
        float b = n.x * n.y * a;
        s = Vec3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
        t = Vec3(b, sign + n.y * n.y * a, -n.y);
    }
    // A frame whose s axis follows the tangent `u` projected onto the plane of n; falls
    // back to the default frame when u is (nearly) parallel to n or zero.
    Frame(Vec3 nn, Vec3 u) : Frame(nn) {
        Vec3 p = u - dot(u, n) * n;
        float l2 = dot(p, p);
        if (l2 > 1e-12f) {
            s = p * (1.0f / std::sqrt(l2));
            t = cross(n, s);
        }
    }
    Vec3 to_local(Vec3 v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
    Vec3 to_world(Vec3 v) const { return s * v.x + t * v.y + n * v.z; }
};

}  // namespace cl::render
