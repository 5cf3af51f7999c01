#pragma once
// The BSDF at one hit: a small fixed-capacity list of weighted lobes (the flattened
// closure), plus the emitted radiance. Lobes are chosen with probability proportional
// to weight x albedo; eval and pdf sum over the non-delta lobes (one-sample MIS over
// the mixture), so every lobe's sampling can be combined with light sampling.
// A single lobe (the common case) is chosen with probability 1 when the viewer is on a
// side it scatters from: no albedo, no selection CDF.
#include <array>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <variant>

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
    // A model and weight as add() would record them, made once where they are the same
    // at every hit (a fixed plan's lobes); adding it is then a copy and the frame, the
    // same entry bit for bit. nullopt where add() would add nothing (a black weight).
    class Prepared;
    static std::optional<Prepared> prepare_lobe(const LobeModel& model, Rgb weight);
    void add(const Frame& frame, const Prepared& lobe);
    size_t size() const { return count_; }
    const Lobe& lobe(size_t i) const { return entries_[i].lobe; }
    Rgb& weight(size_t i) { return entries_[i].weight; }
    Rgb weight(size_t i) const { return entries_[i].weight; }
    // Sum of weight x albedo(wi) over lobes [first, size()).
    Rgb albedo(Vec3 wi, size_t first = 0) const;

    // Computes the selection probabilities for the viewer direction wi. Must precede
    // eval/pdf/sample. Inline for a single lobe (the common case, once per hit).
    void prepare(Vec3 wi) {
        if (count_ == 1)
            prepare_single(wi);
        else
            prepare_mixture(wi);
    }
    bool has_smooth() const { return smooth_prob_ > 0; }  // any non-delta lobe can be picked
    bool empty() const { return total_select_ <= 0; }
    // f |cos_o| summed over non-delta lobes, and the mixture pdf of wo.
    // A lone diffuse lobe (the common case) takes the one-lobe path inline, with its
    // model known: no call, no loop, no dispatch; the same arithmetic. Other lone lobes
    // take it out of line (eval_lone, sample_lone), with the microfacet and specular
    // models known there too.
    Rgb eval(Vec3 wi, Vec3 wo, float* pdf) const {
        if (const DiffuseLobe* d = lone<DiffuseLobe>()) return eval_one(*d, wi, wo, pdf);
        if (count_ == 1) return eval_lone(wi, wo, pdf);
        return eval_mixture(wi, wo, pdf);
    }
    bool sample(Vec3 wi, float u_select, Vec3 u, BsdfSample& s) const {
        if (const DiffuseLobe* d = lone<DiffuseLobe>()) return sample_one(*d, wi, u, s);
        if (count_ == 1) return sample_lone(wi, u, s);
        return sample_mixture(wi, u_select, u, s);
    }
    // Which of sample()'s random numbers it can read: bits of kReadsSelect (u_select)
    // and kReadsUx/Uy/Uz (u's components). A caller may leave the others undrawn (the
    // stream goes on with Rng::skip). A single lobe never reads u_select, and some
    // models read fewer of u than three (a mirror none). After prepare().
    static constexpr uint8_t kReadsSelect = 1, kReadsUx = 2, kReadsUy = 4, kReadsUz = 8;
    static constexpr uint8_t kReadsU = kReadsUx | kReadsUy | kReadsUz, kReadsAll = kReadsSelect | kReadsU;
    uint8_t sample_reads() const { return count_ == 1 ? entries_[0].reads : kReadsAll; }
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
        uint8_t reads = kReadsU;  // the model's sample() reads these of u
    };
    // add()'s weight: negative and NaN channels 0, overflow saturated.
    static Rgb accepted_weight(Rgb weight);
    // Everything add() records in an entry but the frame.
    static void fill(Entry& e, const LobeModel& model, Rgb weight);
    // What add() records of a model, from one visit: delta, pass-through, side.
    struct Traits {
        bool delta, pass_through;
        Side side;
        uint8_t reads;
    };
    template <class M>
    static constexpr Traits traits_of(const M& m);
    template <class M>
    static constexpr uint8_t reads_of(const M& m);
    // One lobe: probability 1 wherever it scatters (any positive probability is
    // unbiased; the albedo would only rescale it to 1).
    void prepare_single(Vec3 wi) {
        Entry& e = entries_[0];
        const float z = dot(wi, e.lobe.frame.n);  // the local z of Frame::to_local
        const bool scatters = e.side == Side::Any || (e.side == Side::Above ? z > 0 : z != 0);
        e.select = scatters ? 1.0f : 0.0f;
        total_select_ = e.select;
        smooth_count_ = e.delta ? 0 : 1;
        smooth_prob_ = e.delta ? 0.0f : e.select;
    }
    // Any other count: selection by weight x albedo.
    void prepare_mixture(Vec3 wi);

    // Overflow of weight x value (huge weights on a sharp peak) saturates at FLT_MAX, so
    // no Inf leaves the BSDF; NaN never arises from finite, non-negative factors.
    static Rgb saturate(Rgb c) {
        for (int i = 0; i < 3; ++i)
            if (!(c[i] <= FLT_MAX)) c[i] = std::isnan(c[i]) ? 0.0f : FLT_MAX;
        return c;
    }
    template <class M>
    const M* lone() const {
        return count_ == 1 ? std::get_if<M>(&entries_[0].lobe.model) : nullptr;
    }
    // One smooth entry's share of eval (value and density of its lobe at wo), and the
    // result from the sums.
    static void add_eval(const Entry& e, Rgb value, float lobe_pdf, Rgb& f, float& p) {
        f += e.weight * value;
        if (e.select > 0) p += e.select * lobe_pdf;
    }
    static Rgb finish_eval(Rgb f, float p, float* pdf) {
        if (pdf) *pdf = std::isfinite(p) ? p : FLT_MAX;
        return saturate(f);
    }
    // eval and sample of the only lobe, whose model is m (a model type, or the
    // LobeModel for any: dispatched).
    template <class M>
    Rgb eval_one(const M& m, Vec3 wi, Vec3 wo, float* pdf) const {
        const Entry& e = entries_[0];
        Rgb f(0.0f);
        float p = 0;
        if (!e.delta) {
            float lobe_pdf;
            const Rgb value = e.lobe.eval_pdf_as(m, wi, wo, &lobe_pdf);
            add_eval(e, value, lobe_pdf, f, p);
        }
        return finish_eval(f, p, pdf);
    }
    template <class M>
    bool sample_one(const M& m, Vec3 wi, Vec3 u, BsdfSample& s) const {
        if (!(total_select_ > 0)) return false;
        // Chosen with probability 1 (prepare): the lobe's sample as is.
        const Entry& e = entries_[0];
        LobeSample ls;
        if (!e.lobe.sample_as(m, wi, u, ls)) return false;
        take_direction(ls, s);
        s.pdf = ls.delta ? 0.0f : ls.pdf;
        if (!ls.delta && !(s.pdf > 0)) return false;
        s.weight = saturate(e.weight * ls.weight);
        return is_finite(s.weight);
    }
    // What a sampled lobe direction carries over unchanged into the mixture's sample.
    static void take_direction(const LobeSample& ls, BsdfSample& s) {
        s.wo = ls.wo;
        s.eta = ls.eta;
        s.delta = ls.delta;
        s.pass_through = ls.pass_through;
    }
    Rgb eval_lone(Vec3 wi, Vec3 wo, float* pdf) const;
    bool sample_lone(Vec3 wi, Vec3 u, BsdfSample& s) const;
    Rgb eval_mixture(Vec3 wi, Vec3 wo, float* pdf) const;
    bool sample_mixture(Vec3 wi, float u_select, Vec3 u, BsdfSample& s) const;
    std::array<Entry, kMaxLobes> entries_;
    size_t count_ = 0;
    float total_select_ = 0, smooth_prob_ = 0;
    size_t smooth_count_ = 0;  // non-delta lobes
};

class Bsdf::Prepared {
    friend class Bsdf;
    Entry entry;
};

inline void Bsdf::add(const Frame& frame, const Prepared& lobe) {
    if (count_ == kMaxLobes) {
        ++dropped;
        return;
    }
    Entry& e = entries_[count_++];
    e = lobe.entry;
    e.lobe.frame = frame;
}

}  // namespace cl::render
