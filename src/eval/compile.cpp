// Program::compile: function DAG -> linear register program.
//
// Only the terms the roots depend on are compiled (dead code never appears), in id
// order, which is bottom-up. Hash-consing already shares common sub-expressions, so
// each term is computed once. Triples are split into three scalar lanes; a float
// promoted to a triple, a triple's component or a triple built from floats is just
// register aliasing and costs nothing. Constants become preloaded registers. A
// peephole pass fuses a multiply feeding only an add into one MulAdd (one pass over
// the lanes instead of two; the same two roundings). A final pass reuses the
// registers of dead values, so the scratch stays small.
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <tuple>
#include <unordered_map>

#include "algebra/scalar_kernels.h"
#include "eval/program.h"

namespace cl::eval {

namespace {

struct Val {
    int nch = 1;
    uint32_t r[3] = {0, 0, 0};  // virtual registers
    int str = -1;               // string constant id, or -1
    bool matrix = false;        // a matrix(...) term: its 16 kids hold the entries
};

enum class VKind : uint8_t { Temp, Const, Input };
struct VReg {
    VKind kind;
    uint32_t idx;  // Const: index into consts; Input: InputChannel
};

class Compiler {
public:
    Compiler(const Material& m, const CompileOptions& o, Program::Impl& p) : m_(m), opt_(o), p_(p) {
        for (uint32_t c = 0; c < kInCount; ++c) input_[c] = new_vreg(VKind::Input, c);
    }

    void compile(std::span<const TermId> roots) {
        vals_.resize(m_.size());
        done_.assign(m_.size(), 0);
        for (TermId r : roots) {
            if (r >= m_.size()) throw std::runtime_error(fmt::format("error: root term {} out of range", r));
            const Term& t = m_.term(r);
            if (t.is_closure() || !is_numeric(t.type))
                fail(t.loc, fmt::format("cannot evaluate a {} value", type_name(t.type)));
            visit(r);
        }
        for (size_t i = 0; i < roots.size(); ++i) {
            const Val& v = vals_[roots[i]];
            if (v.matrix)
                fail(m_.term(roots[i]).loc, "a matrix value is not supported by the evaluator (only as the matrix of "
                                            "transform())");
            int nch = is_triple(m_.term(roots[i]).type) ? 3 : 1;
            p_.root_channels.push_back(nch);
            for (int c = 0; c < nch; ++c) {
                Instr in{static_cast<uint16_t>(Opc::Store)};
                in.aux = static_cast<uint32_t>(i * 3 + c);
                in.s[0] = reg(v, c);
                code_.push_back(in);
            }
        }
        fuse_mul_add();
        fuse_mul_mul_add();
        fuse_clamp();
        fuse_stores();
        allocate();
    }

private:
    // ---- errors ----------------------------------------------------------------
    std::string where(SourceLoc loc) const {
        std::string file;
        if (loc.valid() && opt_.sources && loc.file <= opt_.sources->file_count()) file = opt_.sources->name(loc.file);
        if (file.empty()) file = m_.source_path.empty() ? "<material>" : m_.source_path;
        if (!loc.valid()) return file;
        return fmt::format("{}:{}:{}", file, loc.line, loc.col);
    }
    [[noreturn]] void fail(SourceLoc loc, const std::string& msg) const {
        throw std::runtime_error(where(loc) + ": error: " + msg);
    }

    // ---- registers -------------------------------------------------------------
    uint32_t new_vreg(VKind k, uint32_t idx = 0) {
        vregs_.push_back({k, idx});
        return static_cast<uint32_t>(vregs_.size() - 1);
    }
    uint32_t temp() { return new_vreg(VKind::Temp); }
    uint32_t konst(float v) {
        uint32_t b;
        std::memcpy(&b, &v, 4);
        auto it = const_by_bits_.find(b);
        if (it != const_by_bits_.end()) return it->second;
        p_.consts.push_back(v);
        uint32_t r = new_vreg(VKind::Const, static_cast<uint32_t>(p_.consts.size() - 1));
        const_by_bits_.emplace(b, r);
        return r;
    }
    static uint32_t reg(const Val& v, int c) { return v.nch == 3 ? v.r[c] : v.r[0]; }
    Val scalar_val(uint32_t r) {
        Val v;
        v.r[0] = v.r[1] = v.r[2] = r;
        return v;
    }
    Val triple_val(uint32_t a, uint32_t b, uint32_t c) {
        Val v;
        v.nch = 3;
        v.r[0] = a, v.r[1] = b, v.r[2] = c;
        return v;
    }
    Val zero_of(Type t) {
        Val v = scalar_val(input_[kInZero]);
        if (is_triple(t)) v.nch = 3;
        return v;
    }

