// Building a ClosurePlan from a material's closure DAG, and shading with it. The plan's
// parts: closure_plan_impl.h (its data), plan_lobes.cpp (surface closures to lobes),
// plan_flat.cpp (flat plans), plan_volume.cpp (volume closures to a medium).
#include "render/closure_plan.h"

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>

#include "render/closure_plan_impl.h"

namespace cl::render {
namespace {

using Model = ClosurePlan::Impl::Model;

const std::unordered_map<std::string, Model>& model_table() {
    static const std::unordered_map<std::string, Model> t = {
        {"diffuse", Model::Diffuse},
        {"oren_nayar", Model::OrenNayar},
        {"translucent", Model::Translucent},
        {"phong", Model::Phong},
        {"ward", Model::Ward},
        {"microfacet", Model::OslMicrofacet},
        {"reflection", Model::Reflection},
        {"refraction", Model::Refraction},
        {"transparent", Model::Transparent},
        {"transparent_bsdf", Model::Transparent},
        {"emission", Model::Emission},
        {"uniform_edf", Model::UniformEdf},
        {"subsurface", Model::Subsurface},
        {"oren_nayar_diffuse_bsdf", Model::MxOrenNayar},
        {"burley_diffuse_bsdf", Model::Burley},
        {"dielectric_bsdf", Model::Dielectric},
        {"conductor_bsdf", Model::Conductor},
        {"generalized_schlick_bsdf", Model::Schlick},
        {"translucent_bsdf", Model::TranslucentBsdf},
        {"subsurface_bssrdf", Model::SubsurfaceBssrdf},
        {"sheen_bsdf", Model::Sheen},
        {"sheen", Model::SheenOsl},
        {"ashikhmin_velvet", Model::Velvet},
        {"microfacet_multi_ggx_aniso", Model::MultiGGXAniso},
        {"microfacet_multi_ggx_glass", Model::MultiGGXGlass},
        {"microfacet_f82_tint", Model::F82Tint},
        {"chiang_hair_bsdf", Model::Hair},
        {"hair_chiang", Model::Hair},
        {"hair_huang", Model::Hair},
        {"hair_reflection", Model::Hair},
        {"hair_transmission", Model::Hair},
        {"anisotropic_vdf", Model::AnisotropicVdf},
        {"medium_vdf", Model::MediumVdf},
        {"henyey_greenstein", Model::HenyeyGreenstein},
        {"fournier_forand", Model::FournierForand},
        {"draine", Model::Draine},
        {"rayleigh", Model::Rayleigh},
        {"absorption", Model::Absorption},
    };
    return t;
}

}  // namespace

std::string ClosurePlan::Impl::where(TermId t) const {
    const SourceLoc& l = m->term(t).loc;
    return l.line ? fmt::format("{}:{}: ", l.line, l.col) : std::string();
}

ClosurePlan::Impl::ValueRef ClosurePlan::Impl::value(TermId t) {
    ValueRef r;
    const Term& term = m->term(t);
    if (term.op == Op::Global && term.global() == GlobalId::N) {
        r.kind = ValueRef::ShadingN;
        return r;
    }
    if (term.op == Op::Global && term.global() == GlobalId::Ng) {
        r.kind = ValueRef::ShadingNg;
        return r;
    }
    if (m->const_value(t, r.c)) return r;
    auto it = root_of.find(t);
    r.kind = ValueRef::Root;
    if (it != root_of.end()) {
        r.root = it->second;
    } else {
        r.root = uint32_t(roots.size());
        root_of.emplace(t, r.root);
        roots.push_back(t);
    }
    return r;
}

MicrofacetKind ClosurePlan::Impl::distribution(TermId t, const std::string& closure) {
    if (!m->is_const(t) || m->term(t).type != Type::String)
        throw std::runtime_error(where(t) + "the distribution of " + closure + " must be a constant string");
    const std::string& s = m->const_str(t);
    if (s == "beckmann") return MicrofacetKind::Beckmann;
    if (s == "ggx" || s == "default" || s == "multi_ggx" || s == "" || s == "GGX") return MicrofacetKind::GGX;
    throw std::runtime_error(where(t) + "unknown microfacet distribution \"" + s + "\" of " + closure +
                             " (expected \"ggx\" or \"beckmann\")");
}

ClosurePlan::Impl::ClosureItem ClosurePlan::Impl::closure_item(TermId t) {
    ClosureItem ci;
    const ClosureDecl& decl = m->closure_decl(uint32_t(m->term(t).ival));
    auto it = model_table().find(decl.name);
    if (it == model_table().end() || decl.has(kOpaque)) {
        std::string note = "closure " + decl.name + " is not traced (contributes black)";
        if (std::find(notes.begin(), notes.end(), note) == notes.end()) notes.push_back(note);
        return ci;
    }
    ci.model = it->second;
    if (ci.model == Model::Hair) {
        ci.hair = *hair_closure_named(decl.name);
        const char* note = hair_closure_note(ci.hair);
        if (note && std::find(notes.begin(), notes.end(), note) == notes.end()) notes.push_back(note);
    }
    auto kids = m->kids(t);
    ci.args_begin = uint32_t(args.size());
    ci.nargs = uint32_t(kids.size());
    // Strings are resolved now; their slots hold a zero constant.
    for (size_t i = 0; i < kids.size(); ++i) {
        if (m->term(kids[i]).type == Type::String) {
            if (i < decl.params.size() && decl.params[i].name == "distribution")
                ci.dist = distribution(kids[i], decl.name);
            args.push_back(ValueRef{});
        } else if (m->term(kids[i]).type == Type::Array || m->term(kids[i]).type == Type::Closure) {
            args.push_back(ValueRef{});
        } else {
            args.push_back(value(kids[i]));
        }
    }
    if (ci.model == Model::Transparent) passes = true;
    if (ci.model == Model::Emission || ci.model == Model::UniformEdf)
        emits = true;
    else if (is_volume(ci.model))
        volumes = true;
    else
        scatters = true;
    return ci;
}

uint32_t ClosurePlan::Impl::node(TermId c) {
    auto found = node_of.find(c);
    if (found != node_of.end()) return found->second;
    std::vector<Item> list;
    for (TermId k : m->summands(c)) {
        auto [w, b] = m->split_scale(k);
        Item item;
        if (w != kNoTerm) {
            item.has_weight = true;
            item.weight = value(w);
        }
        const Term& bt = m->term(b);
        if (bt.op == Op::Layer) {
            item.is_layer = true;
            item.top = node(m->kid(b, 0));
            item.base = node(m->kid(b, 1));
        } else if (bt.op == Op::Closure) {
            item.c = closure_item(b);
            if (item.c.model == Model::Ignored) continue;
        } else {
            continue;
        }
        list.push_back(item);
    }
    Node n{uint32_t(items.size()), uint32_t(list.size())};
    items.insert(items.end(), list.begin(), list.end());
    nodes.push_back(n);
    uint32_t id = uint32_t(nodes.size() - 1);
    node_of.emplace(c, id);
    return id;
}

ClosurePlan::ClosurePlan(const Material& m, const eval::CompileOptions& opt) : impl_(std::make_unique<Impl>()) {
    Impl& p = *impl_;
    p.m = &m;
    if (m.root == kNoTerm) {
        p.nodes.push_back(Impl::Node{});
        p.root_node = 0;
    } else {
        p.root_node = p.node(m.root);
    }
    if (!p.roots.empty()) {
        p.program = std::make_unique<eval::Program>(eval::Program::compile(m, p.roots, opt));
        p.textures = PlanTextures::recognise(*p.program);
        for (size_t r = 0; r < p.roots.size(); ++r)
            if (p.program->root_channels(r) == 1) p.scalar_roots.push_back(uint32_t(r));
    }
    p.build_flat();
    p.build_fixed();
    for (const Impl::Item& it : p.items) p.reads_tangents = p.reads_tangents || it.c.model == Model::Hair;
    p.m = nullptr;
    p.node_of.clear();
    p.root_of.clear();
}

ClosurePlan::~ClosurePlan() = default;
ClosurePlan::ClosurePlan(ClosurePlan&&) noexcept = default;
ClosurePlan& ClosurePlan::operator=(ClosurePlan&&) noexcept = default;

bool ClosurePlan::may_emit() const { return impl_->emits; }
bool ClosurePlan::may_scatter() const { return impl_->scatters; }
bool ClosurePlan::may_pass() const { return impl_->passes; }
bool ClosurePlan::has_medium() const { return impl_->volumes; }
bool ClosurePlan::varies() const { return impl_->program != nullptr; }
bool ClosurePlan::fixed() const { return impl_->fixed; }
Rgb ClosurePlan::fixed_emission() const { return impl_->fixed_emission; }
bool ClosurePlan::reads_surface_params() const { return impl_->program != nullptr || impl_->reads_tangents; }
bool ClosurePlan::reads_surface_tangents() const {
    return impl_->reads_tangents || (impl_->program != nullptr && !impl_->textures);
}
bool ClosurePlan::reads_texels() const { return impl_->textures.has_value(); }
const std::vector<std::string>& ClosurePlan::notes() const { return impl_->notes; }
size_t ClosurePlan::nonfinite_count() const { return impl_->nonfinite.load(); }

namespace {

// The evaluator over the plan's roots at one point; values[3 r + c] for root r.
void run_program(const ClosurePlan::Impl& p, const ShadingPoint& sp, ShadeScratch& scratch) {
    const size_t nroots = p.roots.size();
    eval::Inputs in;
    in.n = 1;
    in.u = &sp.u;
    in.v = &sp.v;
    const Vec3* vecs[6] = {&sp.P, &sp.N, &sp.Ng, &sp.I, &sp.dPdu, &sp.dPdv};
    const float** slots[6] = {in.P, in.N, in.Ng, in.I, in.dPdu, in.dPdv};
    for (int k = 0; k < 6; ++k) {
        slots[k][0] = &vecs[k]->x;
        slots[k][1] = &vecs[k]->y;
        slots[k][2] = &vecs[k]->z;
    }
    // One output pointer triple per root; unused channels point at scratch too.
    ClosurePlan::Impl::RootOutputs ptrs(nroots);
    for (size_t r = 0; r < nroots; ++r)
        for (int c = 0; c < 3; ++c) ptrs[r][c] = &scratch.values[3 * r + size_t(c)];
    scratch.evaluator.run(*p.program, in, ptrs.span());
}

// Every root's value at sp in scratch.values (3 floats per root).
void evaluate_roots_at(const ClosurePlan::Impl& p, const ShadingPoint& sp, ShadeScratch& scratch) {
    if (!p.program) return;
    size_t nroots = p.roots.size();
    scratch.values.assign(3 * nroots, 0.0f);
    if (!p.textures || !p.textures->run(sp.u, sp.v, scratch.values.data())) run_program(p, sp, scratch);
    p.broadcast_scalar_roots(scratch.values.data());
}

}  // namespace

// walk() for a flat plan: the same lobes and weights, bit for bit. Here, beside its
// only caller, and not in plan_flat.cpp with the flattening: it runs at every hit, and
// inlined into shade() (forced: GCC declines on its own) shade() costs 10 % fewer
// instructions on a diffuse scene (callgrind).
// Two exact shortcuts of walk()'s arithmetic: an item weight is nonneg_rgb(value)
// itself, not 1 x that (1 x a finite float is the float); and an item without
// emission (+0 in every channel) adds none: w x +0 = +0 for the finite, non-negative
// w, and emission + +0 is emission unless emission is -0, which it never is: it
// starts at +0 and every term added is a product of non-negative factors (item
// weights and emission() / uniform_edf colours pass nonneg), so no sum is -0.
[[gnu::always_inline]] inline void ClosurePlan::Impl::walk_flat(const Ctx& x) const {
    std::optional<Frame> frame;  // made at the first lobe (no default frame written first)
    for (const FlatItem& f : flat) {
        const Rgb w = f.has_weight ? nonneg_value(f.weight, x) : Rgb(1.0f);
        if (is_black(w)) continue;
        if (f.emits) x.bsdf->emission += w * f.emission;
        if (!f.has_lobe) continue;
        if (!frame) frame.emplace(shading_frame(x.sp->N));
        x.bsdf->add(*frame, f.model, w * f.factor);
    }
}

void ClosurePlan::shade(const ShadingPoint& sp, ShadeScratch& scratch, Bsdf& bsdf, const float* roots) const {
    const Impl& p = *impl_;
    bsdf.clear();
    if (p.fixed) {
        bsdf.emission = p.fixed_emission;
        if (!p.fixed_lobes.empty()) {
            const Frame frame = Impl::shading_frame(sp.N);
            for (const Bsdf::Prepared& l : p.fixed_lobes) bsdf.add(frame, l);
        }
        bsdf.prepare(-sp.I);
        return;
    }
    if (!roots) {
        evaluate_roots_at(p, sp, scratch);
        roots = scratch.values.data();
    }
    Impl::Ctx x{&sp, roots, -sp.I, &bsdf};
    if (p.use_flat)
        p.walk_flat(x);
    else
        p.walk(p.root_node, Rgb(1.0f), false, x, 0);
    bsdf.prepare(x.wi);
}

Medium ClosurePlan::medium(const ShadingPoint& sp, ShadeScratch& scratch) const {
    const Impl& p = *impl_;
    Medium medium;
    if (!p.volumes) return medium;
    evaluate_roots_at(p, sp, scratch);
    Impl::Ctx x{&sp, scratch.values.data(), -sp.I, nullptr};
    p.walk_volume(p.root_node, Rgb(1.0f), x, medium, 0);
    return medium;
}

}  // namespace cl::render
