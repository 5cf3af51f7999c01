#include "rewrite/template_eval.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iterator>
#include <new>
#include <type_traits>

#include "algebra/scalar_kernels.h"
#include "rewrite/template_steps.h"

namespace cl::rw {

using namespace step_detail;

namespace {

// Uninitialised stack storage for up to N values. A plain `Val a[N]` runs every
// element's default initialisers on each call of the recursive evaluator, which
// profiling showed to cost more than the evaluation itself.
template <class T, size_t N>
class Buffer {
public:
    void set(size_t i, const T& v) { new (raw_ + i * sizeof(T)) T(v); }
    T& operator[](size_t i) { return *std::launder(reinterpret_cast<T*>(raw_ + i * sizeof(T))); }
    const T* data() { return std::launder(reinterpret_cast<const T*>(raw_)); }

private:
    static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);
    alignas(T) std::byte raw_[N * sizeof(T)];
};


}  // namespace


void TemplateMemo::begin_pass(size_t nodes) {
    if (stamp_.size() < nodes) {
        stamp_.resize(nodes, 0);
        val_.resize(nodes);
    }
    pass_ = next();
    app_ = next();
}

Val* TemplateMemo::file(const RuleSet& rs) {
    const size_t n = rs.file_size();
    if (rs.program_id != 0)
        for (File& f : files_)
            if (f.id == rs.program_id && f.values.size() >= n) return f.values.data();
    File& f = files_[next_file_];
    next_file_ = (next_file_ + 1) % kFiles;
    if (f.values.size() < n) f.values.resize(n);
    std::copy(rs.pconsts.begin(), rs.pconsts.end(), f.values.begin() + rs.file_consts());
    f.id = rs.program_id;
    return f.values.data();
}

uint32_t TemplateMemo::wrap() {
    // The clock wrapped: forget every entry (re-evaluation gives the same values).
    std::fill(stamp_.begin(), stamp_.end(), 0);
    for (ConstEntry& e : const_cache_) e.stamp = 0;
    clock_ = 1;
    pass_ = ++clock_;
    return ++clock_;
}

TemplateEval::TemplateEval(Material& m, const RuleSet& rs, TermId* const_cache, const double* option_values,
                           TemplateMemo& memo)
    : m_(m),
      rs_(rs),
      consts_(const_cache),
      option_values_(option_values),
      memo_(memo),
      programs_(rs.tprogram.data()),
      nprograms_(rs.tprogram.size()),
      file_(memo.file(rs)),
      slots_(file_ + rs.file_slots()),
      file_slots_(file_offset(rs.file_slots())),
      file_consts_(file_offset(rs.file_consts())) {
    std::fill(std::begin(globals_), std::end(globals_), kNoTerm);
}

// A program computes what the walk computes, in the walk's order: post-order, the
// arguments of a call that does not fold made terms left to right, and only the taken
// arm of a select. So the terms it builds, and their order, are the walk's. A select
// on a varying condition is built by the walk itself, at the point where the walk
// builds it (its condition, computed again, finds the terms the program built).
Val TemplateEval::run(const TProgram& p) {
    exec(p, nullptr);
    return file_at(file_, p.result);
}

// The instructions in POp order, for the dispatch table of exec (checked below).
#define CL_POPS(X)                                                                                       \
    X(Option) X(Global) X(Call) X(Add) X(Sub) X(Mul) X(Div) X(Min) X(Max) X(Pow) X(Neg) X(Sqrt) X(Clamp) \
    X(Mix) X(Luminance) X(AddT) X(SubT) X(MulT) X(DivT) X(MinT) X(MaxT) X(PowT) X(NegT) X(SqrtT)       \
    X(ClampT) X(MixT) X(Convert) X(Same) X(Branch) X(Jump) X(Move) X(Walk) X(StoreSlot) X(Guard)        \
    X(StoreField) X(Term) X(Closure) X(ScaleBegin) X(ScaleEnd) X(AddClosures) X(LayerClosures)          \
    X(NullClosure) X(End)

namespace {

constexpr POp kPOpOrder[] = {
#define CL_POP_ENUM(o) POp::o,
    CL_POPS(CL_POP_ENUM)
#undef CL_POP_ENUM
};

constexpr bool in_enum_order() {
    for (size_t i = 0; i < std::size(kPOpOrder); ++i)
        if (uint8_t(kPOpOrder[i]) != i) return false;
    return uint8_t(POp::End) + 1 == std::size(kPOpOrder);
}
static_assert(in_enum_order(), "CL_POPS must list every POp in the enum's order");

}  // namespace

