#pragma once
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "algebra/types.h"

namespace cl {

// How a built-in's result type follows from its arguments.
//  Widest:  the widest argument type (int < float < triple); componentwise maths.
//  Float/Int/Vector/Color: always that type.
//  Context: chosen by the front-end from where the value goes (texture, noise, select,
//           make_triple, cast); the term's type records it.
enum class ResultRule : uint8_t { Widest, Float, Int, Vector, Color, Context };

// Every function-graph operation. Operators are built-ins too, so one table serves
// the front-end (names, arity, typing), the folder, the evaluator and the printers.
// X(enum, osl name, min args, max args, result rule, foldable on constants)
#define CL_BUILTINS(X)                                   \
    /* operators */                                      \
    X(Neg, "__neg", 1, 1, Widest, true)                  \
    X(Add, "__add", 2, 2, Widest, true)                  \
    X(Sub, "__sub", 2, 2, Widest, true)                  \
    X(Mul, "__mul", 2, 2, Widest, true)                  \
    X(Div, "__div", 2, 2, Widest, true)                  \
    X(Mod, "__mod", 2, 2, Widest, true)                  \
    X(Eq, "__eq", 2, 2, Int, true)                       \
    X(Ne, "__ne", 2, 2, Int, true)                       \
    X(Lt, "__lt", 2, 2, Int, true)                       \
    X(Le, "__le", 2, 2, Int, true)                       \
    X(Gt, "__gt", 2, 2, Int, true)                       \
    X(Ge, "__ge", 2, 2, Int, true)                       \
    X(And, "__and", 2, 2, Int, true)                     \
    X(Or, "__or", 2, 2, Int, true)                       \
    X(Not, "__not", 1, 1, Int, true)                     \
    X(Select, "__select", 3, 3, Context, true)           \
    X(MakeTriple, "__triple", 3, 3, Context, true)       \
    X(Cast, "__cast", 1, 1, Context, true)               \
    X(Comp, "__comp", 2, 2, Float, true)                 \
    X(MakeArray, "__array", 0, 64, Context, false)       \
    X(MakeMatrix, "__matrix", 16, 16, Context, false)    \
    /* math */                                           \
    X(Sin, "sin", 1, 1, Widest, true)                    \
    X(Cos, "cos", 1, 1, Widest, true)                    \
    X(Tan, "tan", 1, 1, Widest, true)                    \
    X(Asin, "asin", 1, 1, Widest, true)                  \
    X(Acos, "acos", 1, 1, Widest, true)                  \
    X(Atan, "atan", 1, 1, Widest, true)                  \
    X(Atan2, "atan2", 2, 2, Widest, true)                \
    X(Sinh, "sinh", 1, 1, Widest, true)                  \
    X(Cosh, "cosh", 1, 1, Widest, true)                  \
    X(Tanh, "tanh", 1, 1, Widest, true)                  \
    X(Exp, "exp", 1, 1, Widest, true)                    \
    X(Exp2, "exp2", 1, 1, Widest, true)                  \
    X(Expm1, "expm1", 1, 1, Widest, true)                \
    X(Log, "log", 1, 2, Widest, true)                    \
    X(Log2, "log2", 1, 1, Widest, true)                  \
    X(Log10, "log10", 1, 1, Widest, true)                \
    X(Pow, "pow", 2, 2, Widest, true)                    \
    X(Sqrt, "sqrt", 1, 1, Widest, true)                  \
    X(InverseSqrt, "inversesqrt", 1, 1, Widest, true)    \
    X(Cbrt, "cbrt", 1, 1, Widest, true)                  \
    X(Abs, "abs", 1, 1, Widest, true)                    \
    X(Fabs, "fabs", 1, 1, Widest, true)                  \
    X(Sign, "sign", 1, 1, Widest, true)                  \
    X(Floor, "floor", 1, 1, Widest, true)                \
    X(Ceil, "ceil", 1, 1, Widest, true)                  \
    X(Round, "round", 1, 1, Widest, true)                \
    X(Trunc, "trunc", 1, 1, Widest, true)                \
    X(Fmod, "fmod", 2, 2, Widest, true)                  \
    X(Min, "min", 2, 2, Widest, true)                    \
    X(Max, "max", 2, 2, Widest, true)                    \
    X(Clamp, "clamp", 3, 3, Widest, true)                \
    X(Mix, "mix", 3, 3, Widest, true)                    \
    X(Step, "step", 2, 2, Widest, true)                  \
    X(Smoothstep, "smoothstep", 3, 3, Widest, true)      \
    X(Linearstep, "linearstep", 3, 3, Widest, true)      \
    X(SmoothLinearstep, "smooth_linearstep", 4, 4, Widest, true) \
    X(Radians, "radians", 1, 1, Widest, true)            \
    X(Degrees, "degrees", 1, 1, Widest, true)            \
    X(Hypot, "hypot", 2, 3, Float, true)                 \
    X(Erf, "erf", 1, 1, Widest, true)                    \
    X(Erfc, "erfc", 1, 1, Widest, true)                  \
    X(IsNan, "isnan", 1, 1, Int, true)                   \
    X(IsInf, "isinf", 1, 1, Int, true)                   \
    X(IsFinite, "isfinite", 1, 1, Int, true)             \
    /* geometry and colour */                            \
    X(Dot, "dot", 2, 2, Float, true)                     \
    X(Cross, "cross", 2, 2, Vector, true)                \
    X(Length, "length", 1, 1, Float, true)               \
    X(Distance, "distance", 2, 2, Float, true)           \
    X(Normalize, "normalize", 1, 1, Widest, true)        \
    X(Faceforward, "faceforward", 2, 3, Widest, true)    \
    X(Reflect, "reflect", 2, 2, Widest, true)            \
    X(Refract, "refract", 3, 3, Widest, true)            \
    X(Rotate, "rotate", 3, 4, Widest, true)              \
    X(Luminance, "luminance", 1, 1, Float, true)         \
    X(Transform, "transform", 2, 3, Context, false)      \
    X(Transformc, "transformc", 2, 3, Color, false)      \
    X(Blackbody, "blackbody", 1, 1, Color, false)        \
    X(Wavelength, "wavelength_color", 1, 1, Color, false)\
    /* patterns and lookups (varying; never folded) */   \
    X(Noise, "noise", 1, 14, Context, false)             \
    X(Snoise, "snoise", 1, 13, Context, false)           \
    X(Pnoise, "pnoise", 2, 15, Context, false)           \
    X(Psnoise, "psnoise", 2, 14, Context, false)         \
    X(Cellnoise, "cellnoise", 1, 2, Context, false)      \
    X(Hashnoise, "hashnoise", 1, 2, Context, false)      \
    X(Texture, "texture", 3, 40, Context, false)         \
    X(Texture3d, "texture3d", 2, 40, Context, false)     \
    X(Environment, "environment", 2, 40, Context, false) \
    /* derivatives and renderer queries: constants here (documented) */ \
    X(Dx, "Dx", 1, 1, Widest, false)                     \
    X(Dy, "Dy", 1, 1, Widest, false)                     \
    X(Area, "area", 1, 1, Float, false)                  \
    X(FilterWidth, "filterwidth", 1, 1, Widest, false)   \
    X(CalculateNormal, "calculatenormal", 1, 1, Vector, false) \
    X(Backfacing, "backfacing", 0, 0, Int, false)        \
    X(Raytype, "raytype", 1, 1, Int, false)              \
    X(GetAttribute, "getattribute", 2, 4, Int, false)   \
    X(SurfaceArea, "surfacearea", 0, 0, Float, false)    \
    /* integer bit operators (front-end: checkerboard's `int(a) ^ int(b)`) */ \
    X(BitAnd, "__bitand", 2, 2, Int, true)               \
    X(BitOr, "__bitor", 2, 2, Int, true)                 \
    X(BitXor, "__bitxor", 2, 2, Int, true)               \
    X(Shl, "__shl", 2, 2, Int, true)                     \
    X(Shr, "__shr", 2, 2, Int, true)                     \
    X(BitNot, "__bitnot", 1, 1, Int, true)

enum class Fn : uint16_t {
#define CL_FN_ENUM(e, n, lo, hi, r, f) e,
    CL_BUILTINS(CL_FN_ENUM)
#undef CL_FN_ENUM
    Count
};

struct BuiltinInfo {
    Fn fn;
    std::string_view name;
    uint8_t min_args, max_args;
    ResultRule result;
    bool foldable;
};

const BuiltinInfo& builtin_info(Fn f);
std::optional<Fn> builtin_from_name(std::string_view name);  // user-visible names only
// The result type for the argument types, for rules other than Context.
Type builtin_result_type(Fn f, std::span<const Type> args);
// Widest of numeric types: int < float < triple (first triple type wins).
Type widest_type(std::span<const Type> args);

}  // namespace cl
