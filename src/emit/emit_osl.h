#pragma once
#include <string>

#include "algebra/material.h"

namespace cl {

// Canonical OSL source for a material, which the front-end reads back into the same DAG:
//
//   closure color thinlayer(...) [[ int builtin = 1 ]];     opaque closures, if any
//   surface NAME(                                            the material's kind and name
//       float Kd = 0.5,                                      parameters with their defaults
//       output closure color out = 0)                        output parameters
//   {
//       color t0 = texture("a.tx", u, v);                   shared / context-typed terms
//       out = 0.5 * diffuse(N) + t0 * ...;                  every output; Ci = ... for Ci
//   }
//
// Terms used more than once (other than constants, globals and parameters) become local
// variables t0, t1, ... in id order (so the text does not depend on arena ids); calls whose type OSL takes from the context
// (texture, noise, ...) and arrays are always locals, so the declaration carries the
// type. Operators print infix with minimal parentheses, constants exactly (shortest
// round-trip), closure keyword arguments only when they differ from the catalog default.
std::string emit_osl(const Material& m);

}  // namespace cl
