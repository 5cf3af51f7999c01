#include "eval/partial_eval.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>

#include "eval/program.h"

namespace cl::eval {

const char* variation_name(Variation v) {
    switch (v) {
        case Variation::Constant: return "constant";
        case Variation::Uniform: return "uniform";
        case Variation::UV: return "uv";
        case Variation::Position: return "position";
    }
    return "?";
}

namespace {

Variation global_variation(GlobalId g) {
    switch (g) {
        case GlobalId::u:
        case GlobalId::v: return Variation::UV;
        case GlobalId::time:
        case GlobalId::dtime: return Variation::Uniform;
        default: return Variation::Position;
    }
}

}  // namespace

std::vector<Variation> classify(const Material& m) {
    std::vector<Variation> var(m.size(), Variation::Constant);
    for (TermId id = 0; id < m.size(); ++id) {
        const Term& t = m.term(id);
        Variation v = Variation::Constant;
        switch (t.op) {
            case Op::Const: break;
            case Op::Global: v = global_variation(t.global()); break;
            case Op::Param: v = Variation::Uniform; break;
            default:
                for (TermId k : m.kids(id)) v = std::max(v, var[k]);
                if (t.op == Op::Call) {
                    Fn f = t.fn();
                    // Queries of the shading point that name no global argument.
                    if (f == Fn::Backfacing || f == Fn::CalculateNormal || f == Fn::SurfaceArea ||
                        (f == Fn::Faceforward && m.kids(id).size() == 2))
                        v = Variation::Position;
                    // A call that is not foldable but has constant arguments (a noise
                    // of a constant point, a texture at a constant (s, t)) is still
                    // the same at every point.
                }
                break;
        }
        var[id] = v;
    }
    return var;
}

Variation classify(const Material& m, TermId t) { return classify(m)[t]; }

TermId substitute(Material& m, TermId root, const std::unordered_map<TermId, TermId>& subst) {
    std::unordered_map<TermId, TermId> done;
    std::vector<std::pair<TermId, bool>> stack{{root, false}};
    while (!stack.empty()) {
        auto [id, expanded] = stack.back();
        stack.pop_back();
        if (done.count(id)) continue;
        if (auto s = subst.find(id); s != subst.end()) {
            done.emplace(id, s->second);
            continue;
        }
        auto kids = m.kids(id);
        if (!expanded) {
            stack.push_back({id, true});
            for (TermId k : kids)
                if (!done.count(k)) stack.push_back({k, false});
            continue;
        }
        std::vector<TermId> nk(kids.begin(), kids.end());
        bool changed = false;
        for (TermId& k : nk) {
            TermId n = done.at(k);
            changed |= n != k;
            k = n;
        }
        TermId out = id;
        if (changed) {
            const Term t = m.term(id);  // copy: the arena may grow below
            switch (t.op) {
                case Op::Call: out = m.call(t.fn(), t.type, nk, t.loc); break;
                case Op::Closure: out = m.closure(static_cast<uint32_t>(t.ival), nk, t.loc); break;
                case Op::Scale: out = m.scale(nk[0], nk[1], t.loc); break;
                case Op::Sum: out = m.sum(nk, t.loc); break;
                case Op::Layer: out = m.layer(nk[0], nk[1], t.loc); break;
                default: out = m.intern(t.op, t.type, t.ival, t.f, nk, t.loc); break;
            }
        }
        done.emplace(id, out);
    }
    return done.at(root);
}

namespace {

// The constant value of texture call `call`, if its file is constant (see header).
bool constant_texture(const Material& m, TermId call, const CompileOptions& opt, float value[3], std::string& file) {
    std::vector<TermId> roots = {call};
    std::optional<Program> p;
    try {
        p.emplace(Program::compile(m, roots, opt));
    } catch (const std::exception&) {
        return false;  // missing files and bad options are reported by the evaluator
    }
    const Program::Impl& impl = *p->impl();
    if (impl.texture_ops.size() != 1) return false;
    const TextureOpDesc& d = impl.texture_ops[0];
    const TextureInfo& info = d.cache->info(d.id);
    if (!info.found || info.width <= 0) return false;
    auto kids = m.kids(call);
    bool uv_coords = kids.size() >= 3 && m.term(kids[1]).op == Op::Global && m.term(kids[1]).global() == GlobalId::u &&
                     m.term(kids[2]).op == Op::Global && m.term(kids[2]).global() == GlobalId::v;
    auto blackish = [](Wrap w) { return w == Wrap::Black || w == Wrap::Default; };
    if ((blackish(d.opt.swrap) || blackish(d.opt.twrap)) && !uv_coords) return false;
    // The resident level 0 (decoded once, shared with the evaluator's direct path).
    // Converted as lookup() converts: the first three channels of a colour lookup.
    const TextureCache::Planes pl = d.cache->level0(d.id, d.channels >= 3 ? d.color.get() : nullptr);
    if (pl.channels == 0) return false;
    const int nc = pl.channels;
    const size_t npix = size_t(info.width) * info.height;
    for (int c = 0; c < d.channels; ++c) {
        int src = d.opt.firstchannel + c;
        if (nc == 1 && d.opt.firstchannel == 0) src = 0;  // gray replicated, as the lookup does
        if (src >= nc) {
            value[c] = d.opt.fill;
            continue;
        }
        const float* px = pl.plane[src];
        float lo = px[0], hi = px[0];
        // Early exit for the usual, varying file: no mean can make this range pass.
        const float bail = 2.0f * kConstantTextureEpsilon * std::max(1.0f, std::fabs(px[0])) + 1e-30f;
        double sum = 0;
        for (size_t i = 0; i < npix; ++i) {
            float x = px[i];
            lo = std::min(lo, x), hi = std::max(hi, x);
            sum += x;
            if (hi - lo > bail && (i & 1023) == 0) return false;
        }
        float mean = float(sum / double(npix));
        if (!(hi - lo <= kConstantTextureEpsilon * std::max(1.0f, std::fabs(mean)))) return false;
        value[c] = mean;
    }
    if (d.channels == 1) value[1] = value[2] = value[0];
    file = info.path;
    return true;
}

}  // namespace

std::vector<TermId> fold_constant_textures(Material& m, std::span<const TermId> roots, const CompileOptions& opt,
                                           FoldReport* report) {
    // Texture calls below the roots.
    std::vector<uint8_t> seen(m.size(), 0);
    std::vector<TermId> stack(roots.begin(), roots.end()), calls;
    while (!stack.empty()) {
        TermId id = stack.back();
        stack.pop_back();
        if (seen[id]) continue;
        seen[id] = 1;
        const Term& t = m.term(id);
        if (t.op == Op::Call && t.fn() == Fn::Texture) calls.push_back(id);
        for (TermId k : m.kids(id)) stack.push_back(k);
    }
    std::unordered_map<TermId, TermId> subst;
    for (TermId c : calls) {
        float v[3];
        std::string file;
        if (!constant_texture(m, c, opt, v, file)) continue;
        const Term t = m.term(c);
        TermId k = is_triple(t.type) ? m.const_triple(t.type, v[0], v[1], v[2], t.loc) : m.const_float(v[0], t.loc);
        subst.emplace(c, k);
        if (report) report->textures.push_back({c, file, {v[0], v[1], v[2]}});
    }
    std::vector<TermId> out;
    for (TermId r : roots) out.push_back(subst.empty() ? r : substitute(m, r, subst));
    return out;
}

}  // namespace cl::eval
