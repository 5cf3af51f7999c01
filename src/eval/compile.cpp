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
#include <atomic>
#include <stdexcept>

#include "algebra/scalar_kernels.h"
#include "eval/compiler.h"

namespace cl::eval {

namespace detail {

void Compiler::compile(std::span<const TermId> roots) {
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

// ---- traversal (iterative: graphs from big shaders are deep) ---------------
std::vector<TermId> Compiler::deps(TermId id) const {
    const Term& t = m_.term(id);
    if (t.op == Op::Param) {
        const ShaderParam& p = m_.params.at(static_cast<size_t>(t.ival));
        if (p.default_value != kNoTerm) return {p.default_value};
        return {};
    }
    auto k = m_.kids(id);
    return {k.begin(), k.end()};
}

void Compiler::visit(TermId root) {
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

uint32_t Compiler::scalar_op(uint16_t op, std::initializer_list<uint32_t> srcs) {
    Instr in{op};
    in.nargs = static_cast<uint16_t>(srcs.size());
    int j = 0;
    for (uint32_t s : srcs) in.s[j++] = s;
    in.d[0] = temp();
    code_.push_back(in);
    return in.d[0];
}

// A componentwise built-in over nch lanes.
Val Compiler::lanewise(uint16_t op, std::span<const Val> args, int nch) {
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

Val Compiler::triple_op(Opc op, std::initializer_list<Val> args, int nout, uint32_t aux) {
    Instr& in = push(op);
    in.aux = aux;
    int j = 0;
    for (const Val& a : args)
        for (int c = 0; c < 3; ++c) in.s[j++] = reg(a, c);
    return outputs(in, nout);
}

const std::string& Compiler::str_arg(TermId call, size_t i, const char* what) {
    TermId a = m_.kid(call, i);
    if (vals_[a].str < 0) fail(m_.term(a).loc, fmt::format("{} must be a constant string", what));
    return m_.str(static_cast<uint32_t>(vals_[a].str));
}

void Compiler::emit(TermId id) {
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

Val Compiler::global(const Term& t) {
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

Val Compiler::call(TermId id, const Term& t) {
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
        case Fn::Texture:
        case Fn::Texture3d:
        case Fn::Environment: return texture(id, t, a, fn);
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

Val Compiler::global_of(GlobalId g) {
    Term fake{};
    fake.op = Op::Global;
    fake.ival = static_cast<int32_t>(g);
    return global(fake);
}

}  // namespace detail

Program::Program() : impl_(std::make_unique<Impl>()) {}
Program::~Program() = default;
Program::Program(Program&&) noexcept = default;
Program& Program::operator=(Program&&) noexcept = default;

Program Program::compile(const Material& m, std::span<const TermId> roots, const CompileOptions& opt) {
    Program p;
    detail::Compiler c(m, opt, *p.impl_);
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
