#pragma once
#include <span>

#include "algebra/builtins.h"
#include "algebra/types.h"

namespace cl {

// A constant operand: scalars are broadcast into all three lanes.
struct FoldValue {
    Type type = Type::Float;
    float v[3] = {0, 0, 0};
};

// Evaluates a foldable built-in on constants. Returns false when the call cannot be
// folded (not foldable, or the result would be NaN/Inf: those stay unfolded so the
// evaluator's NaN policy applies and the diagnostic keeps its source location).
bool fold_builtin(Fn fn, Type result, std::span<const FoldValue> args, FoldValue& out);

}  // namespace cl