bool TemplateEval::exec(const TProgram& p, Val* fields) {
    // A shipped rule set's program compiled to C++ (compiled_rules.h) runs the same
    // steps without the dispatch.
    if (const CompiledProgram f = rs_.compiled_program(p.begin)) return f(*this, fields);
    // Threaded dispatch: each instruction's code jumps straight to the next one's
    // through the table, and the program's End returns, so a step costs no loop test
    // and no range check (a switch costs both, and one shared, badly predicted jump).
    static void* const kDispatch[] = {
#define CL_POP_LABEL(o) &&op_##o,
        CL_POPS(CL_POP_LABEL)
#undef CL_POP_LABEL
    };
    const PInstr* const code = rs_.pcode.data() + p.begin;
    // Registers come first in the value file: a register's operand is its offset.
    Val* const r = file_;
    Val* const slots = slots_;
    // The instruction running; each step goes on to the next one, jumps to instruction
    // s of the program, or returns.
    const PInstr* in = code;
#define CL_GO() goto* kDispatch[uint8_t(in->op)]
#define CL_STEP(o)                                         \
    op_##o : {                                             \
        const int s = step<POp::o>(*in, r, slots, fields); \
        if (s == kStepNext) {                              \
            ++in;                                          \
            CL_GO();                                       \
        }                                                  \
        if (s >= 0) {                                      \
            in = code + s;                                 \
            CL_GO();                                       \
        }                                                  \
        return s == kStepEnd;                              \
    }
    CL_GO();
    CL_POPS(CL_STEP)
#undef CL_STEP
#undef CL_GO
}
#undef CL_POPS

TermId TemplateEval::new_pconst_term(uint32_t index) {
    memo_.consts_set().push_back(index);
    return consts_[index] = constant_leaf(rs_.pconsts[index].c).intern(m_, rs_.pconst_hashes[index]);
}

void TemplateEval::run_call(const PInstr& in) {
    const size_t n = in.n;
    bool all_const = true;
    FoldValue a[3];
    for (size_t i = 0; i < n; ++i) {
        const Val& x = file_at(file_, in.src[i]);
        all_const = all_const && x.is_const;
        a[i] = x.c;
    }
    const Fn fn = Fn(in.a);
    if (all_const) {
        Val v;
        v.is_const = true;
        if (fold_call(fn, in.type, std::span<const FoldValue>(a, n), v.c)) {
            file_at(file_, in.dst) = v;
            return;
        }
    }
    TermId ids[3];
    for (size_t i = 0; i < n; ++i) ids[i] = operand_term(in.src[i]);
    file_at(file_, in.dst) = make_call(fn, in.type, ids, n);
}

Val TemplateEval::make_call(Fn fn, Type t, const TermId* ids, size_t n) {
    if ((fn == Fn::Eq || fn == Fn::Ne) && n == 2 && m_.term(ids[0]).type == Type::String) {
        // Strings are interned, so equal constants are the same term.
        bool both_const = m_.is_const(ids[0]) && m_.is_const(ids[1]);
        if (ids[0] == ids[1] || both_const) return of_term(m_.const_int((ids[0] == ids[1]) == (fn == Fn::Eq)));
    }
    return of_term(m_.call(fn, t, std::span<const TermId>(ids, n)));
}

TermId TemplateEval::term(const Val& v) {
    if (v.id != kNoTerm) return v.id;
    TermId id = memo_.const_term(v.c);
    if (id != kNoTerm) return id;
    id = intern_constant(m_, v.c);
    memo_.put_const_term(v.c, id);
    return id;
}

TermId TemplateEval::new_constant(int32_t index) {
    TermId& c = consts_[index];
    memo_.consts_set().push_back(uint32_t(index));
    const ConstValue& v = rs_.consts[index];
    switch (v.type) {
        case Type::Int: c = m_.const_int(v.i); break;
        case Type::Float: c = m_.const_float(v.f[0]); break;
        case Type::String: c = v.s_hashed ? m_.const_string(v.s, v.s_hash) : m_.const_string(v.s); break;
        default:
            if (is_triple(v.type)) c = m_.const_triple(v.type, v.f[0], v.f[1], v.f[2]);
            else c = m_.const_float(v.f[0]);  // arrays have no constant form: never reached
            break;
    }
    return c;
}

