// Program::compile, the calls with more to them than arithmetic: transform() by a
// matrix, noise (gabor's options included), texture(), texture3d() and environment()
// with their named options.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <tuple>

#include "eval/compiler.h"

namespace cl::eval::detail {

// transform(M, x) with OSL's row-vector convention (x' = x M, translation in row 3):
// a point is divided by its w (unless w is 0, as OSL does, or the constant 1), a
// vector ignores the translation, and a normal goes by the inverse transpose, which
// needs the matrix to be constant (it is inverted here, in double). Products with a
// constant 0 or 1 entry are not emitted: most matrices are affine and sparse.
Val Compiler::matrix_transform(const Term& t, TermId mat, TermId x_term, const Val& x) {
    // A matrix shader parameter stands for its default, the matrix(...) term.
    while (m_.term(mat).op == Op::Param) {
        const ShaderParam& p = m_.params.at(static_cast<size_t>(m_.term(mat).ival));
        if (p.default_value == kNoTerm) fail(t.loc, "transform() by a matrix parameter without a default");
        mat = p.default_value;
    }
    if (m_.term(mat).op != Op::Call || m_.term(mat).fn() != Fn::MakeMatrix || m_.kids(mat).size() != 16)
        fail(t.loc, "transform() needs a matrix(...) value the evaluator can read");
    auto entries = m_.kids(mat);
    uint32_t e[16];
    float ev[16];
    bool is_const[16], all_const = true;
    for (int i = 0; i < 16; ++i) {
        e[i] = reg(vals_[entries[size_t(i)]], 0);
        float c[3];
        is_const[i] = m_.const_value(entries[size_t(i)], c);
        ev[i] = is_const[i] ? c[0] : 0.0f;
        all_const = all_const && is_const[i];
    }
    const Type kind = m_.term(x_term).type;
    if (kind == Type::Normal) {
        if (!all_const) fail(t.loc, "transform() of a normal by a varying matrix is not supported by the evaluator");
        double inv[16];
        if (!invert4(ev, inv)) fail(t.loc, "transform() of a normal by a singular matrix");
        // n'_i = sum_j n_j inverse(M)[i][j]: row i of the inverse.
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) ev[4 * j + i] = float(inv[4 * i + j]);
        for (int i = 0; i < 16; ++i) e[i] = konst(ev[i]);
    }
    auto term = [&](uint32_t xr, int idx, uint32_t acc, bool have) -> std::pair<uint32_t, bool> {
        if (is_const[idx] && ev[idx] == 0.0f) return {acc, have};
        bool one = is_const[idx] && ev[idx] == 1.0f;
        uint32_t p = one ? xr : scalar_op(uint16_t(Fn::Mul), {xr, e[idx]});
        return {have ? scalar_op(uint16_t(Fn::Add), {acc, p}) : p, true};
    };
    const bool point = kind == Type::Point;
    uint32_t out[4];
    for (int col = 0; col < (point ? 4 : 3); ++col) {
        uint32_t acc = 0;
        bool have = false;
        for (int row = 0; row < 3; ++row) std::tie(acc, have) = term(reg(x, row), 4 * row + col, acc, have);
        if (point) {
            int idx = 12 + col;
            if (!(is_const[idx] && ev[idx] == 0.0f)) {
                have ? (acc = scalar_op(uint16_t(Fn::Add), {acc, e[idx]})) : (acc = e[idx]);
                have = true;
            }
        }
        out[col] = have ? acc : konst(0.0f);
    }
    if (point) {
        const bool w_const = is_const[3] && is_const[7] && is_const[11] && is_const[15];
        const bool affine = w_const && ev[3] == 0 && ev[7] == 0 && ev[11] == 0;
        if (!(affine && (ev[15] == 1.0f || ev[15] == 0.0f))) {
            // w = 0 leaves the point undivided (OSL's robust multVecMatrix).
            uint32_t w = out[3];
            uint32_t nz = scalar_op(uint16_t(Fn::Ne), {w, konst(0.0f)});
            uint32_t safe_w = scalar_op(uint16_t(Fn::Select), {nz, w, konst(1.0f)});  // nz ? w : 1
            for (int c = 0; c < 3; ++c) out[c] = scalar_op(uint16_t(Fn::Div), {out[c], safe_w});
        }
    }
    return triple_val(out[0], out[1], out[2]);
}

