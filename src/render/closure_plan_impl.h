#pragma once
// The inside of a ClosurePlan, shared by the files that build it (closure_plan.cpp),
// turn its surface closures into lobes (plan_lobes.cpp), capture flat plans
// (plan_flat.cpp) and gather its volume closures into a medium (plan_volume.cpp).
#include <atomic>
#include <cmath>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "render/closure_plan.h"
#include "render/hair_closures.h"
#include "render/medium.h"
#include "render/plan_textures.h"

namespace cl::render {

struct ClosurePlan::Impl {
    // Where a weight or argument value comes from at a hit.
    struct ValueRef {
        enum Kind : uint8_t { Const, Root, ShadingN, ShadingNg } kind = Const;
        uint32_t root = 0;
        float c[3] = {0, 0, 0};
    };

    // The closures the tracer models, resolved from catalog names once per plan.
    enum class Model : uint8_t {
        Diffuse, OrenNayar, Translucent, Phong, Ward, OslMicrofacet, Reflection, Refraction, Transparent,
        Emission, UniformEdf, Subsurface, MxOrenNayar, Burley, Dielectric, Conductor, Schlick,
        TranslucentBsdf, SubsurfaceBssrdf, Sheen, SheenOsl, Velvet, MultiGGXAniso, MultiGGXGlass, F82Tint,
        Hair,
        // Volume closures (plan_volume.cpp): no lobe, they make the object's medium.
        AnisotropicVdf, MediumVdf, HenyeyGreenstein, FournierForand, Draine, Rayleigh, Absorption,
        Ignored
    };
    static bool is_volume(Model m) { return m >= Model::AnisotropicVdf && m <= Model::Absorption; }

    struct ClosureItem {
        Model model = Model::Ignored;
        MicrofacetKind dist = MicrofacetKind::GGX;
        HairClosure hair = HairClosure::CyclesChiang;  // which one, for Model::Hair
        uint32_t args_begin = 0, nargs = 0;
    };

    struct Item {
        bool has_weight = false, is_layer = false;
        ValueRef weight;
        ClosureItem c;
        uint32_t top = 0, base = 0;  // node ids of a layer
    };

    struct Node {
        uint32_t begin = 0, count = 0;
    };

    std::vector<Node> nodes;
    std::vector<Item> items;
    std::vector<ValueRef> args;
    std::vector<TermId> roots;
    std::unique_ptr<eval::Program> program;
    std::optional<PlanTextures> textures;  // the program is only texture(u, v) lookups
    uint32_t root_node = 0;
    bool emits = false, scatters = false, passes = false, volumes = false;
    std::vector<std::string> notes;
    mutable std::atomic<size_t> nonfinite{0};

    // ---- building -------------------------------------------------------------------
    const Material* m = nullptr;
    std::unordered_map<TermId, uint32_t> node_of, root_of;

    std::string where(TermId t) const;
    ValueRef value(TermId t);
    MicrofacetKind distribution(TermId t, const std::string& closure);
    ClosureItem closure_item(TermId t);
    uint32_t node(TermId c);

    // ---- shading ----------------------------------------------------------------------
    // The evaluator's output pointers, a triple per root: on the stack for the usual
    // few roots, so that a shade or a batch allocates nothing.
    class RootOutputs {
    public:
        explicit RootOutputs(size_t nroots) : n_(nroots) {
            if (nroots > kInline) {
                heap_.reset(new float* [nroots][3]);
                ptrs_ = heap_.get();
            }
        }
        float** operator[](size_t r) { return ptrs_[r]; }
        std::span<float* const[3]> span() const { return {ptrs_, n_}; }

    private:
        static constexpr size_t kInline = 32;
        size_t n_;
        float* inline_[kInline][3];
        std::unique_ptr<float* [][3]> heap_;
        float* (*ptrs_)[3] = inline_;
    };
    // Scalar roots broadcast, so that a float weight scales all three channels.
    std::vector<uint32_t> scalar_roots;  // the roots with one channel, listed once at build
    void broadcast_scalar_roots(float* values) const {
        for (uint32_t r : scalar_roots) values[3 * r + 1] = values[3 * r + 2] = values[3 * r];
    }
    struct Ctx {
        const ShadingPoint* sp;
        const float* values;
        Vec3 wi;
        Bsdf* bsdf;
    };

    Vec3 get(const ValueRef& r, const Ctx& x) const {
        switch (r.kind) {
            case ValueRef::Const: return {r.c[0], r.c[1], r.c[2]};
            case ValueRef::ShadingN: return x.sp->N;
            case ValueRef::ShadingNg: return x.sp->Ng;
            case ValueRef::Root: {
                const float* v = x.values + 3 * r.root;
                Vec3 out(v[0], v[1], v[2]);
                if (!is_finite(out)) {
                    nonfinite.fetch_add(1, std::memory_order_relaxed);
                    for (int c = 0; c < 3; ++c)
                        if (!std::isfinite(out[c])) out[c] = 0;
                }
                return out;
            }
        }
        return {};
    }
    float getf(const ClosureItem& ci, uint32_t i, const Ctx& x) const {
        return i < ci.nargs ? get(args[ci.args_begin + i], x).x : 0.0f;
    }
    Vec3 getv(const ClosureItem& ci, uint32_t i, const Ctx& x) const {
        return i < ci.nargs ? get(args[ci.args_begin + i], x) : Vec3();
    }
    Vec3 normal_arg(const ClosureItem& ci, uint32_t i, const Ctx& x) const {
        Vec3 n = getv(ci, i, x);
        float l2 = dot(n, n);
        return (l2 > 0 && std::isfinite(l2)) ? n * (1.0f / std::sqrt(l2)) : x.sp->N;
    }

