#pragma once
// The closure of a material, flattened once into a plan the tracer runs per hit.
//
// The plan is the material's closure DAG as nested lists: a node is a list of items,
// an item is an optional weight and either one catalog closure (with its arguments)
// or a layer(top, base) of two nodes. Every weight and argument that is not a
// constant (or the plain shading normal N) becomes a root of ONE compiled evaluator
// program, so a hit costs one evaluator run plus a walk of the plan:
//   Sum     -> the lobes of every item, each weight multiplied in;
//   Scale   -> weight x the closure's lobes;
//   Layer   -> the top's lobes, then the base's lobes weighted by 1 - albedo(top, wi);
//              inside a layer top, dielectric_bsdf and generalized_schlick_bsdf keep
//              their reflection only (their transmission is the base, MaterialX);
//   emission() / uniform_edf -> the hit's emitted radiance.
// Hair closures become fibre lobes (hair_closures.h).
// Volume closures (kind "vdf") add no lobe: they are the medium inside the object,
// gathered by medium() (medium.h states the coefficients).
// Closures the tracer does not model (holdout, debug, ...) contribute nothing and are
// listed in notes().
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "algebra/material.h"
#include "eval/evaluator.h"
#include "render/bsdf.h"
#include "render/medium.h"

namespace cl::render {

// The surface attributes the plan needs at a hit, in world space.
struct ShadingPoint {
    Vec3 P, N, Ng, I;  // I: the incident ray direction (towards the surface)
    Vec3 dPdu, dPdv;
    float u = 0, v = 0;
};

// Per-thread scratch for ClosurePlan::shade (evaluator state and root values).
struct ShadeScratch {
    eval::Evaluator evaluator;
    std::vector<float> values;  // 3 floats per root
    // evaluate_roots over many points: the evaluator's inputs and outputs, one array
    // per channel, and the points it runs at.
    std::vector<float> lanes_in, lanes_out;
    std::vector<uint32_t> lanes_todo;
};

class ClosurePlan {
public:
    // Throws std::runtime_error ("file:line:col: ...") for a non-constant string
    // argument, an unknown distribution name, or an evaluator compile error.
    ClosurePlan(const Material& m, const eval::CompileOptions& opt = {});
    ~ClosurePlan();
    ClosurePlan(ClosurePlan&&) noexcept;
    ClosurePlan& operator=(ClosurePlan&&) noexcept;

    // Fills `bsdf` with the weighted lobes and the emission at `sp`. wi = -sp.I.
    // `roots`: what evaluate_roots gave at sp (the block renderer evaluates the roots of
    // many hits in one batch), or null to evaluate them here; the same bsdf either way.
    void shade(const ShadingPoint& sp, ShadeScratch& scratch, Bsdf& bsdf, const float* roots = nullptr) const;
    // The values shade() reads at a point: root_floats() floats (3 per root; 0 when
    // the plan needs no evaluator, varies() false).
    size_t root_floats() const;
    // The roots at n points in one run of the evaluator (or of the texture shortcut),
    // point i's to out + i * root_floats(): bit for bit what shade() evaluates itself.
    void evaluate_roots(const ShadingPoint* const* sps, size_t n, ShadeScratch& scratch, float* out) const;
    bool may_emit() const;        // the closure has an emission term
    bool may_scatter() const;     // the closure has a lobe
    bool may_pass() const;        // the closure has a transparent lobe (shadow rays may pass)
    bool has_medium() const;      // the closure has volume closures: the object holds a medium
    // The medium of the volume closures at sp (homogeneous: the tracer evaluates it once
    // per object). Empty when has_medium() is false.
    Medium medium(const ShadingPoint& sp, ShadeScratch& scratch) const;
    bool varies() const;          // needs the evaluator per hit
    // The same lobes, weights and emission at every hit (no evaluator, constant
    // weights): only the lobes' frame follows N. fixed_emission() is then the emission
    // at any point, so a light sample needs no shade().
    bool fixed() const;
    Rgb fixed_emission() const;
    // shade() reads the point's u, v, dPdu or dPdv (else World::shading_point may
    // leave them unset).
    bool reads_surface_params() const;
    // shade() reads dPdu or dPdv: a hair closure's fibre frame, or a program that is
    // more than texture(u, v) lookups (reads_texels: u and v are all it reads).
    bool reads_surface_tangents() const;
    bool reads_texels() const;    // its roots are texture(u, v) lookups it serves itself (plan_textures.h)
    const std::vector<std::string>& notes() const;
    size_t nonfinite_count() const;  // non-finite weights or arguments seen (guarded to 0)

    struct Impl;

private:
    std::unique_ptr<Impl> impl_;
};

}  // namespace cl::render