// Inverse of a row-major 4x4 matrix by Gauss-Jordan with partial pivoting, in double.
bool Compiler::invert4(const float m[16], double inv[16]) {
    double a[4][8];
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 8; ++j) a[i][j] = j < 4 ? double(m[4 * i + j]) : (j - 4 == i ? 1.0 : 0.0);
    for (int c = 0; c < 4; ++c) {
        int p = c;
        for (int r = c + 1; r < 4; ++r)
            if (std::fabs(a[r][c]) > std::fabs(a[p][c])) p = r;
        if (!(std::fabs(a[p][c]) > 1e-30)) return false;
        if (p != c)
            for (int j = 0; j < 8; ++j) std::swap(a[p][j], a[c][j]);
        double d = a[c][c];
        for (int j = 0; j < 8; ++j) a[c][j] /= d;
        for (int r = 0; r < 4; ++r)
            if (r != c) {
                double f = a[r][c];
                for (int j = 0; j < 8; ++j) a[r][j] -= f * a[c][j];
            }
    }
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) inv[4 * i + j] = a[i][j + 4];
    return true;
}

// The value of a term that is the same at every point: a constant, or a shader
// parameter whose default is one (a parameter is its default here).
bool Compiler::uniform_value(TermId id, float v[3]) const {
    while (m_.term(id).op == Op::Param) {
        const ShaderParam& p = m_.params.at(static_cast<size_t>(m_.term(id).ival));
        if (p.default_value == kNoTerm) return false;
        id = p.default_value;
    }
    return m_.const_value(id, v);
}

// The named options of noise("gabor", ...): constants (or parameters with constant
// defaults), read once at compile time.
void Compiler::gabor_options(std::span<const TermId> kids, const std::vector<Val>& a, size_t i, GaborOptions& g) {
    for (; i < kids.size(); i += 2) {
        if (a[i].str < 0) fail(m_.term(kids[i]).loc, "expected a noise option name (a constant string)");
        const std::string& opt = m_.str(static_cast<uint32_t>(a[i].str));
        if (i + 1 >= kids.size()) fail(m_.term(kids[i]).loc, fmt::format("noise option '{}' has no value", opt));
        const Term& vt = m_.term(kids[i + 1]);
        float v[3];
        if (vt.type == Type::String || !uniform_value(kids[i + 1], v))
            fail(vt.loc.valid() ? vt.loc : m_.term(kids[i]).loc, fmt::format("noise option '{}' needs a constant number (a value the same at every "
                                     "point)", opt));
        if (opt == "anisotropic") g.anisotropic = static_cast<int>(v[0]);
        else if (opt == "direction") std::copy(v, v + 3, g.direction);
        else if (opt == "bandwidth") g.bandwidth = v[0];
        else if (opt == "impulses") g.impulses = v[0];
        else if (opt == "do_filter") g.do_filter = v[0] != 0.0f;
        else
            fail(m_.term(kids[i]).loc, fmt::format("unknown noise option '{}' (expected anisotropic, direction, "
                                                   "bandwidth, impulses or do_filter)", opt));
    }
}

Val Compiler::noise(TermId id, const Term& t, const std::vector<Val>& a) {
    const Fn fn = t.fn();
    auto kids = m_.kids(id);
    NoiseKind kind = fn == Fn::Snoise || fn == Fn::Psnoise ? NoiseKind::Perlin
                     : fn == Fn::Cellnoise               ? NoiseKind::Cell
                     : fn == Fn::Hashnoise               ? NoiseKind::Hash
                                                         : NoiseKind::UPerlin;
    size_t first = 0;
    if (!kids.empty() && a[0].str >= 0) {
        const std::string& name = m_.str(static_cast<uint32_t>(a[0].str));
        auto k = noise_kind_from_name(name);
        if (!k) {
            fail(m_.term(kids[0]).loc,
                 fmt::format("unknown noise type '{}' (expected perlin, uperlin, snoise, noise, simplex, "
                             "usimplex, cell, hash, gabor)", name));
        }
        kind = *k;
        first = 1;
    }
    // Numeric arguments up to the first string, then named options (gabor's).
    std::vector<size_t> num;
    for (size_t i = first; i < kids.size() && a[i].str < 0; ++i) num.push_back(i);
    GaborOptions gabor;
    const size_t options = first + num.size();
    if (options < kids.size()) {
        if (kind != NoiseKind::Gabor)
            fail(m_.term(kids[options]).loc, fmt::format("'{}' noise takes no options (only gabor does)",
                                                         noise_kind_name(kind)));
        gabor_options(kids, a, options, gabor);
    }
    // pnoise(p, period), psnoise(x, y, xperiod, yperiod), and pnoise(name, ...) alike.
    const bool periodic = fn == Fn::Pnoise || fn == Fn::Psnoise;
    if (periodic && (num.size() % 2 != 0 || num.empty()))
        fail(t.loc, "pnoise() expects as many period arguments as coordinates");
    size_t ncoord = periodic ? num.size() / 2 : num.size();
    if (ncoord == 0 || ncoord > 2) fail(t.loc, "noise() expects 1 or 2 coordinate arguments");
    Instr in{static_cast<uint16_t>(Opc::Noise)};
    int dims = 0;
    auto add_coords = [&](size_t from, size_t count, int base) {
        int d = base;
        for (size_t j = 0; j < count; ++j) {
            const Val& v = a[num[from + j]];
            int w = is_triple(m_.term(kids[num[from + j]]).type) ? 3 : 1;
            for (int c = 0; c < w && d < base + 4; ++c) in.s[d++] = reg(v, c);
        }
        return d - base;
    };
    dims = add_coords(0, ncoord, 0);
    if (periodic) add_coords(ncoord, ncoord, 4);
    if (dims > 4) fail(t.loc, "noise() has at most 4 dimensions");
    if (kind == NoiseKind::Gabor && dims > 3)
        fail(t.loc, "gabor noise has 1 to 3 dimensions (a point and a time are 4; OSL has no 4-D gabor)");
    const int nch = is_triple(t.type) ? 3 : 1;
    p_.noise_ops.push_back({kind, dims, periodic, nch, gabor});
    in.aux = static_cast<uint32_t>(p_.noise_ops.size() - 1);
    Val out = outputs(in, nch);
    code_.push_back(in);
    return out;
}

