#pragma once
#include <string>

#include "algebra/material.h"

namespace cl {

// A human-readable view of the material's root closure, one node per line:
//
//   surface glossy_glass: Ci
//   sum
//     0.5 * diffuse(N: N)
//     layer
//       top:  color(0.1, 0.2, 0.3) * sheen_bsdf(N: N, albedo: %12, roughness: 0.3)
//       base: oren_nayar_diffuse_bsdf(N: N, albedo: %12, roughness: 0.0)
//   where
//     %12 = texture("wood.tx", u, v)
//
// Closure arguments are inline OSL expressions, named by parameter (keywords only when
// not their default). A function sub-term used more than once is shown once, under
// `where`, as %<id>. A closure sub-term met again is printed as "(#id, shown above)".
std::string emit_tree(const Material& m);

}  // namespace cl
