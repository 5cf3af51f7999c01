#pragma once
#include <cstddef>

#include "algebra/material.h"

namespace cl::emit {

// Lobes in the closure tree under root: every Closure leaf reached through Sum, Scale
// and Layer, counted once per path (a lobe under two layers counts twice), so that it
// is the size of the tree a renderer evaluates. Linear in the DAG size.
size_t count_lobes(const Material& m, TermId root);

}  // namespace cl::emit
