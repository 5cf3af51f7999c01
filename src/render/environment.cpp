#include "render/environment.h"

#include <cmath>

#include "render/sampling.h"

namespace cl::render {

Environment Environment::constant(Rgb radiance) {
    Environment e;
    if (max_comp(radiance) > 0) {
        e.kind_ = Kind::Constant;
        e.constant_ = vmax(radiance, 0.0f);
    }
    return e;
}

Environment Environment::latlong(ImageRgb map, float scale) {
    Environment e;
    if (map.width < 1 || map.height < 2 || !(scale > 0)) return e;
    e.kind_ = Kind::LatLong;
    e.scale_ = scale;
    e.map_ = std::move(map);
    const int w = e.map_.width, h = e.map_.height;
    std::vector<float> lum(size_t(w) * size_t(h));
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) lum[size_t(j) * size_t(w) + size_t(i)] = std::max(0.0f, luminance(e.map_.at(i, j)));
    std::vector<float> weights(size_t(w) * size_t(h - 1));
    for (int j = 0; j + 1 < h; ++j) {
        // Solid angle of the row band (times a constant): cos(theta_j) - cos(theta_j+1).
        float band = std::cos(kPi * j / (h - 1)) - std::cos(kPi * (j + 1) / (h - 1));
        for (int i = 0; i < w; ++i) {
            int i1 = (i + 1) % w;
            float m = 0.25f * (lum[size_t(j) * size_t(w) + size_t(i)] + lum[size_t(j) * size_t(w) + size_t(i1)] +
                               lum[size_t(j + 1) * size_t(w) + size_t(i)] + lum[size_t(j + 1) * size_t(w) + size_t(i1)]);
            weights[size_t(j) * size_t(w) + size_t(i)] = m * std::max(band, 0.0f);
        }
    }
    e.dist_ = Distribution2D(weights, size_t(w), size_t(h - 1));
    return e;
}

Rgb Environment::lookup(float u, float v) const {
    const int w = map_.width, h = map_.height;
    float xc = u * w - 0.5f, yc = v * (h - 1);
    float fi = std::floor(xc);
    int i0 = int(fi);
    float fx = xc - fi;
    int j0 = std::min(int(std::floor(yc)), h - 2);
    float fy = yc - float(j0);
    // u in [0, 1] puts i0 in [-1, w - 1]: the modulo only off that range.
    int i0w = i0 == -1 ? w - 1 : (i0 >= 0 && i0 < w ? i0 : ((i0 % w) + w) % w);
    int i1w = i0w + 1 == w ? 0 : i0w + 1;
    Rgb top = map_.at(i0w, j0) * (1 - fx) + map_.at(i1w, j0) * fx;
    Rgb bottom = map_.at(i0w, j0 + 1) * (1 - fx) + map_.at(i1w, j0 + 1) * fx;
    return vmax((top * (1 - fy) + bottom * fy) * scale_, 0.0f);
}

Rgb Environment::eval(Vec3 d) const {
    if (kind_ == Kind::None) return Rgb(0.0f);
    if (kind_ == Kind::Constant) return constant_;
    float u = std::atan2(d.x, -d.z) * (1.0f / kTwoPi);
    u -= std::floor(u);
    float v = std::acos(std::min(1.0f, std::max(-1.0f, d.y))) * kInvPi;
    return lookup(u, v);
}

Rgb Environment::eval(Vec3 d, float* pdf) const {
    *pdf = 0;
    if (kind_ == Kind::None) return Rgb(0.0f);
    if (kind_ == Kind::Constant) {
        *pdf = 0.25f * kInvPi;
        return constant_;
    }
    // The same expressions as eval(d) and pdf(d), each computed once.
    float ua = std::atan2(d.x, -d.z) * (1.0f / kTwoPi);
    float cy = std::min(1.0f, std::max(-1.0f, d.y));
    float v = std::acos(cy) * kInvPi;
    float x = ua - 0.5f / float(map_.width);
    x -= std::floor(x);
    float st = safe_sqrt(1.0f - cy * cy);
    if (st > 1e-7f) *pdf = dist_.density(x, v) / (2.0f * kPi * kPi * st);
    return lookup(ua - std::floor(ua), v);
}

Rgb Environment::sample(float u1, float u2, Vec3* d, float* pdf) const {
    *pdf = 0;
    if (kind_ == Kind::None) return Rgb(0.0f);
    if (kind_ == Kind::Constant) {
        float z = 1.0f - 2.0f * u1, r = safe_sqrt(1.0f - z * z), phi = kTwoPi * u2;
        *d = Vec3(r * std::cos(phi), z, r * std::sin(phi));
        *pdf = 0.25f * kInvPi;
        return constant_;
    }
    float x, y, density;
    dist_.sample(u1, u2, &x, &y, &density);
    float u = x + 0.5f / float(map_.width);
    float theta = kPi * y, phi = kTwoPi * u;
    float st = std::sin(theta);
    if (!(st > 1e-7f) || !(density > 0)) return Rgb(0.0f);
    *d = Vec3(std::sin(phi) * st, std::cos(theta), -std::cos(phi) * st);
    *pdf = density / (2.0f * kPi * kPi * st);
    return eval(*d);
}

float Environment::pdf(Vec3 d) const {
    if (kind_ == Kind::None) return 0.0f;
    if (kind_ == Kind::Constant) return 0.25f * kInvPi;
    float u = std::atan2(d.x, -d.z) * (1.0f / kTwoPi);
    float x = u - 0.5f / float(map_.width);
    x -= std::floor(x);
    float cy = std::min(1.0f, std::max(-1.0f, d.y));
    float y = std::acos(cy) * kInvPi;
    float st = safe_sqrt(1.0f - cy * cy);
    if (!(st > 1e-7f)) return 0.0f;
    return dist_.density(x, y) / (2.0f * kPi * kPi * st);
}

}  // namespace cl::render
