// Empirical glossy lobes: normalised Phong and anisotropic Ward.
#include <cmath>

#include "render/albedo_table.h"
#include "render/lobe.h"
#include "render/sampling.h"

namespace cl::render {

// ---- Phong ----------------------------------------------------------------------------
Rgb PhongLobe::eval(Vec3 wi, Vec3 wo) const {
    if (wi.z <= 0 || wo.z <= 0) return Rgb(0.0f);
    float n = std::max(0.0f, exponent);
    Vec3 r(-wi.x, -wi.y, wi.z);
    float c = dot(r, wo);
    if (c <= 0) return Rgb(0.0f);
    float f = (n + 2.0f) * (0.5f * kInvPi) * std::pow(c, n) * wo.z;
    return Rgb(std::isfinite(f) ? f : 0.0f);
}
float PhongLobe::pdf(Vec3 wi, Vec3 wo) const {
    if (wi.z <= 0 || wo.z <= 0) return 0.0f;
    float n = std::max(0.0f, exponent);
    float c = dot(Vec3(-wi.x, -wi.y, wi.z), wo);
    if (c <= 0) return 0.0f;
    float p = (n + 1.0f) * (0.5f * kInvPi) * std::pow(c, n);
    return std::isfinite(p) ? p : 0.0f;
}
bool PhongLobe::sample(Vec3 wi, Vec3 u, LobeSample& s) const {
    if (wi.z <= 0) return false;
    float n = std::max(0.0f, exponent);
    Frame around_r(Vec3(-wi.x, -wi.y, wi.z));
    s.wo = around_r.to_world(sample_power_cosine(n, u.x, u.y));
    if (s.wo.z <= 0) return false;
    return finish_smooth_sample(*this, wi, s);
}
Rgb PhongLobe::albedo(Vec3 wi) const {
    if (wi.z <= 0) return Rgb(0.0f);
    float p = std::log1p(std::max(0.0f, exponent)) / std::log1p(1e4f);
    return Rgb(tabulated_albedo(AlbedoTableId::Phong, wi.z, clamp01(p)));
}

// ---- Ward ----------------------------------------------------------------------------
namespace {
float ward_exponent(Vec3 h, float ax, float ay) {
    return -((h.x * h.x) / (ax * ax) + (h.y * h.y) / (ay * ay)) / (h.z * h.z);
}
}  // namespace

Rgb WardLobe::eval(Vec3 wi, Vec3 wo) const {
    if (wi.z <= 0 || wo.z <= 0) return Rgb(0.0f);
    float x = std::max(ax, 1e-4f), y = std::max(ay, 1e-4f);
    Vec3 h = normalize(wi + wo);
    float f = std::exp(ward_exponent(h, x, y)) / (4.0f * kPi * x * y * std::sqrt(wi.z * wo.z)) * wo.z;
    return Rgb(std::isfinite(f) ? f : 0.0f);
}
float WardLobe::pdf(Vec3 wi, Vec3 wo) const {
    if (wi.z <= 0 || wo.z <= 0) return 0.0f;
    float x = std::max(ax, 1e-4f), y = std::max(ay, 1e-4f);
    Vec3 h = normalize(wi + wo);
    float pdf_h = std::exp(ward_exponent(h, x, y)) / (kPi * x * y * h.z * h.z * h.z);
    float p = pdf_h / (4.0f * dot(wo, h));
    return std::isfinite(p) ? p : 0.0f;
}
bool WardLobe::sample(Vec3 wi, Vec3 u, LobeSample& s) const {
    if (wi.z <= 0) return false;
    float x = std::max(ax, 1e-4f), y = std::max(ay, 1e-4f);
    // Walter 2005: phi from the elliptical azimuth, then tan^2(theta_h).
    float phi = std::atan2(y * std::sin(kTwoPi * u.y), x * std::cos(kTwoPi * u.y));
    float cp = std::cos(phi), sp = std::sin(phi);
    float tan2 = -std::log(std::max(1.0f - u.x, 1e-30f)) / (cp * cp / (x * x) + sp * sp / (y * y));
    float ch = 1.0f / std::sqrt(1.0f + tan2), sh = ch * std::sqrt(tan2);
    Vec3 h(sh * cp, sh * sp, ch);
    s.wo = reflect(wi, h);
    if (s.wo.z <= 0) return false;
    return finish_smooth_sample(*this, wi, s);
}
Rgb WardLobe::albedo(Vec3 wi) const {
    if (wi.z <= 0) return Rgb(0.0f);
    return Rgb(tabulated_albedo(AlbedoTableId::Ward, wi.z, std::sqrt(clamp01(std::sqrt(ax * ay)))));
}

}  // namespace cl::render
