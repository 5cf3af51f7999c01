#pragma once
// One instruction of a template program (rule_set.h, POp) as TemplateEval::step<OP>:
// the interpreter's threaded dispatch (TemplateEval::exec) and the shipped rule sets'
// programs compiled to C++ (compiled_rules.h) run the same code, so the two give the
// same values and the same terms in the same order. With the instruction a constant
// of compiled code, the compiler folds its operand offsets and its control flow.
#include <algorithm>
#include <cmath>

#include "algebra/scalar_kernels.h"
#include "rewrite/template_eval.h"

namespace cl::rw {

namespace step_detail {

inline Val const_val(Type t, const float f[3]) {
    Val r;
    r.is_const = true;
    r.c.type = t;
    std::copy(f, f + 3, r.c.v);
    r.c = normalised(r.c);
    return r;
}

inline bool const_zero(const Val& v) { return v.is_const && v.c.v[0] == 0 && v.c.v[1] == 0 && v.c.v[2] == 0; }
inline bool const_one(const Val& v) { return v.is_const && v.c.v[0] == 1 && v.c.v[1] == 1 && v.c.v[2] == 1; }


// One lane-wise fold of N constants, as fold_lanewise does it for a float or triple
// result: the lanes of the result type, scalars broadcast, no NaN or Inf. Triple: the
// result type is a triple (the instruction is specialised at load time).
// Known: a bit per operand that is a constant of the rule set (compiled programs know
// it), which needs no test.
template <size_t N, bool Triple, unsigned Known, class F>
[[gnu::always_inline]] inline bool fold_lanes(const PInstr& in, const Val* file, Val& d, F f) {
    const Val* a[N];
    for (size_t i = 0; i < N; ++i) {
        a[i] = &file_at(file, in.src[i]);
        if (!(Known >> i & 1u) && !a[i]->is_const) return false;
    }
    const Type t = in.type;
    auto lane = [&](int l) {
        if constexpr (N == 1) return f(a[0]->c.v[l]);
        else if constexpr (N == 2) return f(a[0]->c.v[l], a[1]->c.v[l]);
        else return f(a[0]->c.v[l], a[1]->c.v[l], a[2]->c.v[l]);
    };
    // Written in place: d is the instruction's own register, never an operand, and a
    // fold that fails leaves it to run_call, which overwrites all of it.
    float* r = d.c.v;
    r[0] = lane(0);
    if constexpr (Triple) {
        r[1] = lane(1);
        r[2] = lane(2);
        if (!std::isfinite(r[0]) || !std::isfinite(r[1]) || !std::isfinite(r[2])) return false;
    } else {
        // A scalar is broadcast: one lane to test.
        if (!std::isfinite(r[0])) return false;
        r[1] = r[2] = r[0];
    }
    d.c.type = t;
    d.id = kNoTerm;
    d.is_const = true;
    return true;
}

// luminance() to a float, as fold_builtin and fold_call give it.
template <unsigned Known>
[[gnu::always_inline]] inline bool fold_luminance(const Val& a, Val& d) {
    if (!(Known & 1u) && !a.is_const) return false;
    float x = k::luminance({a.c.v[0], a.c.v[1], a.c.v[2]});
    if (!std::isfinite(x)) return false;
    d.id = kNoTerm;
    d.is_const = true;
    d.c.type = Type::Float;
    d.c.v[0] = d.c.v[1] = d.c.v[2] = x;
    return true;
}


}  // namespace step_detail

template <POp OP, unsigned Known>
[[gnu::always_inline]] inline int TemplateEval::step(const PInstr& in, Val* r, Val* slots, Val* fields) {
    using namespace step_detail;
    auto opnd = [r](uint16_t x) -> const Val& { return file_at(r, x); };
    auto dst = [r, &in]() -> Val& { return file_at(r, in.dst); };
// The kernel goes in as a lambda, not a function pointer: each fold then has its own
// instantiation of fold_lanes, with the kernel inlined (one shared instantiation per
// arity called the kernels indirectly, once per lane).
#define CL_FOLD_STEP(OPN, N, KERNEL)                                                                          \
    if constexpr (OP == POp::OPN || OP == POp::OPN##T) {                                                     \
        if (!fold_lanes<N, OP == POp::OPN##T, Known>(in, r, dst(), [](auto... x) { return KERNEL(x...); }))     \
            [[unlikely]] run_call(in);                                                                       \
        return kStepNext;                                                                                     \
    }
    CL_FOLD_STEP(Add, 2, k::add)
    CL_FOLD_STEP(Sub, 2, k::sub)
    CL_FOLD_STEP(Mul, 2, k::mul)
    CL_FOLD_STEP(Div, 2, k::div)
    CL_FOLD_STEP(Min, 2, k::min_)
    CL_FOLD_STEP(Max, 2, k::max_)
    CL_FOLD_STEP(Pow, 2, k::pow_)
    CL_FOLD_STEP(Neg, 1, k::neg)
    CL_FOLD_STEP(Sqrt, 1, k::sqrt_)
    CL_FOLD_STEP(Clamp, 3, k::clamp)
    CL_FOLD_STEP(Mix, 3, k::mix)
#undef CL_FOLD_STEP
    if constexpr (OP == POp::Option) {
        float f[3] = {float(option_values_[in.a]), 0, 0};
        dst() = const_val(Type::Float, f);
        return kStepNext;
    } else if constexpr (OP == POp::Global) {
        TermId& g = globals_[in.a];
        if (g == kNoTerm) g = m_.global(GlobalId(in.a));
        dst() = of_term(g);
        return kStepNext;
    } else if constexpr (OP == POp::Call) {
        run_call(in);
        return kStepNext;
    } else if constexpr (OP == POp::Luminance) {
        if (!fold_luminance<Known>(opnd(in.src[0]), dst())) [[unlikely]] run_call(in);
        return kStepNext;
    } else if constexpr (OP == POp::Convert) {
        const Val& x = opnd(in.src[0]);
        if (x.is_const ? x.c.type == in.type : m_.term(x.id).type == in.type) {
            dst() = x;
            return kStepNext;
        }
        if (x.is_const) {
            Val v;
            v.is_const = true;
            if (is_triple(in.type) && x.c.type != Type::String ? fold_to_triple(x.c, in.type, v.c)
                                                               : fold_convert(x.c, in.type, v.c)) {
                dst() = v;
                return kStepNext;
            }
        }
        TermId id = operand_term(in.src[0]);
        dst() = of_term(m_.convert(id, in.type));
        return kStepNext;
    } else if constexpr (OP == POp::Same) {
        float f[3] = {same_value(opnd(in.src[0]), opnd(in.src[1])) ? 1.0f : 0.0f, 0, 0};
        dst() = const_val(Type::Int, f);
        return kStepNext;
    } else if constexpr (OP == POp::Branch) {
        const Val& c = opnd(in.src[0]);
        if (!c.is_const) [[unlikely]] {
            // Where the walk would build the select (its condition's term, both arms, the
            // select), it does; the program goes on after it.
            const PSelect& sel = rs_.pselects[in.src[1]];
            walking_ = true;
            dst() = compute(rs_.tnodes[sel.node]);
            walking_ = false;
            return int(sel.end);
        }
        if (!(c.c.v[0] != 0)) return in.a;
        return kStepNext;
    } else if constexpr (OP == POp::Jump) {
        return in.a;
    } else if constexpr (OP == POp::Move) {
        dst() = opnd(in.src[0]);
        return kStepNext;
    } else if constexpr (OP == POp::Walk) {
        // The registers are in use: the pure parts below are walked too.
        walking_ = true;
        dst() = val(uint32_t(in.a));
        walking_ = false;
        return kStepNext;
    } else if constexpr (OP == POp::StoreSlot) {
        // A slot's value is canonical already (bound from the arena, a field or a
        // where-binding): only computed values need their zeros cleared.
        const Val& v = opnd(in.src[0]);
        file_at(slots, uint16_t(in.a)) = in.n ? v : canonical(v);
        return kStepNext;
    } else if constexpr (OP == POp::Guard) {
        const Val& v = opnd(in.src[0]);
        if (in.a ? (v.is_const && v.c.v[0] == 0) : (!v.is_const || v.c.v[0] == 0)) return kStepFail;
        return kStepNext;
    } else if constexpr (OP == POp::StoreField) {
        const Val& v = opnd(in.src[0]);
        file_at(fields, uint16_t(in.a)) = in.n ? v : canonical(v);
        return kStepNext;
    } else if constexpr (OP == POp::Term) {
        // The realisation's closures: the walk's compute(), on registers.
        dst() = closure_val(arg_term(uint32_t(in.a)));
        return kStepNext;
    } else if constexpr (OP == POp::Closure) {
        TermId a[kMaxArgs];
        const uint32_t* args = rs_.pargs.data() + (uint32_t(in.src[0]) | uint32_t(in.src[1]) << 16);
        for (uint8_t i = 0; i < in.n; ++i) a[i] = arg_term(args[i]);
        dst() = closure_val(m_.closure(uint32_t(in.a), std::span<const TermId>(a, in.n)));
        return kStepNext;
    } else if constexpr (OP == POp::ScaleBegin) {
        // As scale(): a weight of 0 drops the closure, 1 keeps it unscaled.
        const Val& w = opnd(in.src[0]);
        if (const_zero(w)) {
            dst() = closure_val(m_.null_closure());
            return in.a;
        }
        dst() = closure_val(const_one(w) ? kNoTerm : operand_term(in.src[0]));
        return kStepNext;
    } else if constexpr (OP == POp::ScaleEnd) {
        Val& s = dst();
        const TermId c = opnd(in.src[0]).id;
        s = closure_val(s.id == kNoTerm ? c : m_.scale(s.id, c));
        return kStepNext;
    } else if constexpr (OP == POp::AddClosures) {
        const TermId a = opnd(in.src[0]).id, b = opnd(in.src[1]).id;
        dst() = closure_val(add_closures(a, b));
        return kStepNext;
    } else if constexpr (OP == POp::LayerClosures) {
        dst() = closure_val(m_.layer(opnd(in.src[0]).id, opnd(in.src[1]).id));
        return kStepNext;
    } else if constexpr (OP == POp::NullClosure) {
        dst() = closure_val(m_.null_closure());
        return kStepNext;
    } else if constexpr (OP == POp::End) {
        return kStepEnd;
    }
    // The folds returned above; every other POp has its branch.
    return kStepNext;
}

}  // namespace cl::rw
