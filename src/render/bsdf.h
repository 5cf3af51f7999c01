#pragma once
// The BSDF at one hit: a small fixed-capacity list of weighted lobes (the flattened
// closure), plus the emitted radiance. Lobes are chosen with probability proportional
// to weight x albedo; eval and pdf sum over the non-delta lobes (one-sample MIS over
// the mixture), so every lobe's sampling can be combined with light sampling.
// A single lobe (the common case) is chosen with probability 1 when the viewer is on a
// side it scatters from: no albedo, no selection CDF.
#include <array>
#include <cstddef>

#include "render/lobe.h"

namespace cl::render {

struct BsdfSample {
    Vec3 wo;
    Rgb weight;        // f |cos| / pdf of the mixture (delta: the lobe's weight / select prob)
    float pdf = 0;     // mixture density (0 for delta)
    float eta = 1;
    bool delta = false;
    bool pass_through = false;  // a transparent lobe was sampled (see TransparentLobe)
};

class Bsdf {
public:
    static constexpr size_t kMaxLobes = 16;

    void clear() {
        count_ = 0;
        emission = Rgb(0.0f);
        dropped = 0;
    }
    // Adds a lobe; weights with a negative or non-finite channel are clamped to 0 there.
    void add(const Lobe& lobe, Rgb weight) { add(lobe.frame, lobe.model, weight); }
    // The same, built in place from its frame and model (no temporary Lobe).
    void add(const Frame& frame, const LobeModel& model, Rgb weight);
    size_t size() const { return count_; }
    const Lobe& lobe(size_t i) const { return entries_[i].lobe; }
    Rgb& weight(size_t i) { return entries_[i].weight; }
    Rgb weight(size_t i) const { return entries_[i].weight; }
    // Sum of weight x albedo(wi) over lobes [first, size()).
    Rgb albedo(Vec3 wi, size_t first = 0) const;

    // Computes the selection probabilities for the viewer direction wi. Must precede
    // eval/pdf/sample.
    void prepare(Vec3 wi);
    bool has_smooth() const { return smooth_prob_ > 0; }  // any non-delta lobe can be picked
    bool empty() const { return total_select_ <= 0; }
    // f |cos_o| summed over non-delta lobes, and the mixture pdf of wo.
    Rgb eval(Vec3 wi, Vec3 wo, float* pdf) const;
    bool sample(Vec3 wi, float u_select, Vec3 u, BsdfSample& s) const;
    // Summed weight of the transparent lobes: what a shadow ray lets through here.
    Rgb transmittance() const;

    Rgb emission;        // radiance emitted towards the front side (one-sided, README 1.5)
    size_t dropped = 0;  // lobes beyond kMaxLobes

private:
    // From which side of the lobe's normal a viewer direction can scatter at all (its
    // albedo is 0 elsewhere): what a single lobe's selection needs instead of the albedo.
    enum class Side : uint8_t { Above, EitherNonGrazing, Any };
    struct Entry {
        Lobe lobe;
        Rgb weight;
        float select = 0;  // probability of being chosen
        bool delta = false;
        bool pass_through = false;
        Side side = Side::Any;
    };
    // What add() records of a model, from one visit: delta, pass-through, side.
    struct Traits {
        bool delta, pass_through;
        Side side;
    };
    template <class M>
    static constexpr Traits traits_of(const M& m);
    std::array<Entry, kMaxLobes> entries_;
    size_t count_ = 0;
    float total_select_ = 0, smooth_prob_ = 0;
    size_t smooth_count_ = 0;  // non-delta lobes
};

}  // namespace cl::render