Val TemplateEval::compute(const TNode& t) {
    const uint32_t* k = rs_.tkids.data() + t.kids;
    switch (t.op) {
        case TOp::Slot: return slots_[t.a];
        case TOp::Const: {
            const ConstValue& v = rs_.consts[t.a];
            if (v.type == Type::Int || v.type == Type::Float || is_triple(v.type)) {
                Val r;
                r.is_const = true;
                r.c = const_fold_value(v);
                return r;
            }
            return of_term(constant(t.a));
        }
        case TOp::Option: {
            float f[3] = {float(option_values_[t.a]), 0, 0};
            return const_val(Type::Float, f);
        }
        case TOp::Global: {
            TermId& g = globals_[t.a];
            if (g == kNoTerm) g = m_.global(GlobalId(t.a));
            return of_term(g);
        }
        case TOp::Call: return call(t, k);
        case TOp::Convert: {
            Val x = val(k[0]);
            if (x.is_const ? x.c.type == t.type : m_.term(x.id).type == t.type) return x;
            if (x.is_const) {
                Val r;
                r.is_const = true;
                if (fold_convert(x.c, t.type, r.c)) return r;
            }
            return of_term(m_.convert(term_at(k[0], x), t.type));
        }
        case TOp::Select: {
            Val c = val(k[0]);
            if (c.is_const) return val(c.c.v[0] != 0 ? k[1] : k[2]);
            TermId a[3] = {term_at(k[0], c), eval(k[1]), eval(k[2])};
            return of_term(m_.call(Fn::Select, t.type, a));
        }
        case TOp::Same: {
            float f[3] = {same_value(val(k[0]), val(k[1])) ? 1.0f : 0.0f, 0, 0};
            return const_val(Type::Int, f);
        }
        case TOp::ArrayMean: {
            TermId x = eval(k[0]);
            const Term& xt = m_.term(x);
            if (xt.op != Op::Call || xt.fn() != Fn::MakeArray || xt.nkids == 0)
                return of_term(m_.const_color(0.5f, 0.5f, 0.5f));
            const uint16_t n = xt.nkids;  // xt moves when the arena grows below
            TermId acc = m_.convert(m_.kid(x, 0), Type::Color);
            for (uint16_t i = 1; i < n; ++i) {
                TermId a[2] = {acc, m_.convert(m_.kid(x, i), Type::Color)};
                acc = m_.call(Fn::Add, Type::Color, a);
            }
            float w = 1.0f / n;
            TermId a[2] = {acc, m_.const_color(w, w, w)};
            return of_term(m_.call(Fn::Mul, Type::Color, a));
        }
        case TOp::Closure: {
            TermId a[kMaxArgs];
            size_t n = std::min<size_t>(t.nkids, kMaxArgs);
            for (size_t i = 0; i < n; ++i) a[i] = eval(k[i]);
            return of_term(m_.closure(uint32_t(t.a), std::span<const TermId>(a, n)));
        }
        case TOp::Scale: return scale(k);
        case TOp::Add: {
            TermId a = eval(k[0]);
            return of_term(add_closures(a, eval(k[1])));
        }
        case TOp::Layer: {
            TermId top = eval(k[0]);
            return of_term(m_.layer(top, eval(k[1])));
        }
        case TOp::Null: return of_term(m_.null_closure());
    }
    return of_term(m_.null_closure());
}

Val TemplateEval::call(const TNode& t, const uint32_t* k) {
    // Most calls have at most 3 arguments; their small frame keeps the recursion's
    // stack in cache.
    if (t.nkids <= 3) return call_n<3>(t, k);
    return call_n<kMaxArgs>(t, k);
}

template <size_t N>
Val TemplateEval::call_n(const TNode& t, const uint32_t* k) {
    Buffer<Val, N> a;
    size_t n = std::min<size_t>(t.nkids, N);
    bool all_const = n > 0 && n <= kMaxFoldArgs;
    for (size_t i = 0; i < n; ++i) {
        a.set(i, val(k[i]));
        all_const = all_const && a[i].is_const;
    }
    Fn fn = Fn(t.a);
    if (all_const) {
        Buffer<FoldValue, std::min(N, kMaxFoldArgs)> in;
        for (size_t i = 0; i < n; ++i) in.set(i, a[i].c);
        Val r;
        r.is_const = true;
        if (fold_call(fn, t.type, std::span<const FoldValue>(in.data(), n), r.c)) return r;
    }
    TermId ids[N];
    for (size_t i = 0; i < n; ++i) ids[i] = term_at(k[i], a[i]);
    return make_call(fn, t.type, ids, n);
}

const Val* TemplateEval::slot_weight(uint32_t node) const {
    const TNode& t = rs_.tnodes[node];
    if (t.op == TOp::Slot) return &slots_[t.a];
    if (t.op != TOp::Convert) return nullptr;
    const TNode& x = rs_.tnodes[rs_.tkids[t.kids]];
    return x.op == TOp::Slot ? &slots_[x.a] : nullptr;
}

Val TemplateEval::scale(const uint32_t* k) {
    // Material::scale returns the null closure for a zero weight and the closure for a
    // unit weight; deciding on the folded weight first skips building what it drops.
    // Most weights of a realisation are a field, converted to a colour, and most fields
    // are 0 or 1: read off the slot, which the conversion keeps zero or one, without
    // running the conversion's program (a constant conversion builds no term, so
    // skipping it leaves the arena as it was).
    if (const Val* s = rs_.realise_shortcuts ? slot_weight(k[0]) : nullptr; s && s->is_const) {
        if (const_zero(*s)) return of_term(m_.null_closure());
        if (const_one(*s)) return val(k[1]);
    }
    Val w = val(k[0]);
    if (const_zero(w)) return of_term(m_.null_closure());
    if (const_one(w)) return val(k[1]);
    TermId wt = term_at(k[0], w);
    return of_term(m_.scale(wt, eval(k[1])));
}

}  // namespace cl::rw
