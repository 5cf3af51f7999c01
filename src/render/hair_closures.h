#pragma once
// The catalog's hair closures as lobes (lobe_hair.h), each with the parametrisation of
// its own definition:
//   chiang_hair_bsdf (MaterialX): per-lobe tints, longitudinal variances nu and logistic
//     scales s given directly (clamped to [1e-3, 1] as MaterialX does), cuticle_angle in
//     [0, 1] with 0.5 = no tilt (alpha = pi cuticle_angle - pi / 2), absorption sigma_a;
//   hair_chiang (Cycles' principled hair, Chiang model): user roughnesses beta_m, beta_n
//     in [0, 1] mapped as Chiang 2016 / pbrt-v3 (v_R = v(coat beta_m), v_TT = v / 4,
//     v_TRT = 4 v; s = sqrt(pi / 8) (0.265 b + 1.194 b^2 + 5.372 b^22)); `coat` is the
//     closure's R-roughness factor (Cycles' m0_roughness, 1 - Coat in the node); alpha
//     the tilt in radians;
//   hair_huang: APPROXIMATED by the Chiang lobe with beta_m = beta_n = roughness, the
//     tilt, eta and the r / tt / trt lobe factors as tints; circular fibres (aspect_ratio
//     is ignored). The plan lists this in its notes;
//   hair_reflection / hair_transmission (Cycles' hair BSDF): the CyclesHairLobe.
// Melanin and colour parametrisations are the shader's business (Cycles'
// node_principled_hair_bsdf.osl turns them into sigma before calling the closure).
//
// The fibre tangent is the closure's own (curve_direction, T) when it is non-zero, else
// the surface's dPdu; h follows from the viewer (lobe_hair.h).
#include <cstdint>
#include <optional>
#include <string_view>

#include "render/lobe.h"

namespace cl::render {

enum class HairClosure : uint8_t { MaterialXChiang, CyclesChiang, CyclesHuang, CyclesReflection, CyclesTransmission };

// The hair closure of a catalog name, if it is one.
std::optional<HairClosure> hair_closure_named(std::string_view name);
// What the tracer approximates for this closure, for the plan's notes (nullptr if exact).
const char* hair_closure_note(HairClosure c);

// A hair closure's arguments in catalog order (a float in .x), and the hit's geometry.
struct HairArgs {
    static constexpr uint32_t kMax = 14;
    Vec3 arg[kMax];
    uint32_t count = 0;
    Vec3 N{0, 0, 1};  // the closure's unit normal argument (or the shading normal)
    Vec3 dPdu;        // the fibre direction when the closure gives none
};

Lobe hair_lobe(HairClosure c, const HairArgs& a);

// The fibre frame: s = the unit tangent, n = the normal made orthogonal to it,
// t = n x s. A zero tangent, or one along the normal, gives Frame(normal).
Frame fibre_frame(Vec3 normal, Vec3 tangent);

// Chiang 2016 / pbrt-v3's maps from a user roughness beta in [0, 1] (clamped to
// [1e-3, 1]) to the longitudinal variance and to the azimuthal logistic scale.
float chiang_variance(float beta_m);
float chiang_logistic_scale(float beta_n);

}  // namespace cl::render