std::vector<std::string> Compiler::roots() const {
    if (!opt_.texture_roots.empty()) return opt_.texture_roots;
    std::vector<std::string> r;
    if (!m_.source_path.empty() && m_.source_path[0] != '<') {
        std::string dir = std::filesystem::path(m_.source_path).parent_path().string();
        r.push_back(dir.empty() ? "." : dir);
    }
    r.push_back(".");
    return r;
}

// texture(), texture3d() and environment(): the coordinates, then named options.
Val Compiler::texture(TermId id, const Term& t, const std::vector<Val>& a, Fn fn) {
    auto kids = m_.kids(id);
    const bool env = fn == Fn::Environment, volume = fn == Fn::Texture3d;
    const std::string& name = str_arg(id, 0, "the texture file name");
    std::string path, err;
    if (!resolve_texture_path(name, roots(), path, err)) fail(m_.term(kids[0]).loc, err);
    if (!cache_) cache_ = opt_.textures ? opt_.textures : &TextureCache::process();
    TextureOpDesc d;
    d.cache = cache_;
    d.id = cache_->open(path);
    d.channels = is_triple(t.type) ? 3 : 1;
    d.has_derivs = false;
    d.volume = volume;
    Instr in{static_cast<uint16_t>(env ? Opc::Environment : Opc::Texture)};
    size_t i = 1;
    auto skip_numbers = [&](size_t count) {  // derivative arguments the point sampling ignores
        for (size_t j = 0; j < count && i < kids.size() && a[i].str < 0; ++j) ++i;
    };
    if (env || volume) {
        if (kids.size() < 2 || a[1].str >= 0 || !is_triple(m_.term(kids[1]).type))
            fail(t.loc, fmt::format("{}() expects a file name and a {}", builtin_info(fn).name,
                                    env ? "direction" : "point"));
        for (int c = 0; c < 3; ++c) in.s[c] = reg(a[1], c);
        i = 2;
        skip_numbers(env ? 2 : 3);  // dRdx, dRdy / dPdx, dPdy, dPdz (documented)
    } else {
        if (kids.size() < 3 || a[1].str >= 0 || a[2].str >= 0)
            fail(t.loc, "texture() expects a file name and s, t coordinates");
        in.s[0] = reg(a[1], 0);
        in.s[1] = reg(a[2], 0);
        i = 3;
        if (i + 3 < kids.size() && a[i].str < 0) {
            for (int j = 0; j < 4; ++j) in.s[4 + j] = reg(a[i + j], 0);
            d.has_derivs = true;
            i += 4;
        }
    }
    for (; i < kids.size(); i += 2) texture_option(kids, a, i, env, in, d);
    const TextureInfo& info = cache_->info(d.id);
    if (!info.found && !d.opt.has_missing)
        fail(m_.term(kids[0]).loc, fmt::format("cannot open texture '{}' (resolved to {})", name, path));
    try {
        d.color = cache_->color_transform(d.id, d.opt);
    } catch (const std::exception& e) {
        fail(m_.term(kids[0]).loc, fmt::format("texture '{}': {}", name, e.what()));
    }
    p_.texture_ops.push_back(std::move(d));
    in.aux = static_cast<uint32_t>(p_.texture_ops.size() - 1);
    tex_where_.push_back(where(t.loc));
    const int nch = p_.texture_ops.back().channels;
    Val out = outputs(in, nch);
    code_.push_back(in);
    return out;
}

