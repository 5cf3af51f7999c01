#pragma once
// A homogeneous participating medium: the volume closures (kind "vdf") of a material,
// summed into RGB coefficients and a mixture of phase functions.
//
// Semantics (README, "Participating media"): the vdf part of an object's material is
// the medium inside the object; its surface closures are the boundary. Closure weights
// scale coefficients as in Cycles:
//   absorption()                       sigma_a = weight
//   henyey_greenstein, rayleigh,
//   draine, fournier_forand            sigma_s = weight (sigma_t gains the same)
//   anisotropic_vdf(albedo, ext, g)    sigma_t = weight ext, sigma_s = albedo sigma_t
//   medium_vdf(albedo, depth, color,   sigma_t,c = -ln(color_c) / depth per channel
//              g, ior, priority)       (0 at color >= 1 or depth <= 0, capped at
//                                      kMaxSigma), sigma_s = albedo sigma_t, times weight
// Several vdfs sum: sigma_t adds, and the phase is the sigma_s-weighted mixture.
// Coefficients are clamped to [0, kMaxSigma] and albedos to [0, 1], so no extreme
// argument gives a NaN, an Inf or a negative value downstream.
//
// Distances are sampled by the single-sample MIS over channels (a channel chosen
// uniformly, t from its exponential; pdf(t) = mean_c sigma_t,c exp(-sigma_t,c t)), so a
// chromatic medium is sampled without bias and its throughput weight stays bounded.
#include <array>
#include <cstddef>

#include "render/math.h"
#include "render/phase.h"

namespace cl::render {

class Medium {
public:
    static constexpr size_t kMaxPhases = 8;
    static constexpr float kMaxSigma = 1e30f;

    void add_absorption(Rgb sigma_a);
    // Adds scattering of the given coefficient (sigma_t gains it too) with a phase.
    void add_scattering(Rgb sigma_s, const Phase& phase);
    bool empty() const { return is_black(sigma_t_); }
    bool scatters() const { return !is_black(sigma_s_); }
    Rgb sigma_t() const { return sigma_t_; }
    Rgb sigma_s() const { return sigma_s_; }
    size_t phase_count() const { return count_; }
    size_t dropped() const { return dropped_; }  // phases beyond kMaxPhases (their sigma_s is kept)

    Rgb transmittance(float distance) const;

    // The outcome of free-flight sampling along a ray whose next surface is at t_surface
    // (infinite when none): a scattering point at t < t_surface, or the surface. weight
    // is the throughput factor: T(t) / pdf(t) at a scattering point (the phase mixture's
    // sigma_s comes with the phase sample), T(t_surface) / P(no scattering before it) at
    // the surface. A medium that only absorbs never scatters: its weight is T exactly.
    struct FreeFlight {
        bool scattered = false;
        float t = 0;
        Rgb weight{0.0f};
    };
    FreeFlight sample_distance(float t_surface, float u_channel, float u_distance) const;

    // sum_k sigma_s,k p_k(cos(travel, wo)) and the mixture's pdf of wo (per steradian).
    Rgb eval_phase(Vec3 travel, Vec3 wo, float* pdf) const;
    // Samples wo from the mixture (component by average sigma_s); weight = eval / pdf.
    bool sample_phase(Vec3 travel, float u_select, float u1, float u2, Vec3* wo, Rgb* weight, float* pdf) const;

private:
    struct Component {
        Phase phase;
        Rgb sigma_s;
        float select = 0;  // average(sigma_s) / the sum over components
    };
    void update_selection();

    Rgb sigma_t_{0.0f}, sigma_s_{0.0f};
    std::array<Component, kMaxPhases> phases_;
    size_t count_ = 0, dropped_ = 0;
};

}  // namespace cl::render
