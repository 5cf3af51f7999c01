// Constant folding of built-in calls. Every value comes from the kernels the
// evaluator runs (algebra/scalar_kernels.h), applied exactly as the evaluator's
// compiler applies them (src/eval/compile.cpp), so a folded constant equals the
// evaluated value bit for bit.
#include "algebra/fold.h"

#include <cmath>

#include "algebra/scalar_kernels.h"

namespace cl {

namespace {

k::V3 v3(const FoldValue& a) { return {a.v[0], a.v[1], a.v[2]}; }

void set_all(FoldValue& out, float x) { out.v[0] = out.v[1] = out.v[2] = x; }
void set3(FoldValue& out, k::V3 r) { out.v[0] = r.x, out.v[1] = r.y, out.v[2] = r.z; }

bool any_triple(std::span<const FoldValue> args) {
    for (const FoldValue& a : args)
        if (is_triple(a.type)) return true;
    return false;
}

bool fold_value(Fn fn, Type result, std::span<const FoldValue> args, FoldValue& out) {
    const int n = static_cast<int>(args.size());
    const int lanes = is_triple(result) ? 3 : 1;
    switch (fn) {
        // Comparisons of triples: all components (the evaluator's TriEq / And chain).
        case Fn::Eq:
        case Fn::Ne:
        case Fn::Lt:
        case Fn::Le:
        case Fn::Gt:
        case Fn::Ge: {
            if (n != 2) return false;
            float c[3];
            const Fn per = fn == Fn::Ne ? Fn::Eq : fn;
            const int m = any_triple(args) ? 3 : 1;
            for (int l = 0; l < m; ++l) {
                const float a[2] = {args[0].v[l], args[1].v[l]};
                if (!k::scalar(per, a, 2, false, c[l])) return false;
            }
            float r = m == 3 ? k::all3(c[0], c[1], c[2]) : c[0];
            set_all(out, fn == Fn::Ne ? k::not_(r) : r);
            return true;
        }
        // Logic and bit operators read the first component only.
        case Fn::And:
        case Fn::Or:
        case Fn::Not:
        case Fn::BitAnd:
        case Fn::BitOr:
        case Fn::BitXor:
        case Fn::Shl:
        case Fn::Shr:
        case Fn::BitNot:
        case Fn::Hypot: {
            float a[3];
            for (int i = 0; i < n && i < 3; ++i) a[i] = args[size_t(i)].v[0];
            float r;
            if (n > 3 || !k::scalar(fn, a, n, false, r)) return false;
            set_all(out, r);
            return true;
        }
        case Fn::MakeTriple:
            if (n != 3) return false;
            for (int l = 0; l < 3; ++l) out.v[l] = args[size_t(l)].v[0];
            return true;
        case Fn::Cast:
            if (n != 1) return false;
            if (lanes == 3) {
                for (int l = 0; l < 3; ++l) out.v[l] = args[0].v[is_triple(args[0].type) ? l : 0];
                return true;
            }
            set_all(out, result == Type::Int && args[0].type != Type::Int ? k::to_int(args[0].v[0]) : args[0].v[0]);
            return true;
        case Fn::Comp: {
            const float i = args[1].v[0];
            if (n != 2 || !(i >= 0.0f && i <= 2.0f)) return false;
            set_all(out, args[0].v[static_cast<int>(i)]);
            return true;
        }
        case Fn::Dot: set_all(out, k::dot(v3(args[0]), v3(args[1]))); return true;
        case Fn::Cross: set3(out, k::cross(v3(args[0]), v3(args[1]))); return true;
        case Fn::Length: set_all(out, k::length(v3(args[0]))); return true;
        case Fn::Distance: set_all(out, k::distance(v3(args[0]), v3(args[1]))); return true;
        case Fn::Normalize: set3(out, k::normalize(v3(args[0]))); return true;
        case Fn::Faceforward:  // the two-argument form reads Ng: not a constant
            if (n != 3) return false;
            set3(out, k::faceforward(v3(args[0]), v3(args[1]), v3(args[2])));
            return true;
        case Fn::Reflect: set3(out, k::reflect(v3(args[0]), v3(args[1]))); return true;
        case Fn::Refract: set3(out, k::refract(v3(args[0]), v3(args[1]), args[2].v[0])); return true;
        case Fn::Rotate:
            if (n == 4) set3(out, k::rotate(v3(args[0]), args[1].v[0], v3(args[2]), v3(args[3])));
            else set3(out, k::rotate(v3(args[0]), args[1].v[0], {0.0f, 0.0f, 0.0f}, v3(args[2])));
            return true;
        case Fn::Luminance: set_all(out, k::luminance(v3(args[0]))); return true;
        case Fn::Blackbody: set3(out, k::blackbody(args[0].v[0])); return true;
        case Fn::Wavelength: set3(out, k::wavelength_color(args[0].v[0])); return true;
        default: {
            // Componentwise: lane l of the result from lane l of the arguments
            // (scalars are broadcast). Int Div/Mod truncate (k::scalar's int_result).
            if (n > 4) return false;
            const bool int_result = result == Type::Int;
            for (int l = 0; l < lanes; ++l) {
                float a[4];
                for (int i = 0; i < n; ++i) a[i] = args[size_t(i)].v[l];
                if (!k::scalar(fn, a, n, int_result, out.v[l])) return false;
            }
            if (lanes == 1) out.v[1] = out.v[2] = out.v[0];
            return true;
        }
    }
}

}  // namespace

bool fold_builtin(Fn fn, Type result, std::span<const FoldValue> args, FoldValue& out) {
    if (!builtin_info(fn).foldable) return false;
    for (const FoldValue& a : args)
        if (a.type == Type::String) return false;
    out.type = result;
    if (!fold_value(fn, result, args, out)) return false;
    for (float x : out.v)
        if (!std::isfinite(x)) return false;
    return true;
}

}  // namespace cl
