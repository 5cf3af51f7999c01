#pragma once
#include <string_view>

namespace cl {

// The part of stdosl.h that is written in OSL rather than built in: functions the
// corpus calls that are neither in the built-in table (algebra/builtins.h) nor closures
// (the catalog). The front-end parses this text once per shader as if it had been
// included, so these functions inline like user functions. Taken from OSL's stdosl.h
// (BSD-3-Clause, Contributors to the Open Shading Language project).
std::string_view stdosl_prelude_source();

// The numeric constants stdosl.h #defines (M_PI ...): name and value.
struct PreludeConstant {
    std::string_view name;
    double value;
};
const PreludeConstant* stdosl_constants(size_t* count);

}  // namespace cl
