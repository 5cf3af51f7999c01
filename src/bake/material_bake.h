#pragma once
// Baking a whole material: every computed closure argument (targets.h) is folded or
// baked (baker.h), and the material is rewritten to read the results. One entry
// point for the `bake` command and for `simplify --bake` (after rewriting), and for
// tests that check a baked material against the unbaked one.
#include <string>
#include <vector>

#include "bake/baker.h"

namespace cl::bake {

// Bakes the closure arguments of m.root (only those named in `only`, when given)
// and substitutes the baked textures and folded constants into m.root and m's
// outputs. The summary's constants list the arguments the bake folded and those
// that were constants already. Throws BakeError, also for a name in `only` that is
// not an argument.
BakeResult bake_material(Material& m, const BakeOptions& opt, const std::vector<std::string>& only = {});

// The names bake_material() would give the arguments it bakes (for --list).
std::vector<std::string> bakeable_arguments(const Material& m);

}  // namespace cl::bake
