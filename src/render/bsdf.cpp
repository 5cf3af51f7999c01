#include "render/bsdf.h"

#include <cfloat>
#include <cmath>
#include <type_traits>

namespace cl::render {

Rgb Bsdf::accepted_weight(Rgb weight) {
    for (int c = 0; c < 3; ++c)
        if (!(weight[c] > 0)) weight[c] = 0.0f;  // negative or NaN
    return saturate(weight);
}

void Bsdf::fill(Entry& e, const LobeModel& model, Rgb weight) {
    e.weight = weight;
    // One visit copies the model (its own size, not the variant's: nothing for diffuse)
    // and reads what the entry records of it.
    const Traits t = visit_model(model, [&e](const auto& m) {
        e.lobe.model.template emplace<std::decay_t<decltype(m)>>(m);
        return traits_of(m);
    });
    e.delta = t.delta;
    e.pass_through = t.pass_through;
    e.side = t.side;
    e.reads = t.reads;
}

void Bsdf::add(const Frame& frame, const LobeModel& model, Rgb weight) {
    weight = accepted_weight(weight);
    if (is_black(weight)) return;
    if (count_ == kMaxLobes) {
        ++dropped;
        return;
    }
    Entry& e = entries_[count_++];
    e.lobe.frame = frame;
    fill(e, model, weight);
}

std::optional<Bsdf::Prepared> Bsdf::prepare_lobe(const LobeModel& model, Rgb weight) {
    weight = accepted_weight(weight);
    if (is_black(weight)) return std::nullopt;
    Prepared p;
    fill(p.entry, model, weight);
    return p;
}

// Conservative: a model not listed here is taken to scatter from any direction, which
// costs at most a wasted evaluation, never energy. Each listed model's albedo() is 0
// where the test in prepare() fails. It can be 0 where the test passes too (refraction
// only, beyond the critical angle of the macro normal, where the tabulated split says
// 0 but rough microfacets still refract some light): the lobe is then sampled as is.
// The same for the random numbers: a model not listed reads all of u. The listed ones
// are checked in tests/render/test_bsdf_sample_reads.cpp (an unread component set to NaN
// changes no sample).
template <class M>
constexpr uint8_t Bsdf::reads_of(const M& m) {
    if constexpr (std::is_same_v<M, DiffuseLobe>) {
        return kReadsUx | kReadsUy;  // cosine hemisphere
    } else if constexpr (std::is_same_v<M, SpecularLobe>) {
        return m.transmit ? kReadsUz : 0;  // u.z chooses reflection or refraction
    } else if constexpr (std::is_same_v<M, TransparentLobe>) {
        return 0;
    } else {
        return kReadsU;
    }
}

template <class M>
constexpr Bsdf::Traits Bsdf::traits_of(const M& m) {
    constexpr bool delta = M::kDelta, pass = std::is_same_v<M, TransparentLobe>;
    const uint8_t reads = reads_of(m);
    if constexpr (std::is_same_v<M, DiffuseLobe> || std::is_same_v<M, OrenNayarLobe> ||
                  std::is_same_v<M, BurleyLobe> || std::is_same_v<M, SheenLobe> || std::is_same_v<M, PhongLobe> ||
                  std::is_same_v<M, WardLobe>) {
        return {delta, pass, Side::Above, reads};
    } else if constexpr (std::is_same_v<M, TranslucentLobe>) {
        return {delta, pass, Side::EitherNonGrazing, reads};
    } else if constexpr (std::is_same_v<M, MicrofacetLobe> || std::is_same_v<M, SpecularLobe>) {
        return {delta, pass, m.transmit ? Side::EitherNonGrazing : Side::Above, reads};
    } else {
        return {delta, pass, Side::Any, reads};
    }
}

Rgb Bsdf::transmittance() const {
    Rgb t(0.0f);
    for (size_t i = 0; i < count_; ++i)
        if (entries_[i].pass_through) t += entries_[i].weight;
    return saturate(t);
}

Rgb Bsdf::albedo(Vec3 wi, size_t first) const {
    Rgb a(0.0f);
    for (size_t i = first; i < count_; ++i) a += entries_[i].weight * entries_[i].lobe.albedo(wi);
    return a;
}

void Bsdf::prepare_mixture(Vec3 wi) {
    total_select_ = 0;
    smooth_prob_ = 0;
    smooth_count_ = 0;
    for (size_t i = 0; i < count_; ++i) {
        Entry& e = entries_[i];
        float s = average(e.weight * e.lobe.albedo(wi));
        e.select = std::isfinite(s) && s > 0 ? s : 0.0f;
        total_select_ += e.select;
        if (!e.delta) ++smooth_count_;
    }
    if (!(total_select_ > 0) || !std::isfinite(total_select_)) {
        total_select_ = 0;
        return;
    }
    float inv = 1.0f / total_select_;
    const bool denormal_total = !std::isfinite(inv);  // 1/total overflows: divide instead
    for (size_t i = 0; i < count_; ++i) {
        entries_[i].select = denormal_total ? entries_[i].select / total_select_ : entries_[i].select * inv;
        if (!entries_[i].delta) smooth_prob_ += entries_[i].select;
    }
}

// One lobe: the mixture loop's single pass. The rough and smooth conductors and
// dielectrics (the env-lit cases) with their model known; the rest after one dispatch.
Rgb Bsdf::eval_lone(Vec3 wi, Vec3 wo, float* pdf) const {
    if (const MicrofacetLobe* m = lone<MicrofacetLobe>()) return eval_one(*m, wi, wo, pdf);
    return eval_one(entries_[0].lobe.model, wi, wo, pdf);
}

bool Bsdf::sample_lone(Vec3 wi, Vec3 u, BsdfSample& s) const {
    if (const MicrofacetLobe* m = lone<MicrofacetLobe>()) return sample_one(*m, wi, u, s);
    if (const SpecularLobe* m = lone<SpecularLobe>()) return sample_one(*m, wi, u, s);
    return sample_one(entries_[0].lobe.model, wi, u, s);
}

Rgb Bsdf::eval_mixture(Vec3 wi, Vec3 wo, float* pdf) const {
    Rgb f(0.0f);
    float p = 0;
    for (size_t i = 0; i < count_; ++i) {
        const Entry& e = entries_[i];
        if (e.delta) continue;
        float lobe_pdf;
        const Rgb value = e.lobe.eval_pdf(wi, wo, &lobe_pdf);
        add_eval(e, value, lobe_pdf, f, p);
    }
    return finish_eval(f, p, pdf);
}

// Two or more lobes here: sample() takes a lone lobe itself.
bool Bsdf::sample_mixture(Vec3 wi, float u_select, Vec3 u, BsdfSample& s) const {
    if (!(total_select_ > 0)) return false;
    size_t pick = count_;
    float acc = 0;
    for (size_t i = 0; i < count_; ++i) {
        if (entries_[i].select <= 0) continue;
        acc += entries_[i].select;
        pick = i;
        if (u_select < acc) break;
    }
    if (pick == count_) return false;
    const Entry& e = entries_[pick];
    LobeSample ls;
    if (!e.lobe.sample(wi, u, ls)) return false;
    take_direction(ls, s);
    if (ls.delta) {
        s.pdf = 0;
        s.weight = saturate(e.weight * ls.weight * (1.0f / e.select));
    } else if (smooth_count_ == 1) {
        // The only smooth lobe: the mixture is that lobe (the others are delta), so its
        // own value and density are the mixture's; no second evaluation.
        s.pdf = e.select * ls.pdf;
        if (!(s.pdf > 0)) return false;
        s.weight = saturate(e.weight * ls.weight * (1.0f / e.select));
    } else {
        Rgb f = eval_mixture(wi, ls.wo, &s.pdf);
        if (!(s.pdf > 0)) return false;
        s.weight = saturate(f * (1.0f / s.pdf));
    }
    return is_finite(s.weight);
}

}  // namespace cl::render