    static float nonneg(float v) { return (v > 0 && std::isfinite(v)) ? v : 0.0f; }

    static Rgb nonneg_rgb(Vec3 v) { return Rgb(nonneg(v.x), nonneg(v.y), nonneg(v.z)); }

    // nonneg_rgb(get(r, x)), with a root's values tested for finiteness once: get()
    // already makes them finite, so each channel then only needs its sign test.
    Rgb nonneg_value(const ValueRef& r, const Ctx& x) const {
        if (r.kind != ValueRef::Root) return nonneg_rgb(get(r, x));
        const float* v = x.values + 3 * r.root;
        const Vec3 out(v[0], v[1], v[2]);
        if (!is_finite(out)) [[unlikely]]
            return nonneg_rgb(get(r, x));  // counts and zeroes them
        auto positive = [](float c) { return c > 0 ? c : 0.0f; };
        return Rgb(positive(out.x), positive(out.y), positive(out.z));
    }

    // A rough or smooth lobe with the given Fresnel, depending on alpha.
    static Lobe surface_lobe(const Frame& f, MicrofacetKind dist, float ax, float ay, const FresnelParams& fr,
                             Rgb rt, Rgb tt, bool reflect, bool transmit);
    // The exact dielectric Fresnel of an IOR argument; 0 (or invalid) means no interface.
    static FresnelParams dielectric_fresnel(float ior);
    // dielectric_bsdf and generalized_schlick_bsdf share (N, U, reflection_tint,
    // transmission_tint, rx, ry, ...); inside a layer top only their reflection remains.
    void add_tinted_surface(const ClosureItem& ci, const FresnelParams& fr, Rgb w, bool in_top, const Ctx& x) const;
    void add_closure(const ClosureItem& ci, Rgb w, bool in_top, const Ctx& x) const;

    // ---- flat plans ------------------------------------------------------------------
    // A root node of closures (no layer) whose arguments are constants and the plain
    // shading normal, used as the lobe normal: each closure always gives the same lobe
    // model and weight factor, and only the frame (from N) and the item weight vary.
    // Those are captured once, so a hit skips the argument decoding of add_closure.
    struct FlatItem {
        bool has_weight = false, has_lobe = false;
        ValueRef weight;
        LobeModel model;
        Rgb factor, emission;  // the lobe's weight and the emission at item weight 1
        bool emits = false;    // emission is not +0 in every channel (walk_flat)
    };
    std::vector<FlatItem> flat;
    bool use_flat = false;

    // ---- fixed plans -----------------------------------------------------------------
    // A flat plan with no evaluator program and constant item weights gives the same
    // lobes, weights and emission at every hit: only the frame follows N. Its lobes and
    // emission are computed once (as walk_flat would, bit for bit), so a hit only
    // frames them (each lobe's Bsdf entry is prepared too: a copy per hit, not add()'s
    // checks and model dispatch), and a light sample reads the emission without shading.
    std::vector<Bsdf::Prepared> fixed_lobes;
    Rgb fixed_emission{0.0f};
    bool fixed = false;
    void build_fixed();
    // Some closure reads u, v, dPdu or dPdv outside the program (hair's fibre frame).
    bool reads_tangents = false;

    // The frame add_closure gives a lobe whose normal argument is N.
    static Frame shading_frame(Vec3 n) {
        float l2 = dot(n, n);
        return Frame((l2 > 0 && std::isfinite(l2)) ? n * (1.0f / std::sqrt(l2)) : n);
    }

    // Runs add_closure at two normals; the item is flat iff it adds the same weight
    // and emission both times with exactly shading_frame(N).
    bool capture_flat(const Item& it, FlatItem& out) const;
    void build_flat();
    // walk() for a flat plan: the same lobes and weights, bit for bit.
    void walk_flat(const Ctx& x) const;
    void walk(uint32_t node_id, Rgb mult, bool in_top, const Ctx& x, int depth) const;

    // ---- volumes ---------------------------------------------------------------------
    // The coefficients and phase of one volume closure at weight w, added to `medium`.
    void add_volume(const ClosureItem& ci, Rgb w, const Ctx& x, Medium& medium) const;
    // Every volume closure under a node, with the product of the weights above it. A
    // layer does not scale its volumes by the top's albedo: a medium is no surface layer
    // (MaterialX puts it under the boundary, layer(bsdf, vdf)).
    void walk_volume(uint32_t node_id, Rgb mult, const Ctx& x, Medium& medium, int depth) const;
};

}  // namespace cl::render