    // ---- traversal (iterative: graphs from big shaders are deep) ---------------
    std::vector<TermId> deps(TermId id) const {
        const Term& t = m_.term(id);
        if (t.op == Op::Param) {
            const ShaderParam& p = m_.params.at(static_cast<size_t>(t.ival));
            if (p.default_value != kNoTerm) return {p.default_value};
            return {};
        }
        auto k = m_.kids(id);
        return {k.begin(), k.end()};
    }

    void visit(TermId root) {
        std::vector<std::pair<TermId, bool>> stack{{root, false}};
        while (!stack.empty()) {
            auto [id, expanded] = stack.back();
            stack.pop_back();
            if (done_[id] == 2) continue;
            if (expanded) {
                emit(id);
                done_[id] = 2;
                continue;
            }
            if (done_[id] == 1) fail(m_.term(id).loc, "cyclic parameter default");
            done_[id] = 1;
            stack.push_back({id, true});
            for (TermId k : deps(id))
                if (done_[k] != 2) stack.push_back({k, false});
        }
    }

    // ---- emission --------------------------------------------------------------
    Instr& push(Opc op) {
        code_.push_back(Instr{static_cast<uint16_t>(op)});
        return code_.back();
    }
    uint32_t scalar_op(uint16_t op, std::initializer_list<uint32_t> srcs) {
        Instr in{op};
        in.nargs = static_cast<uint16_t>(srcs.size());
        int j = 0;
        for (uint32_t s : srcs) in.s[j++] = s;
        in.d[0] = temp();
        code_.push_back(in);
        return in.d[0];
    }
    // A componentwise built-in over nch lanes.
    Val lanewise(uint16_t op, std::span<const Val> args, int nch) {
        Val out;
        out.nch = nch;
        for (int c = 0; c < nch; ++c) {
            Instr in{op};
            in.nargs = static_cast<uint16_t>(args.size());
            for (size_t j = 0; j < args.size(); ++j) in.s[j] = reg(args[j], c);
            in.d[0] = temp();
            code_.push_back(in);
            out.r[c] = in.d[0];
        }
        if (nch == 1) out.r[1] = out.r[2] = out.r[0];
        return out;
    }
    Val triple_op(Opc op, std::initializer_list<Val> args, int nout, uint32_t aux = 0) {
        Instr& in = push(op);
        in.aux = aux;
        int j = 0;
        for (const Val& a : args)
            for (int c = 0; c < 3; ++c) in.s[j++] = reg(a, c);
        Val out;
        out.nch = nout;
        for (int c = 0; c < nout; ++c) out.r[c] = in.d[c] = temp();
        if (nout == 1) out.r[1] = out.r[2] = out.r[0];
        return out;
    }

