#pragma once
// The pinhole camera of the reference README 1.1: pixel (0,0) is top-left, film y
// grows downwards, and a film position (x, y) in [0,W] x [0,H] maps to
// d = normalize(f + (2x/W - 1) tx r + (1 - 2y/H) ty u).
#include <cmath>
#include <experimental/simd>

#include "render/math.h"
#include "render/scene.h"

namespace cl::render {

class Camera {
public:
    Camera(const CameraDesc& c, int width, int height) : eye_(c.eye), width_(float(width)), height_(float(height)) {
        f_ = normalize(c.look_at - c.eye);
        r_ = normalize(cross(f_, c.up));
        u_ = cross(r_, f_);
        tx_ = std::tan(0.5f * c.fov_x_deg * kPi / 180.0f);
        ty_ = tx_ * height_ / width_;
    }
    Vec3 eye() const { return eye_; }
    Vec3 direction(float x, float y) const {
        return normalize(f_ + r_ * ((2.0f * x / width_ - 1.0f) * tx_) + u_ * ((1.0f - 2.0f * y / height_) * ty_));
    }
    // direction(x[k], y[k]) for k < n, bit for bit, several at once in SIMD registers.
    void directions(const float* x, const float* y, int n, Vec3* out) const {
        using V = std::experimental::native_simd<float>;
        constexpr int kWidth = int(V::size());
        int k = 0;
        for (; k + kWidth <= n; k += kWidth) {
            const V xs(x + k, std::experimental::element_aligned), ys(y + k, std::experimental::element_aligned);
            // direction()'s operations in its order (no contraction: the same floats).
            const V a = (V(2.0f) * xs / V(width_) - V(1.0f)) * V(tx_);
            const V b = (V(1.0f) - V(2.0f) * ys / V(height_)) * V(ty_);
            V dx = V(f_.x) + V(r_.x) * a + V(u_.x) * b;
            V dy = V(f_.y) + V(r_.y) * a + V(u_.y) * b;
            V dz = V(f_.z) + V(r_.z) * a + V(u_.z) * b;
            const V l2 = dx * dx + dy * dy + dz * dz;
            const V inv = V(1.0f) / std::experimental::sqrt(l2);
            const auto zero = !(l2 > V(0.0f));  // normalize()'s fallback (0, 0, 1)
            dx *= inv, dy *= inv, dz *= inv;
            std::experimental::where(zero, dx) = V(0.0f);
            std::experimental::where(zero, dy) = V(0.0f);
            std::experimental::where(zero, dz) = V(1.0f);
            for (int j = 0; j < kWidth; ++j) out[k + j] = Vec3(dx[j], dy[j], dz[j]);
        }
        for (; k < n; ++k) out[k] = direction(x[k], y[k]);
    }

private:
    Vec3 eye_, f_, r_, u_;
    float width_, height_, tx_ = 1, ty_ = 1;
};

}  // namespace cl::render
