// Flat plans: a root node of closures (no layer) whose arguments are constants and the plain
// shading normal, used as the lobe normal: each closure always gives the same lobe
// model and weight factor, and only the frame (from N) and the item weight vary.
// Those are captured once, so a hit skips the argument decoding of add_closure.
#include <cstring>

#include "render/closure_plan_impl.h"

namespace cl::render {

// Runs add_closure at two normals; the item is flat iff it adds the same weight
// and emission both times with exactly shading_frame(N).
bool ClosurePlan::Impl::capture_flat(const Item& it, FlatItem& out) const {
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
    const Rgb plus_zero(0.0f);
    out.emits = std::memcmp(&out.emission, &plus_zero, sizeof(Rgb)) != 0;
    return true;
}

void ClosurePlan::Impl::build_flat() {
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

void ClosurePlan::Impl::build_fixed() {
    if (!use_flat || program) return;
    for (const FlatItem& f : flat)
        if (f.has_weight && f.weight.kind != ValueRef::Const) return;
    // walk_flat's arithmetic, in its order, with the constant weights.
    for (const FlatItem& f : flat) {
        Rgb w(1.0f);
        if (f.has_weight) w = w * nonneg_rgb(Vec3(f.weight.c[0], f.weight.c[1], f.weight.c[2]));
        if (is_black(w)) continue;
        fixed_emission += w * f.emission;
        if (!f.has_lobe) continue;
        std::optional<Bsdf::Prepared> lobe = Bsdf::prepare_lobe(f.model, w * f.factor);
        if (lobe) fixed_lobes.push_back(*lobe);
    }
    fixed = true;
}

}  // namespace cl::render