    // transform(M, x) with OSL's row-vector convention (x' = x M, translation in row 3):
    // a point is divided by its w (unless w is 0, as OSL does, or the constant 1), a
    // vector ignores the translation, and a normal goes by the inverse transpose, which
    // needs the matrix to be constant (it is inverted here, in double). Products with a
    // constant 0 or 1 entry are not emitted: most matrices are affine and sparse.
    Val matrix_transform(const Term& t, TermId mat, TermId x_term, const Val& x) {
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
    static bool invert4(const float m[16], double inv[16]) {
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

    const std::string& str_arg(TermId call, size_t i, const char* what) {
        TermId a = m_.kid(call, i);
        if (vals_[a].str < 0) fail(m_.term(a).loc, fmt::format("{} must be a constant string", what));
        return m_.str(static_cast<uint32_t>(vals_[a].str));
    }

    void emit(TermId id) {
        const Term& t = m_.term(id);
        Val& out = vals_[id];
        switch (t.op) {
            case Op::Const:
                if (t.type == Type::String) out.str = t.ival;
                else if (t.type == Type::Int) out = scalar_val(konst(static_cast<float>(t.ival)));
                else if (is_triple(t.type)) out = triple_val(konst(t.f[0]), konst(t.f[1]), konst(t.f[2]));
                else if (t.type == Type::Float) out = scalar_val(konst(t.f[0]));
                else fail(t.loc, fmt::format("cannot evaluate a constant of type {}", type_name(t.type)));
                return;
            case Op::Global: out = global(t); return;
            case Op::Param: {
                const ShaderParam& p = m_.params.at(static_cast<size_t>(t.ival));
                out = p.default_value != kNoTerm ? vals_[p.default_value] : zero_of(t.type);
                return;
            }
            case Op::Call: out = call(id, t); return;
            default: fail(t.loc, "a closure cannot be evaluated as a value");
        }
    }

    Val global(const Term& t) {
        auto tri = [&](InputChannel c0) { return triple_val(input_[c0], input_[c0 + 1], input_[c0 + 2]); };
        switch (t.global()) {
            case GlobalId::u: return scalar_val(input_[kInU]);
            case GlobalId::v: return scalar_val(input_[kInV]);
            case GlobalId::P:
            case GlobalId::Ps: return tri(kInP0);
            case GlobalId::N: return tri(kInN0);
            case GlobalId::Ng: return tri(kInNg0);
            case GlobalId::I: return tri(kInI0);
            case GlobalId::dPdu: return tri(kInDPdu0);
            case GlobalId::dPdv: return tri(kInDPdv0);
            case GlobalId::time: return scalar_val(input_[kInTime]);
            case GlobalId::dtime: return scalar_val(input_[kInZero]);
            case GlobalId::dPdtime: return zero_of(Type::Vector);
            default: fail(t.loc, "unknown shader global");
        }
    }

    Val call(TermId id, const Term& t) {
        const Fn fn = t.fn();
        auto kids = m_.kids(id);
        std::vector<Val> a;
        for (TermId k : kids) a.push_back(vals_[k]);
        const int nch = is_triple(t.type) ? 3 : 1;
        const bool int_result = t.type == Type::Int;
        const uint16_t code = static_cast<uint16_t>(fn);
        auto any_triple = [&] {
            for (TermId k : kids)
                if (is_triple(m_.term(k).type)) return true;
            return false;
        };
        for (const Val& v : a)
            if (v.matrix && fn != Fn::Transform)
                fail(t.loc, fmt::format("a matrix value in '{}' is not supported by the evaluator (only as the matrix "
                                        "of transform())", builtin_info(fn).name));
        switch (fn) {
            case Fn::Div: return lanewise(int_result ? uint16_t(Opc::IDiv) : code, a, nch);
            case Fn::Mod: return lanewise(int_result ? uint16_t(Opc::IMod) : code, a, nch);
            case Fn::Eq:
            case Fn::Ne:
                if (any_triple()) return triple_op(fn == Fn::Eq ? Opc::TriEq : Opc::TriNe, {a[0], a[1]}, 1);
                return lanewise(code, a, 1);
            case Fn::Lt:
            case Fn::Le:
            case Fn::Gt:
            case Fn::Ge: {
                if (!any_triple()) return lanewise(code, a, 1);
                Val c = lanewise(code, a, 3);  // all components must compare true (k::all3)
                uint32_t r = scalar_op(uint16_t(Fn::And), {c.r[0], c.r[1]});
                return scalar_val(scalar_op(uint16_t(Fn::And), {r, c.r[2]}));
            }
            case Fn::And:
            case Fn::Or:
            case Fn::Not:
            case Fn::BitAnd:
            case Fn::BitOr:
            case Fn::BitXor:
            case Fn::Shl:
            case Fn::Shr:
            case Fn::BitNot: return lanewise(code, a, 1);
            case Fn::Select: return lanewise(code, a, nch);
            case Fn::MakeTriple: return triple_val(reg(a[0], 0), reg(a[1], 0), reg(a[2], 0));
            case Fn::Cast: {
                if (nch == 3) {
                    Val v = a[0];
                    if (v.nch == 1) v.r[1] = v.r[2] = v.r[0];
                    v.nch = 3;
                    return v;
                }
                if (int_result && m_.term(kids[0]).type != Type::Int)
                    return scalar_val(scalar_op(uint16_t(Opc::ToInt), {reg(a[0], 0)}));
                return scalar_val(reg(a[0], 0));
            }
            case Fn::Comp: {
                float idx[3];
                if (!m_.const_value(kids[1], idx) || idx[0] < 0 || idx[0] > 2)
                    fail(t.loc, "component index must be a constant 0, 1 or 2");
                return scalar_val(reg(a[0], static_cast<int>(idx[0])));
            }
            case Fn::MakeMatrix: {
                // Not a value of its own: transform() reads the 16 entries (the kids).
                Val v;
                v.matrix = true;
                return v;
            }
            case Fn::MakeArray:
                fail(t.loc, fmt::format("'{}' values are not supported by the evaluator", builtin_info(fn).name));
            case Fn::Hypot: return lanewise(code, a, 1);
            case Fn::Dot: return triple_op(Opc::Dot, {a[0], a[1]}, 1);
            case Fn::Cross: return triple_op(Opc::Cross, {a[0], a[1]}, 3);
            case Fn::Length: return triple_op(Opc::Length, {a[0]}, 1);
            case Fn::Distance: return triple_op(Opc::Distance, {a[0], a[1]}, 1);
            case Fn::Normalize: return triple_op(Opc::Normalize, {a[0]}, 3);
            case Fn::Faceforward: {
                Val nref = a.size() > 2 ? a[2] : global_of(GlobalId::Ng);
                return triple_op(Opc::Faceforward, {a[0], a[1], nref}, 3);
            }
            case Fn::Reflect: return triple_op(Opc::Reflect, {a[0], a[1]}, 3);
            case Fn::Refract: return triple_op(Opc::Refract, {a[0], a[1], a[2]}, 3);
            case Fn::Rotate: {
                Val origin = zero_of(Type::Point);
                if (a.size() == 4) return triple_op(Opc::Rotate, {a[0], a[1], a[2], a[3]}, 3);
                return triple_op(Opc::Rotate, {a[0], a[1], origin, a[2]}, 3);
            }
            case Fn::Luminance: return triple_op(Opc::Luminance, {a[0]}, 1);
            case Fn::Blackbody: return triple_op(Opc::Blackbody, {a[0]}, 3);
            case Fn::Wavelength: return triple_op(Opc::Wavelength, {a[0]}, 3);
            case Fn::Transform: {
                // Named spaces: materials are evaluated in common (world) space with
                // no object transform, so every named space is the identity (documented).
                if (a.size() == 2 && a[0].matrix) return matrix_transform(t, kids[0], kids[1], a[1]);
                for (size_t i = 0; i + 1 < kids.size(); ++i)
                    if (a[i].str < 0) fail(t.loc, "transform() needs a space name or a matrix");
                Val v = a.back();
                if (v.nch == 1) v.r[1] = v.r[2] = v.r[0];
                v.nch = 3;
                return v;
            }
            case Fn::Transformc: {
                ColorOp op{0, 0};
                k::ColorModel from = k::ColorModel::RGB, to = k::ColorModel::RGB;
                bool ok = true;
                if (kids.size() == 2) {
                    ok = k::color_model_from_name(str_arg(id, 0, "the colour space").c_str(), to);
                } else {
                    ok = k::color_model_from_name(str_arg(id, 0, "the colour space").c_str(), from) &&
                         k::color_model_from_name(str_arg(id, 1, "the colour space").c_str(), to);
                }
                if (!ok) fail(t.loc, "unknown colour space in transformc (expected rgb, hsv, hsl, YIQ, XYZ or xyY)");
                op.from = static_cast<int>(from), op.to = static_cast<int>(to);
                p_.color_ops.push_back(op);
                return triple_op(Opc::Transformc, {a.back()}, 3, static_cast<uint32_t>(p_.color_ops.size() - 1));
            }
            case Fn::Noise:
            case Fn::Snoise:
            case Fn::Pnoise:
            case Fn::Psnoise:
            case Fn::Cellnoise:
            case Fn::Hashnoise: return noise(id, t, a);
            case Fn::Texture: return texture(id, t, a, false);
            case Fn::Environment: return texture(id, t, a, true);
            case Fn::Texture3d: fail(t.loc, "texture3d() is not supported by the evaluator");
            // Derivatives and filter widths: the evaluator has no differentials, so
            // they are 0 (documented); calculatenormal returns N.
            case Fn::Dx:
            case Fn::Dy:
            case Fn::Area:
            case Fn::FilterWidth:
            case Fn::SurfaceArea: return zero_of(t.type);
            case Fn::CalculateNormal: return global_of(GlobalId::N);
            case Fn::Backfacing: return triple_op(Opc::Backfacing, {global_of(GlobalId::I), global_of(GlobalId::Ng)}, 1);
            case Fn::Raytype: {
                const std::string& n = str_arg(id, 0, "the ray type");
                return scalar_val(konst(n == "camera" ? 1.0f : 0.0f));
            }
            case Fn::GetAttribute: return scalar_val(konst(0.0f));  // no attributes: "not found"
            default: {
                float probe[4] = {0.5f, 0.5f, 0.5f, 0.5f}, r;
                if (!k::scalar(fn, probe, static_cast<int>(a.size()), int_result, r))
                    fail(t.loc, fmt::format("'{}' is not supported by the evaluator", builtin_info(fn).name));
                return lanewise(code, a, nch);
            }
        }
    }

    Val global_of(GlobalId g) {
        Term fake{};
        fake.op = Op::Global;
        fake.ival = static_cast<int32_t>(g);
        return global(fake);
    }

    Val noise(TermId id, const Term& t, const std::vector<Val>& a) {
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
                                 "usimplex, cell, hash){}",
                                 name, name == "gabor" ? "; gabor noise is not supported" : ""));
            }
            kind = *k;
            first = 1;
        }
        // Numeric arguments up to the first string (named options of gabor etc.).
        std::vector<size_t> num;
        for (size_t i = first; i < kids.size() && a[i].str < 0; ++i) num.push_back(i);
        const bool periodic = fn == Fn::Pnoise || fn == Fn::Psnoise;
        if (periodic && (num.size() % 2 != 0 || num.empty()))
            fail(t.loc, "pnoise() expects as many period arguments as coordinates");
        size_t ncoord = periodic ? num.size() / 2 : num.size();
        if (ncoord == 0 || ncoord > 2) fail(t.loc, "noise() expects 1 or 2 coordinate arguments");
        if (periodic && !noise_supports_period(kind))
            fail(t.loc, fmt::format("periodic noise is not available for '{}'", noise_kind_name(kind)));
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
        const int nch = is_triple(t.type) ? 3 : 1;
        p_.noise_ops.push_back({kind, dims, periodic, nch});
        in.aux = static_cast<uint32_t>(p_.noise_ops.size() - 1);
        Val out;
        out.nch = nch;
        for (int c = 0; c < nch; ++c) out.r[c] = in.d[c] = temp();
        if (nch == 1) out.r[1] = out.r[2] = out.r[0];
        code_.push_back(in);
        return out;
    }

