#pragma once
// Choosing what to bake when the caller has no list of its own (the `bake` command):
// the computed arguments of the closures of a material.
#include <vector>

#include "bake/baker.h"

namespace cl::bake {

// Every closure argument and closure weight below `root` that is a computed
// expression (a Call term of numeric type: globals, parameters and constants are
// not worth a texture), once per distinct term, named "<closure>_<param>" or
// "<closure>_weight" ("_2", "_3" ... when the name repeats; the numbering counts
// every numeric argument, computed or not, so it follows the closure tree).
std::vector<BakeTarget> closure_argument_targets(const Material& m, TermId root);

// The closure arguments below `root` that are constants already (folded by the
// builder or the rewriter), with the same names; the bake summary lists them.
std::vector<FoldedConstant> constant_arguments(const Material& m, TermId root);

// Replaces the baked and folded terms in m.root and every output of m (in place).
void apply_substitutions(Material& m, const BakeResult& r);

}  // namespace cl::bake
