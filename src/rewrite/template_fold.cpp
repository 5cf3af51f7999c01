#include "rewrite/template_eval.h"

#include <cmath>

#include "algebra/scalar_kernels.h"

// The folds of constants that the template evaluator and the template optimiser share.
namespace cl::rw {

namespace {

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

bool comparison(Fn fn) {
    switch (fn) {
        case Fn::Eq: case Fn::Ne: case Fn::Lt: case Fn::Le: case Fn::Gt: case Fn::Ge: return true;
        default: return false;
    }
}

// fold_value's comparison (every component of triples), with fold_builtin's refusal of
// strings and NaN/Inf, without its dispatch: the rules compare on every blend of
// normals. test_template_optimise.cpp checks it against fold_builtin, bit for bit.
bool fold_comparison(Fn fn, Type t, const FoldValue& x, const FoldValue& y, FoldValue& out) {
    if (x.type == Type::String || y.type == Type::String) return false;
    const Fn per = fn == Fn::Ne ? Fn::Eq : fn;
    const int m = is_triple(x.type) || is_triple(y.type) ? 3 : 1;
    float c[3];
    for (int l = 0; l < m; ++l) {
        const float a[2] = {x.v[l], y.v[l]};
        if (!k::scalar(per, a, 2, false, c[l])) return false;
    }
    float r = m == 3 ? k::all3(c[0], c[1], c[2]) : c[0];
    if (fn == Fn::Ne) r = k::not_(r);
    if (!std::isfinite(r)) return false;
    out.type = t;
    out.v[0] = out.v[1] = out.v[2] = r;
    out = normalised(out);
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
    if (args.size() == 2 && comparison(fn)) return fold_comparison(fn, t, args[0], args[1], out);
    if (args.empty() || args.size() > kMaxFoldArgs || !builtin_info(fn).foldable) return false;
    if (!fold_builtin(fn, t, args, out)) return false;
    out.type = t;
    out = normalised(out);
    return true;
}

bool fold_convert(const FoldValue& x, Type t, FoldValue& out) {
    // Cast is foldable (builtins.h), so a cast to a triple folds as fold_builtin's would.
    if (is_triple(t) && x.type != Type::String) return fold_to_triple(x, t, out);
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

}  // namespace cl::rw