    std::vector<std::string> roots() const {
        if (!opt_.texture_roots.empty()) return opt_.texture_roots;
        std::vector<std::string> r;
        if (!m_.source_path.empty() && m_.source_path[0] != '<') {
            std::string dir = std::filesystem::path(m_.source_path).parent_path().string();
            r.push_back(dir.empty() ? "." : dir);
        }
        r.push_back(".");
        return r;
    }

    Val texture(TermId id, const Term& t, const std::vector<Val>& a, bool env) {
        auto kids = m_.kids(id);
        const std::string& name = str_arg(id, 0, "the texture file name");
        std::string path, err;
        if (!resolve_texture_path(name, roots(), path, err)) fail(m_.term(kids[0]).loc, err);
        if (!cache_) cache_ = opt_.textures ? opt_.textures : &TextureCache::process();
        TextureOpDesc d;
        d.cache = cache_;
        d.id = cache_->open(path);
        d.channels = is_triple(t.type) ? 3 : 1;
        Instr in{static_cast<uint16_t>(env ? Opc::Environment : Opc::Texture)};
        size_t i = 1;
        if (env) {
            for (int c = 0; c < 3; ++c) in.s[c] = reg(a[1], c);
            i = 2;
            if (i < kids.size() && a[i].str < 0) i += 2;  // dRdx, dRdy: unused (point sampling)
        } else {
            if (kids.size() < 3) fail(t.loc, "texture() expects a file name and s, t coordinates");
            in.s[0] = reg(a[1], 0);
            in.s[1] = reg(a[2], 0);
            i = 3;
            if (i + 3 < kids.size() + 0 && a[i].str < 0) {
                for (int j = 0; j < 4; ++j) in.s[4 + j] = reg(a[i + j], 0);
                d.has_derivs = true;
                i += 4;
            } else {
                d.has_derivs = false;
            }
        }
        // Named options: constant values only.
        for (; i < kids.size(); i += 2) {
            if (a[i].str < 0) fail(m_.term(kids[i]).loc, "expected a texture option name (a constant string)");
            const std::string& opt = m_.str(static_cast<uint32_t>(a[i].str));
            if (i + 1 >= kids.size()) fail(m_.term(kids[i]).loc, fmt::format("texture option '{}' has no value", opt));
            TermId vk = kids[i + 1];
            const Term& vt = m_.term(vk);
            float v[3] = {0, 0, 0};
            bool is_num = vt.type != Type::String && m_.const_value(vk, v);
            std::string sval = vt.op == Op::Const && vt.type == Type::String ? m_.const_str(vk) : std::string();
            auto need_num = [&] {
                if (!is_num) fail(vt.loc, fmt::format("texture option '{}' needs a constant number", opt));
            };
            auto need_str = [&] {
                if (vt.type != Type::String || vt.op != Op::Const)
                    fail(vt.loc, fmt::format("texture option '{}' needs a constant string", opt));
            };
            TextureOptions& o = d.opt;
            if (opt == "wrap" || opt == "swrap" || opt == "twrap") {
                need_str();
                Wrap w;
                if (!wrap_from_name(sval, w))
                    fail(vt.loc, fmt::format("unknown wrap mode '{}' (expected black, clamp, periodic, mirror, default)", sval));
                if (opt != "twrap") o.swrap = w;
                if (opt != "swrap") o.twrap = w;
            } else if (opt == "interp") {
                need_str();
                if (!interp_from_name(sval, o.interp))
                    fail(vt.loc, fmt::format("unknown interp '{}' (expected closest, linear, cubic, smartcubic)", sval));
            } else if (opt == "blur" || opt == "sblur" || opt == "tblur") {
                need_num();
                if (opt != "tblur") o.sblur = v[0];
                if (opt != "sblur") o.tblur = v[0];
            } else if (opt == "width" || opt == "swidth" || opt == "twidth") {
                need_num();
                if (opt != "twidth") o.swidth = v[0];
                if (opt != "swidth") o.twidth = v[0];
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
        Val out;
        out.nch = nch;
        for (int c = 0; c < nch; ++c) out.r[c] = in.d[c] = temp();
        if (nch == 1) out.r[1] = out.r[2] = out.r[0];
        code_.push_back(in);
        return out;
    }

    // ---- fusion ----------------------------------------------------------------------
    // How often each virtual register is read, and which instruction writes it (-1: none).
    struct UseCounts {
        std::vector<uint32_t> uses;
        std::vector<int64_t> producer;
    };
    UseCounts count_uses() const {
        UseCounts u{std::vector<uint32_t>(vregs_.size(), 0), std::vector<int64_t>(vregs_.size(), -1)};
        for (size_t k = 0; k < code_.size(); ++k) {
            for (uint32_t s : code_[k].s) ++u.uses[s];
            for (uint32_t d : code_[k].d)
                if (d != 0) u.producer[d] = int64_t(k);
        }
        return u;
    }
    // The instruction writing x when x is a temporary read exactly once, so that a fusion
    // may absorb it into its one reader; -1 otherwise.
    int64_t sole_use_producer(const UseCounts& u, uint32_t x) const {
        return vregs_[x].kind == VKind::Temp && u.uses[x] == 1 ? u.producer[x] : -1;
    }
    // Removes the instructions a fusion absorbed, keeping the order of the rest.
    void drop_dead(const std::vector<uint8_t>& dead) {
        std::vector<Instr> kept;
        kept.reserve(code_.size());
        for (size_t k = 0; k < code_.size(); ++k)
            if (!dead[k]) kept.push_back(code_[k]);
        code_ = std::move(kept);
    }

    // Add(Mul(a, b), c) -> MulAdd(a, b, c) when the product has no other use. Float
    // addition commutes exactly, so Add(c, Mul(a, b)) fuses too. Registers are still
    // virtual and written once, so a use count decides.
    void fuse_mul_add() {
        const UseCounts u = count_uses();
        auto is_op = [](const Instr& in, Fn fn) { return in.op == uint16_t(fn) && in.nargs == 2; };
        std::vector<uint8_t> dead(code_.size(), 0);
        bool any = false;
        for (Instr& add : code_) {
            if (!is_op(add, Fn::Add)) continue;
            for (int j = 0; j < 2; ++j) {
                const uint32_t x = add.s[j];
                const int64_t p = sole_use_producer(u, x);
                if (p < 0) continue;
                Instr& mul = code_[size_t(p)];
                if (!is_op(mul, Fn::Mul) || dead[size_t(p)]) continue;
                const uint32_t c = add.s[1 - j];
                add.op = uint16_t(Opc::MulAdd);
                add.nargs = 3;
                add.s[0] = mul.s[0], add.s[1] = mul.s[1], add.s[2] = c;
                dead[size_t(p)] = 1;
                any = true;
                break;
            }
        }
        if (any) drop_dead(dead);
    }

    // MulAdd(a, b, Mul(c, e)) -> MulMulAdd(a, b, c, e) when the product has no other
    // use: a weighted sum of two values in one pass (the same roundings).
    void fuse_mul_mul_add() {
        const UseCounts u = count_uses();
        std::vector<uint8_t> dead(code_.size(), 0);
        bool any = false;
        for (Instr& ma : code_) {
            if (ma.op != uint16_t(Opc::MulAdd)) continue;
            const uint32_t x = ma.s[2];
            const int64_t p = sole_use_producer(u, x);
            if (p < 0) continue;
            const size_t k = size_t(p);
            const Instr& mul = code_[k];
            if (dead[k] || mul.op != uint16_t(Fn::Mul) || mul.nargs != 2) continue;
            ma.op = uint16_t(Opc::MulMulAdd);
            ma.nargs = 4;
            ma.s[2] = mul.s[0], ma.s[3] = mul.s[1];
            dead[k] = 1;
            any = true;
        }
        if (any) drop_dead(dead);
    }

    // Clamp(MulAdd(...), lo, hi) -> MulAddClamp, and the same for MulMulAdd, when the
    // sum has no other use: the clamp is applied to the sum while it is still in a
    // register (the same operations in the same order). The fused instruction takes
    // the clamp's place, after everything both read.
    void fuse_clamp() {
        const UseCounts u = count_uses();
        std::vector<uint8_t> dead(code_.size(), 0);
        bool any = false;
        for (Instr& cl : code_) {
            if (cl.op != uint16_t(Fn::Clamp) || cl.nargs != 3) continue;
            const uint32_t x = cl.s[0];
            const int64_t p = sole_use_producer(u, x);
            if (p < 0) continue;
            const size_t k = size_t(p);
            const Instr& sum = code_[k];
            const bool two = sum.op == uint16_t(Opc::MulMulAdd);
            if (dead[k] || (sum.op != uint16_t(Opc::MulAdd) && !two)) continue;
            const uint32_t lo = cl.s[1], hi = cl.s[2];
            Instr f = sum;
            f.op = uint16_t(two ? Opc::MulMulAddClamp : Opc::MulAddClamp);
            f.nargs = two ? 6 : 5;
            f.s[two ? 4 : 3] = lo, f.s[two ? 5 : 4] = hi;
            f.d[0] = cl.d[0];
            cl = f;
            dead[k] = 1;
            any = true;
        }
        if (any) drop_dead(dead);
    }

    // A scalar op whose result only a Store reads writes the output itself, and the
    // Store only checks it (one pass over the lanes instead of two). An op of the
    // multiply-add family checks its results as it computes them (no pass at all), so
    // its Store goes.
    void fuse_stores() {
        const UseCounts u = count_uses();
        std::vector<uint8_t> dead(code_.size(), 0);
        bool any = false;
        for (size_t k = 0; k < code_.size(); ++k) {
            Instr& st = code_[k];
            if (st.op != uint16_t(Opc::Store)) continue;
            const uint32_t x = st.s[0];
            const int64_t p = sole_use_producer(u, x);
            if (p < 0) continue;
            Instr& prod = code_[size_t(p)];
            if (!(prod.op < kFnEnd || is_affine(prod.op)) || prod.aux != 0) continue;
            prod.aux = st.aux + 1;
            st.op = uint16_t(Opc::StoreInPlace);
            if (is_affine(prod.op)) dead[k] = 1, any = true;
        }
        if (any) drop_dead(dead);
    }

    // Bit j of konst: source j holds one value in every lane (see program.h).
    void mark_constant_sources() {
        const uint32_t cbase = p_.temps, ibase = p_.input_base();
        auto uniform = [&](uint32_t r) {
            return (r >= cbase && r < ibase) || r == ibase + kInZero || r == ibase + kInOne || r == ibase + kInTime;
        };
        for (Instr& in : p_.code) {
            in.konst = 0;
            for (uint32_t j = 0; j < 12; ++j)
                if (uniform(in.s[j])) in.konst |= 1u << j;
        }
    }

    // ---- register allocation -----------------------------------------------------
    // Linear scan over the instruction list: a temp's register is free after its
    // last use. Destinations are allocated before sources are released, so an
    // instruction never writes a register it reads (the loops use __restrict).
    void allocate() {
        const size_t nv = vregs_.size();
        std::vector<int64_t> last(nv, -1);
        auto srcs = [](const Instr& in) { return std::span<const uint32_t>(in.s, 12); };
        for (size_t k = 0; k < code_.size(); ++k)
            for (uint32_t s : srcs(code_[k])) last[s] = static_cast<int64_t>(k);
        std::vector<uint32_t> phys(nv, UINT32_MAX), free_list;
        uint32_t ntemp = 0;
        auto alloc = [&]() {
            if (!free_list.empty()) {
                uint32_t r = free_list.back();
                free_list.pop_back();
                return r;
            }
            return ntemp++;
        };
        std::vector<uint8_t> own(nv, 0);  // texture results: a register of their own, never released
        for (size_t k = 0; k < code_.size(); ++k) {
            Instr& in = code_[k];
            const bool texture = in.op == uint16_t(Opc::Texture);
            for (uint32_t& d : in.d)
                if (d != 0 && vregs_[d].kind == VKind::Temp && phys[d] == UINT32_MAX) {
                    phys[d] = texture ? ntemp++ : alloc();
                    own[d] = texture;
                }
            std::vector<uint32_t> release;
            for (uint32_t s : srcs(in))
                if (vregs_[s].kind == VKind::Temp && !own[s] && last[s] == int64_t(k)) release.push_back(s);
            for (uint32_t d : in.d)  // dead results
                if (d != 0 && vregs_[d].kind == VKind::Temp && !own[d] && last[d] < int64_t(k)) release.push_back(d);
            std::sort(release.begin(), release.end());
            release.erase(std::unique(release.begin(), release.end()), release.end());
            for (uint32_t r : release) free_list.push_back(phys[r]);
        }
        p_.temps = ntemp;
        const uint32_t cbase = ntemp, ibase = ntemp + static_cast<uint32_t>(p_.consts.size());
        auto map = [&](uint32_t v) -> uint32_t {
            switch (vregs_[v].kind) {
                case VKind::Temp: return phys[v];
                case VKind::Const: return cbase + vregs_[v].idx;
                case VKind::Input: return ibase + vregs_[v].idx;
            }
            return 0;
        };
        for (Instr& in : code_) {
            for (uint32_t& d : in.d) d = map(d);
            for (uint32_t& s : in.s) s = map(s);
        }
        p_.code = std::move(code_);
        p_.texture_where = std::move(tex_where_);
        mark_constant_sources();
    }

    const Material& m_;
    const CompileOptions& opt_;
    Program::Impl& p_;
    TextureCache* cache_ = nullptr;
    std::vector<Val> vals_;
    std::vector<uint8_t> done_;
    std::vector<VReg> vregs_;
    uint32_t input_[kInCount];
    std::unordered_map<uint32_t, uint32_t> const_by_bits_;
    std::vector<Instr> code_;
    std::vector<std::string> tex_where_;
};

}  // namespace

Program::Program() : impl_(std::make_unique<Impl>()) {}
Program::~Program() = default;
Program::Program(Program&&) noexcept = default;
Program& Program::operator=(Program&&) noexcept = default;

Program Program::compile(const Material& m, std::span<const TermId> roots, const CompileOptions& opt) {
    Program p;
    Compiler c(m, opt, *p.impl_);
    c.compile(roots);
    static std::atomic<uint64_t> serial{0};
    p.impl_->serial = ++serial;
    return p;
}

size_t Program::root_count() const { return impl_->root_channels.size(); }
int Program::root_channels(size_t i) const { return impl_->root_channels.at(i); }
size_t Program::instruction_count() const { return impl_->code.size(); }
size_t Program::register_count() const { return impl_->temps + impl_->consts.size(); }
std::string Program::listing() const { return impl_->describe(); }

}  // namespace cl::eval