// One named option at kids[i], kids[i + 1]. Numbers are constants (or parameters
// with constant defaults); blur and width may vary per point (OIIO takes them per
// lookup): their registers go to the op's free source slots.
void Compiler::texture_option(std::span<const TermId> kids, const std::vector<Val>& a, size_t i, bool env, Instr& in,
                    TextureOpDesc& d) {
    if (a[i].str < 0) fail(m_.term(kids[i]).loc, "expected a texture option name (a constant string)");
    const std::string& opt = m_.str(static_cast<uint32_t>(a[i].str));
    if (i + 1 >= kids.size()) fail(m_.term(kids[i]).loc, fmt::format("texture option '{}' has no value", opt));
    TermId vk = kids[i + 1];
    Term vt = m_.term(vk);
    if (!vt.loc.valid()) vt.loc = m_.term(kids[i]).loc;  // a bare global: point at the option's name
    float v[3] = {0, 0, 0};
    const bool is_num = vt.type != Type::String && uniform_value(vk, v);
    std::string sval = vt.op == Op::Const && vt.type == Type::String ? m_.const_str(vk) : std::string();
    auto need_num = [&] {
        if (!is_num)
            fail(vt.loc, fmt::format("texture option '{}' needs a constant number (only blur and width "
                                     "may vary per point)", opt));
    };
    auto need_str = [&] {
        if (vt.type != Type::String || vt.op != Op::Const)
            fail(vt.loc, fmt::format("texture option '{}' needs a constant string", opt));
    };
    // blur / width: a constant, or a per-point value in the slots of the axes named.
    auto per_axis = [&](char axis, float& s, float& t, float& r, LaneSlot ls, LaneSlot lt, LaneSlot lr) {
        if (vt.type == Type::String || is_triple(vt.type))
            fail(vt.loc, fmt::format("texture option '{}' needs a float", opt));
        if (is_num) {
            if (axis != 't' && axis != 'r') s = v[0];
            if (axis != 's' && axis != 'r') t = v[0];
            if (axis != 's' && axis != 't') r = v[0];
            return;
        }
        if (env) fail(vt.loc, fmt::format("environment() option '{}' must be a constant", opt));
        const uint32_t rv = reg(vals_[vk], 0);
        auto set = [&](LaneSlot slot) { in.s[slot] = rv, d.lane |= lane_bit(slot); };
        if (axis != 't' && axis != 'r') set(ls);
        if (axis != 's' && axis != 'r') set(lt);
        if ((axis == 0 || axis == 'r') && d.volume) {
            // rwidth scales derivatives, which texture3d() never has here: no slot.
            if (lr == kLaneRblur) set(lr);
            else if (axis == 'r') fail(vt.loc, "texture3d() option 'rwidth' must be a constant");
        }
    };
    TextureOptions& o = d.opt;
    const char axis = opt.size() > 4 && (opt[0] == 's' || opt[0] == 't' || opt[0] == 'r') ? opt[0] : 0;
    const std::string base = axis ? opt.substr(1) : opt;
    if (base == "wrap") {
        need_str();
        Wrap w;
        if (!wrap_from_name(sval, w))
            fail(vt.loc, fmt::format("unknown wrap mode '{}' (expected black, clamp, periodic, mirror, default)",
                                     sval));
        if (axis != 't' && axis != 'r') o.swrap = w;
        if (axis != 's' && axis != 'r') o.twrap = w;
        if (axis != 's' && axis != 't') o.rwrap = w;
    } else if (base == "blur") {
        per_axis(axis, o.sblur, o.tblur, o.rblur, kLaneSblur, kLaneTblur, kLaneRblur);
    } else if (base == "width") {
        per_axis(axis, o.swidth, o.twidth, o.rwidth, kLaneSwidth, kLaneTwidth, kLaneSwidth);
    } else if (opt == "interp") {
        need_str();
        if (!interp_from_name(sval, o.interp))
            fail(vt.loc, fmt::format("unknown interp '{}' (expected closest, linear, cubic, smartcubic)", sval));
    } else if (opt == "fill") {
        need_num();
        o.fill = v[0];
    } else if (opt == "firstchannel") {
        need_num();
        o.firstchannel = static_cast<int>(v[0]);
    } else if (opt == "missingcolor") {
        need_num();
        o.has_missing = true;
        std::copy(v, v + 3, o.missing);
    } else if (opt == "missingalpha") {
        need_num();
        o.missing[3] = v[0];
    } else if (opt == "colorspace") {
        need_str();
        o.colorspace = sval;
    } else if (opt == "alpha" || opt == "errormessage" || opt == "time" || opt == "subimage") {
        // Output arguments and animation: nothing to compute in a value graph.
    } else {
        fail(m_.term(kids[i]).loc, fmt::format("unknown texture option '{}'", opt));
    }
}

}  // namespace cl::eval::detail
