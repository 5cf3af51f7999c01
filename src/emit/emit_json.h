#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "algebra/material.h"
#include "core/source_manager.h"

namespace cl {

// The material as JSON: the closure tree and the function graph it uses, as one list
// of terms. The format (stable; keys always in this order):
//
// {
//   "name": "matte", "kind": "surface", "source": "matte.osl",
//   "params":  [{"name": "Kd", "type": "float", "output": false, "default": 3,
//                "metadata": {"help": "..."}}],           default: a term id or null
//   "outputs": [{"name": "Ci", "value": 7}],
//   "root": 7,                                             the closure term id, or null
//   "terms": [                                             children before parents
//     {"id": 0, "op": "global", "type": "normal", "value": "N", "kids": [], "loc": null},
//     {"id": 1, "op": "const", "type": "float", "value": 0.5, "kids": [],
//      "loc": {"file": "matte.osl", "line": 4, "col": 17}},
//     {"id": 2, "op": "call", "type": "float", "fn": "__mul", "kids": [1, 1], "loc": ...},
//     {"id": 5, "op": "closure", "type": "closure color", "closure": "diffuse",
//      "args": ["N", "label"], "kids": [0, 3], "loc": ...},
//     {"id": 6, "op": "scale", ...}, {"op": "sum"}, {"op": "layer"}
//   ],
//   "notes": ["..."]
// }
//
// Only the terms reachable from the outputs, the root and the parameter defaults are
// listed, so dead terms of the arena do not show. They are numbered 0..n-1 in the
// order of a depth-first walk from those roots (in that order), each term after its
// children, which it visits in argument order: the ids depend on the DAG alone, not
// on the order in which a rewrite built the terms. (Earlier builds numbered the ids by
// arena order; the list was, and is, children before parents.)
// "value": int and float constants are numbers (floats in their shortest round-trip
// spelling), triples [x, y, z], strings strings, globals their name, params
// {"param": "Kd", "index": 0}. "args" names a closure's children (params then keywords).
// "loc" names the file when a SourceManager is given, else gives its numeric id.
nlohmann::ordered_json material_to_json(const Material& m, const SourceManager* sm = nullptr);
std::string emit_json(const Material& m, const SourceManager* sm = nullptr, int indent = 2);

}  // namespace cl
