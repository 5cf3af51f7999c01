#pragma once
// The pinhole camera of the reference README 1.1: pixel (0,0) is top-left, film y
// grows downwards, and a film position (x, y) in [0,W] x [0,H] maps to
// d = normalize(f + (2x/W - 1) tx r + (1 - 2y/H) ty u).
#include <cmath>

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

private:
    Vec3 eye_, f_, r_, u_;
    float width_, height_, tx_ = 1, ty_ = 1;
};

}  // namespace cl::render
