#include "render/closure_plan.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>

#include "render/hair_closures.h"
#include "render/plan_textures.h"

namespace cl::render {
namespace {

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
    Hair, Ignored
};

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
    };
    return t;
}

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

}  // namespace

struct ClosurePlan::Impl {
    std::vector<Node> nodes;
    std::vector<Item> items;
    std::vector<ValueRef> args;
    std::vector<TermId> roots;
    std::unique_ptr<eval::Program> program;
    std::optional<PlanTextures> textures;  // the program is only texture(u, v) lookups
    uint32_t root_node = 0;
    bool emits = false, scatters = false, passes = false;
    std::vector<std::string> notes;
    mutable std::atomic<size_t> nonfinite{0};

    // ---- building -------------------------------------------------------------------
    const Material* m = nullptr;
    std::unordered_map<TermId, uint32_t> node_of, root_of;

    std::string where(TermId t) const {
        const SourceLoc& l = m->term(t).loc;
        return l.line ? fmt::format("{}:{}: ", l.line, l.col) : std::string();
    }

    ValueRef value(TermId t) {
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

    MicrofacetKind distribution(TermId t, const std::string& closure) {
        if (!m->is_const(t) || m->term(t).type != Type::String)
            throw std::runtime_error(where(t) + "the distribution of " + closure + " must be a constant string");
        const std::string& s = m->const_str(t);
        if (s == "beckmann") return MicrofacetKind::Beckmann;
        if (s == "ggx" || s == "default" || s == "multi_ggx" || s == "" || s == "GGX") return MicrofacetKind::GGX;
        throw std::runtime_error(where(t) + "unknown microfacet distribution \"" + s + "\" of " + closure +
                                 " (expected \"ggx\" or \"beckmann\")");
    }

    ClosureItem closure_item(TermId t) {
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
        else
            scatters = true;
        return ci;
    }

    uint32_t node(TermId c) {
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

    // ---- shading ----------------------------------------------------------------------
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

    // A rough or smooth lobe with the given Fresnel, depending on alpha.
    static Lobe surface_lobe(const Frame& f, MicrofacetKind dist, float ax, float ay, const FresnelParams& fr,
                             Rgb rt, Rgb tt, bool reflect, bool transmit) {
        ax = nonneg(ax);
        ay = nonneg(ay);
        // A dielectric of (nearly) unit IOR does not bend light: its smooth limit is exact.
        bool unit_ior = transmit && fr.mode == FresnelMode::Dielectric && std::fabs(fr.eta - 1.0f) < 1e-3f;
        if (std::max(ax, ay) < kDeltaAlpha || unit_ior) {
            SpecularLobe s;
            s.fresnel = fr;
            s.refl_tint = rt;
            s.trans_tint = tt;
            s.reflect = reflect;
            s.transmit = transmit;
            return Lobe{f, s};
        }
        MicrofacetLobe mfl;
        mfl.mf = Microfacet(dist, std::max(ax, kDeltaAlpha), std::max(ay, kDeltaAlpha));
        mfl.fresnel = fr;
        mfl.refl_tint = rt;
        mfl.trans_tint = tt;
        mfl.reflect = reflect;
        mfl.transmit = transmit;
        return Lobe{f, mfl};
    }

    static Rgb nonneg_rgb(Vec3 v) { return Rgb(nonneg(v.x), nonneg(v.y), nonneg(v.z)); }

    // The exact dielectric Fresnel of an IOR argument; 0 (or invalid) means no interface.
    static FresnelParams dielectric_fresnel(float ior) {
        FresnelParams fr;
        fr.mode = FresnelMode::Dielectric;
        fr.eta = nonneg(ior);
        if (fr.eta == 0) fr.eta = 1.0f;
        return fr;
    }

    // dielectric_bsdf and generalized_schlick_bsdf share (N, U, reflection_tint,
    // transmission_tint, rx, ry, ...); inside a layer top only their reflection remains.
    void add_tinted_surface(const ClosureItem& ci, const FresnelParams& fr, Rgb w, bool in_top, const Ctx& x) const {
        Rgb rt = nonneg_rgb(getv(ci, 2, x)), tt = nonneg_rgb(getv(ci, 3, x));
        bool trans = !in_top && !is_black(tt);
        x.bsdf->add(surface_lobe(Frame(normal_arg(ci, 0, x), getv(ci, 1, x)), ci.dist, getf(ci, 4, x), getf(ci, 5, x),
                                 fr, rt, tt, true, trans),
                    w);
    }

    void add_closure(const ClosureItem& ci, Rgb w, bool in_top, const Ctx& x) const {
        Bsdf& b = *x.bsdf;
        auto frame_n = [&](uint32_t i) { return Frame(normal_arg(ci, i, x)); };
        auto rgb = [&](uint32_t i) { return nonneg_rgb(getv(ci, i, x)); };
        switch (ci.model) {
            case Model::Diffuse: b.add(Lobe{frame_n(0), DiffuseLobe{}}, w); break;
            case Model::OrenNayar: b.add(Lobe{frame_n(0), OrenNayarLobe{nonneg(getf(ci, 1, x)), false}}, w); break;
            case Model::Translucent: b.add(Lobe{frame_n(0), TranslucentLobe{}}, w); break;
            case Model::Phong: b.add(Lobe{frame_n(0), PhongLobe{nonneg(getf(ci, 1, x))}}, w); break;
            case Model::Ward:
                b.add(Lobe{Frame(normal_arg(ci, 0, x), getv(ci, 1, x)), WardLobe{nonneg(getf(ci, 2, x)), nonneg(getf(ci, 3, x))}}, w);
                break;
            case Model::OslMicrofacet: {
                // microfacet(dist, N, U, xalpha, yalpha, eta, refract): 0 reflect, 1 refract, 2 both.
                FresnelParams fr = dielectric_fresnel(getf(ci, 5, x));
                int refract = int(getf(ci, 6, x));
                bool refl = refract != 1, trans = refract >= 1;
                b.add(surface_lobe(Frame(normal_arg(ci, 1, x), getv(ci, 2, x)), ci.dist, getf(ci, 3, x),
                                   getf(ci, 4, x), fr, Rgb(1.0f), Rgb(1.0f), refl, trans),
                      w);
                break;
            }
            case Model::Reflection: {
                FresnelParams fr;
                float eta = nonneg(getf(ci, 1, x));
                fr.mode = eta > 0 ? FresnelMode::Dielectric : FresnelMode::One;
                fr.eta = eta > 0 ? eta : 1.5f;
                b.add(surface_lobe(frame_n(0), MicrofacetKind::GGX, 0, 0, fr, Rgb(1.0f), Rgb(1.0f), true, false), w);
                break;
            }
            case Model::Refraction: {
                FresnelParams fr = dielectric_fresnel(getf(ci, 1, x));
                SpecularLobe s;
                s.fresnel = fr;
                s.reflect = false;
                s.transmit = true;
                b.add(Lobe{frame_n(0), s}, w);
                break;
            }
            case Model::Transparent: b.add(Lobe{Frame(x.sp->N), TransparentLobe{}}, w); break;
            case Model::Emission: b.emission += w; break;
            case Model::UniformEdf: b.emission += w * rgb(0); break;
            // Subsurface: the documented diffuse approximation, a Lambertian of the
            // given multiple-scattering albedo (radius, anisotropy and eta ignored).
            case Model::Subsurface: b.add(Lobe{Frame(x.sp->N), DiffuseLobe{}}, w * rgb(3)); break;
            case Model::SubsurfaceBssrdf: b.add(Lobe{frame_n(0), DiffuseLobe{}}, w * rgb(1)); break;
            case Model::MxOrenNayar:
                b.add(Lobe{frame_n(0), OrenNayarLobe{nonneg(getf(ci, 2, x)), true}}, w * rgb(1));
                break;
            case Model::Burley: b.add(Lobe{frame_n(0), BurleyLobe{nonneg(getf(ci, 2, x))}}, w * rgb(1)); break;
            case Model::TranslucentBsdf: b.add(Lobe{frame_n(0), TranslucentLobe{}}, w * rgb(1)); break;
            case Model::Sheen: b.add(Lobe{frame_n(0), SheenLobe{nonneg(getf(ci, 2, x))}}, w * rgb(1)); break;
            case Model::SheenOsl: b.add(Lobe{frame_n(0), SheenLobe{nonneg(getf(ci, 1, x))}}, w); break;
            case Model::Velvet: b.add(Lobe{frame_n(0), SheenLobe{nonneg(getf(ci, 1, x))}}, w); break;
            case Model::Dielectric: {
                // dielectric_bsdf(N, U, reflection_tint, transmission_tint, rx, ry, ior, dist)
                FresnelParams fr = dielectric_fresnel(getf(ci, 6, x));
                add_tinted_surface(ci, fr, w, in_top, x);
                break;
            }
            case Model::Conductor: {
                // conductor_bsdf(N, U, rx, ry, ior, extinction, dist)
                FresnelParams fr;
                fr.mode = FresnelMode::Conductor;
                fr.cond_eta = rgb(4);
                fr.cond_k = rgb(5);
                b.add(surface_lobe(Frame(normal_arg(ci, 0, x), getv(ci, 1, x)), ci.dist, getf(ci, 2, x),
                                   getf(ci, 3, x), fr, Rgb(1.0f), Rgb(1.0f), true, false),
                      w);
                break;
            }
            case Model::Schlick: {
                // generalized_schlick_bsdf(N, U, rt, tt, rx, ry, f0, f90, exponent, dist)
                FresnelParams fr;
                fr.mode = FresnelMode::Schlick;
                fr.f0 = rgb(6);
                fr.f90 = rgb(7);
                fr.exponent = nonneg(getf(ci, 8, x));
                add_tinted_surface(ci, fr, w, in_top, x);
                break;
            }
            case Model::MultiGGXAniso: {
                FresnelParams fr;  // F = 1, tinted by C (single scattering only)
                b.add(surface_lobe(Frame(normal_arg(ci, 0, x), getv(ci, 1, x)), MicrofacetKind::GGX,
                                   getf(ci, 2, x), getf(ci, 3, x), fr, Rgb(1.0f), Rgb(1.0f), true, false),
                      w * rgb(4));
                break;
            }
            case Model::MultiGGXGlass: {
                FresnelParams fr = dielectric_fresnel(getf(ci, 2, x));
                float a = getf(ci, 1, x);
                b.add(surface_lobe(frame_n(0), MicrofacetKind::GGX, a, a, fr, Rgb(1.0f), Rgb(1.0f), true, !in_top),
                      w * rgb(3));
                break;
            }
            case Model::F82Tint: {
                // microfacet_f82_tint(dist, N, T, ax, ay, f0, f82): Schlick with f0 (f82 ignored).
                FresnelParams fr;
                fr.mode = FresnelMode::Schlick;
                fr.f0 = rgb(5);
                b.add(surface_lobe(Frame(normal_arg(ci, 1, x), getv(ci, 2, x)), ci.dist, getf(ci, 3, x),
                                   getf(ci, 4, x), fr, Rgb(1.0f), Rgb(1.0f), true, false),
                      w);
                break;
            }
            case Model::Hair: {
                HairArgs a;
                a.count = std::min(ci.nargs, HairArgs::kMax);
                for (uint32_t i = 0; i < a.count; ++i) a.arg[i] = getv(ci, i, x);
                a.N = normal_arg(ci, 0, x);
                a.dPdu = x.sp->dPdu;
                b.add(hair_lobe(ci.hair, a), w);
                break;
            }
            case Model::Ignored: break;
        }
    }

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
    };
    std::vector<FlatItem> flat;
    bool use_flat = false;

    // The frame add_closure gives a lobe whose normal argument is N.
    static Frame shading_frame(Vec3 n) {
        float l2 = dot(n, n);
        return Frame((l2 > 0 && std::isfinite(l2)) ? n * (1.0f / std::sqrt(l2)) : n);
    }

    // Runs add_closure at two normals; the item is flat iff it adds the same weight
    // and emission both times with exactly shading_frame(N).
    bool capture_flat(const Item& it, FlatItem& out) const {
        const ClosureItem& ci = it.c;
        if (ci.model == Model::Hair) return false;  // the fibre frame follows dPdu
        for (uint32_t i = 0; i < ci.nargs; ++i)
            if (args[ci.args_begin + i].kind == ValueRef::Root || args[ci.args_begin + i].kind == ValueRef::ShadingNg)
                return false;
        const Vec3 normals[2] = {Vec3(0, 0, 1), normalize(Vec3(0.3f, -0.5f, 0.8f))};
        for (int k = 0; k < 2; ++k) {
            ShadingPoint sp;
            sp.N = sp.Ng = normals[k];
            sp.I = -normals[k];
            Bsdf b;
            b.clear();
            Ctx x{&sp, nullptr, normals[k], &b};
            add_closure(ci, Rgb(1.0f), false, x);
            if (b.size() > 1 || b.dropped) return false;
            const bool lobe = b.size() == 1;
            if (k == 0) {
                out.has_lobe = lobe;
                if (lobe) out.model = b.lobe(0).model, out.factor = b.weight(0);
                out.emission = b.emission;
                continue;
            }
            if (lobe != out.has_lobe || std::memcmp(&b.emission, &out.emission, sizeof(Rgb)) != 0) return false;
            if (!lobe) continue;
            const Frame want = shading_frame(sp.N), got = b.lobe(0).frame;
            Rgb w = b.weight(0);
            if (std::memcmp(&want, &got, sizeof(Frame)) != 0 || std::memcmp(&w, &out.factor, sizeof(Rgb)) != 0)
                return false;
        }
        out.has_weight = it.has_weight;
        out.weight = it.weight;
        return true;
    }

    void build_flat() {
        const Node& n = nodes[root_node];
        for (uint32_t i = 0; i < n.count; ++i) {
            const Item& it = items[n.begin + i];
            FlatItem f;
            if (it.is_layer || !capture_flat(it, f)) {
                flat.clear();
                return;
            }
            flat.push_back(f);
        }
        use_flat = true;
    }

    // walk() for a flat plan: the same lobes and weights, bit for bit.
    void walk_flat(const Ctx& x) const {
        Frame frame;
        bool have_frame = false;
        for (const FlatItem& f : flat) {
            Rgb w(1.0f);
            if (f.has_weight) w = w * nonneg_rgb(get(f.weight, x));
            if (is_black(w)) continue;
            x.bsdf->emission += w * f.emission;
            if (!f.has_lobe) continue;
            if (!have_frame) frame = shading_frame(x.sp->N), have_frame = true;
            x.bsdf->add(frame, f.model, w * f.factor);
        }
    }

    void walk(uint32_t node_id, Rgb mult, bool in_top, const Ctx& x, int depth) const {
        if (depth > 64) return;  // a pathological layer nesting; the lobe cap applies anyway
        const Node& n = nodes[node_id];
        for (uint32_t i = 0; i < n.count; ++i) {
            const Item& it = items[n.begin + i];
            Rgb w = mult;
            if (it.has_weight) {
                w = w * nonneg_rgb(get(it.weight, x));
            }
            if (is_black(w)) continue;
            if (!it.is_layer) {
                add_closure(it.c, w, in_top, x);
                continue;
            }
            // Layer: albedo scaling. The top is built at unit weight to measure its albedo.
            Bsdf& b = *x.bsdf;
            size_t first = b.size();
            Rgb em0 = b.emission;
            walk(it.top, Rgb(1.0f), true, x, depth + 1);
            Rgb a = b.albedo(x.wi, first);
            for (size_t k = first; k < b.size(); ++k) b.weight(k) = b.weight(k) * w;
            b.emission = em0 + (b.emission - em0) * w;
            Rgb rest(std::max(0.0f, 1.0f - a.x), std::max(0.0f, 1.0f - a.y), std::max(0.0f, 1.0f - a.z));
            walk(it.base, w * rest, in_top, x, depth + 1);
        }
    }
};

ClosurePlan::ClosurePlan(const Material& m, const eval::CompileOptions& opt) : impl_(std::make_unique<Impl>()) {
    Impl& p = *impl_;
    p.m = &m;
    if (m.root == kNoTerm) {
        p.nodes.push_back(Node{});
        p.root_node = 0;
    } else {
        p.root_node = p.node(m.root);
    }
    if (!p.roots.empty()) {
        p.program = std::make_unique<eval::Program>(eval::Program::compile(m, p.roots, opt));
        p.textures = PlanTextures::recognise(*p.program);
    }
    p.build_flat();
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
bool ClosurePlan::varies() const { return impl_->program != nullptr; }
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
    constexpr size_t kInline = 32;
    float* inline_ptrs[kInline][3];
    std::unique_ptr<float* [][3]> heap;
    float* (*ptrs)[3] = inline_ptrs;
    if (nroots > kInline) {
        heap.reset(new float* [nroots][3]);
        ptrs = heap.get();
    }
    for (size_t r = 0; r < nroots; ++r)
        for (int c = 0; c < 3; ++c) ptrs[r][c] = &scratch.values[3 * r + size_t(c)];
    scratch.evaluator.run(*p.program, in, std::span<float* const[3]>(ptrs, nroots));
}

}  // namespace

void ClosurePlan::shade(const ShadingPoint& sp, ShadeScratch& scratch, Bsdf& bsdf) const {
    const Impl& p = *impl_;
    bsdf.clear();
    if (p.program) {
        size_t nroots = p.roots.size();
        scratch.values.assign(3 * nroots, 0.0f);
        if (!p.textures || !p.textures->run(sp.u, sp.v, scratch.values.data())) run_program(p, sp, scratch);
        // Scalars broadcast, so a float weight scales all three channels.
        for (size_t r = 0; r < nroots; ++r)
            if (p.program->root_channels(r) == 1) scratch.values[3 * r + 1] = scratch.values[3 * r + 2] = scratch.values[3 * r];
    }
    Impl::Ctx x{&sp, scratch.values.data(), -sp.I, &bsdf};
    if (p.use_flat)
        p.walk_flat(x);
    else
        p.walk(p.root_node, Rgb(1.0f), false, x, 0);
    bsdf.prepare(x.wi);
}

}  // namespace cl::render
