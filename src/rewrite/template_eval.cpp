#include "rewrite/template_eval.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <new>
#include <type_traits>

#include "algebra/scalar_kernels.h"

namespace cl::rw {

namespace {

// A folded value in the form Material::fold gives it: ints truncated, floats broadcast.
FoldValue normalised(FoldValue v) {
    if (v.type == Type::Int) v.v[0] = v.v[1] = v.v[2] = float(int(v.v[0]));
    else if (v.type == Type::Float) v.v[1] = v.v[2] = v.v[0];
    return v;
}

Val const_val(Type t, const float f[3]) {
    Val r;
    r.is_const = true;
    r.c.type = t;
    std::copy(f, f + 3, r.c.v);
    r.c = normalised(r.c);
    return r;
}

bool const_zero(const Val& v) { return v.is_const && v.c.v[0] == 0 && v.c.v[1] == 0 && v.c.v[2] == 0; }
bool const_one(const Val& v) { return v.is_const && v.c.v[0] == 1 && v.c.v[1] == 1 && v.c.v[2] == 1; }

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

constexpr size_t kMaxFoldArgs = 8;

// The foldable built-ins that fold_builtin folds lane by lane through k::scalar (the
// default case of fold.cpp's fold_value). Most rule arithmetic is one of these, and
// folding them here skips the generic dispatch; test_template_fold checks that the
// results are fold_builtin's, bit for bit.
bool lanewise(Fn fn) {
    switch (fn) {
        case Fn::Neg: case Fn::Sqrt: case Fn::Add: case Fn::Sub: case Fn::Mul: case Fn::Div:
        case Fn::Min: case Fn::Max: case Fn::Pow: case Fn::Clamp: case Fn::Mix: return true;
        default: return false;
    }
}

// fold_value's lane loop for a float or triple result, with fold_builtin's NaN/Inf rule.
bool fold_lanewise(Fn fn, Type t, std::span<const FoldValue> args, FoldValue& out) {
    const size_t n = args.size();
    if (n == 0 || n > 3) return false;
    const int lanes = is_triple(t) ? 3 : 1;
    for (int l = 0; l < lanes; ++l) {
        float a[3];
        for (size_t i = 0; i < n; ++i) a[i] = args[i].v[l];
        if (!k::scalar(fn, a, int(n), false, out.v[l])) return false;
    }
    if (lanes == 1) out.v[1] = out.v[2] = out.v[0];
    for (float x : out.v)
        if (!std::isfinite(x)) return false;
    out.type = t;
    return true;
}

}  // namespace

bool same_value(const Val& a, const Val& b) {
    if (a.is_const != b.is_const) return false;
    if (!a.is_const) return a.id == b.id;
    return a.c.type == b.c.type && a.c.v[0] == b.c.v[0] && a.c.v[1] == b.c.v[1] && a.c.v[2] == b.c.v[2];
}

bool fold_call(Fn fn, Type t, std::span<const FoldValue> args, FoldValue& out) {
    if (t != Type::Int && lanewise(fn)) return fold_lanewise(fn, t, args, out);
    if (args.empty() || args.size() > kMaxFoldArgs || !builtin_info(fn).foldable) return false;
    if (!fold_builtin(fn, t, args, out)) return false;
    out.type = t;
    out = normalised(out);
    return true;
}

bool fold_convert(const FoldValue& x, Type t, FoldValue& out) {
    if (!fold_builtin(Fn::Cast, t, std::span<const FoldValue>(&x, 1), out)) return false;
    out.type = t;
    out = normalised(out);
    return true;
}

FoldValue const_fold_value(const ConstValue& c) {
    FoldValue v;
    v.type = c.type;
    if (c.type == Type::Int) v.v[0] = v.v[1] = v.v[2] = float(c.i);
    else std::copy(c.f, c.f + 3, v.v);
    return normalised(v);
}

void TemplateMemo::begin_pass(size_t nodes) {
    if (stamp_.size() < nodes) {
        stamp_.resize(nodes, 0);
        val_.resize(nodes);
    }
    pass_ = next();
    app_ = next();
}

uint32_t TemplateMemo::next() {
    if (++clock_ == 0) {
        // The clock wrapped: forget every entry (re-evaluation gives the same values).
        std::fill(stamp_.begin(), stamp_.end(), 0);
        clock_ = 1;
        pass_ = ++clock_;
        return ++clock_;
    }
    return clock_;
}

TemplateEval::TemplateEval(Material& m, const RuleSet& rs, TermId* const_cache, const double* option_values,
                           TemplateMemo& memo)
    : m_(m), rs_(rs), consts_(const_cache), option_values_(option_values), memo_(memo) {
    std::fill(std::begin(globals_), std::end(globals_), kNoTerm);
}

Val TemplateEval::of_term(TermId t) const {
    Val r;
    r.id = t;
    const Term& x = m_.term(t);
    if (x.op == Op::Const && (is_numeric(x.type))) {
        r.is_const = true;
        r.c.type = x.type;
        m_.const_value(t, r.c.v);
    }
    return r;
}

TermId TemplateEval::term(const Val& v) {
    if (v.id != kNoTerm) return v.id;
    switch (v.c.type) {
        case Type::Int: return m_.const_int(int(v.c.v[0]));
        case Type::Float: return m_.const_float(v.c.v[0]);
        default: return m_.const_triple(v.c.type, v.c.v[0], v.c.v[1], v.c.v[2]);
    }
}

TermId TemplateEval::constant(int32_t index) {
    TermId& c = consts_[index];
    if (c != kNoTerm) return c;
    const ConstValue& v = rs_.consts[index];
    switch (v.type) {
        case Type::Int: c = m_.const_int(v.i); break;
        case Type::Float: c = m_.const_float(v.f[0]); break;
        case Type::String: c = m_.const_string(v.s); break;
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
            return of_term(m_.add(a, eval(k[1])));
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
    if ((fn == Fn::Eq || fn == Fn::Ne) && n == 2 && m_.term(ids[0]).type == Type::String) {
        // Strings are interned, so equal constants are the same term.
        bool both_const = m_.is_const(ids[0]) && m_.is_const(ids[1]);
        if (ids[0] == ids[1] || both_const) return of_term(m_.const_int((ids[0] == ids[1]) == (fn == Fn::Eq)));
    }
    return of_term(m_.call(fn, t.type, std::span<const TermId>(ids, n)));
}

Val TemplateEval::scale(const uint32_t* k) {
    // Material::scale returns the null closure for a zero weight and the closure for a
    // unit weight; deciding on the folded weight first skips building what it drops.
    Val w = val(k[0]);
    if (const_zero(w)) return of_term(m_.null_closure());
    if (const_one(w)) return val(k[1]);
    TermId wt = term_at(k[0], w);
    return of_term(m_.scale(wt, eval(k[1])));
}

}  // namespace cl::rw
