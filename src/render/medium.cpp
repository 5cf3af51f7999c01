#include "render/medium.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cl::render {
namespace {

float clamp_sigma(float v) { return v > 0 ? std::min(v, Medium::kMaxSigma) : 0.0f; }  // NaN -> 0
Rgb clamp_sigma(Rgb v) { return {clamp_sigma(v.x), clamp_sigma(v.y), clamp_sigma(v.z)}; }

// sigma t without 0 x inf: a channel that does not attenuate has optical depth 0.
float optical_depth(float sigma, float t) { return sigma > 0 ? sigma * t : 0.0f; }

}  // namespace

void Medium::add_absorption(Rgb sigma_a) { sigma_t_ = clamp_sigma(sigma_t_ + clamp_sigma(sigma_a)); }

void Medium::add_scattering(Rgb sigma_s, const Phase& phase) {
    sigma_s = clamp_sigma(sigma_s);
    if (is_black(sigma_s)) return;
    sigma_t_ = clamp_sigma(sigma_t_ + sigma_s);
    sigma_s_ = clamp_sigma(sigma_s_ + sigma_s);
    if (count_ < kMaxPhases) {
        phases_[count_++] = Component{phase, sigma_s, 0.0f};
    } else {
        ++dropped_;
        phases_[count_ - 1].sigma_s = clamp_sigma(phases_[count_ - 1].sigma_s + sigma_s);
    }
    update_selection();
}

void Medium::update_selection() {
    double total = 0;
    for (size_t k = 0; k < count_; ++k) total += double(average(phases_[k].sigma_s));
    for (size_t k = 0; k < count_; ++k)
        phases_[k].select = total > 0 ? float(double(average(phases_[k].sigma_s)) / total) : 0.0f;
}

Rgb Medium::transmittance(float distance) const {
    Rgb T;
    for (int c = 0; c < 3; ++c) T[c] = std::exp(-optical_depth(sigma_t_[c], distance));
    return T;
}

Medium::FreeFlight Medium::sample_distance(float t_surface, float u_channel, float u_distance) const {
    FreeFlight f;
    if (!scatters()) {  // pure absorption: the surface is reached with T exactly
        f.t = t_surface;
        f.weight = transmittance(t_surface);
        return f;
    }
    int channel = std::min(int(u_channel * 3.0f), 2);
    float sigma = sigma_t_[channel];
    // -log(1 - u) with u < 1 is finite; a channel without extinction never scatters.
    float t = sigma > 0 ? -std::log1p(-u_distance) / sigma : std::numeric_limits<float>::infinity();
    f.scattered = t < t_surface;
    f.t = f.scattered ? t : t_surface;
    Rgb T = transmittance(f.t);
    float pdf = 0;
    if (f.scattered) {
        for (int c = 0; c < 3; ++c) pdf += sigma_t_[c] * T[c];
    } else {
        for (int c = 0; c < 3; ++c) pdf += T[c];
    }
    pdf *= 1.0f / 3.0f;
    f.weight = pdf > 0 ? T * (1.0f / pdf) : Rgb(0.0f);
    if (!is_finite(f.weight)) f.weight = Rgb(0.0f);
    return f;
}

Rgb Medium::eval_phase(Vec3 travel, Vec3 wo, float* pdf) const {
    float cos_theta = dot(travel, wo);
    Rgb f(0.0f);
    float p = 0;
    for (size_t k = 0; k < count_; ++k) {
        float v = phases_[k].phase.eval(cos_theta);
        f += phases_[k].sigma_s * v;
        p += phases_[k].select * v;
    }
    *pdf = p;
    return f;
}

bool Medium::sample_phase(Vec3 travel, float u_select, float u1, float u2, Vec3* wo, Rgb* weight, float* pdf) const {
    if (count_ == 0) return false;
    size_t chosen = count_ - 1;
    float acc = 0;
    for (size_t k = 0; k < count_; ++k) {
        acc += phases_[k].select;
        if (u_select < acc) {
            chosen = k;
            break;
        }
    }
    *wo = phase_direction(travel, phases_[chosen].phase.sample_cos(u1), u2);
    Rgb f = eval_phase(travel, *wo, pdf);
    if (!(*pdf > 0) || !std::isfinite(*pdf)) return false;
    *weight = f * (1.0f / *pdf);
    return is_finite(*weight);
}

}  // namespace cl::render
