#pragma once
// Partial evaluation of the function graph, between rewriting and baking:
//  - classify every term by what it varies with (constant, a uniform shader
//    parameter, UV, or position/normal/view);
//  - fold texture() of a file that is constant over its domain, then re-fold
//    everything that depended on it (Material::call folds constant arguments).
//
// "Constant over the domain": every channel's range over all texels of MIP level 0,
// after conversion to scene-linear, is at most kConstantTextureEpsilon times
// max(1, |mean|). The folded value is the mean. A lookup whose wrap mode is "black"
// (or "default", which OIIO resolves to black for files that name no wrap) is only
// folded when its coordinates are u and v themselves, which stay inside [0, 1].
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "algebra/material.h"
#include "eval/evaluator.h"

namespace cl::eval {

constexpr float kConstantTextureEpsilon = 1e-4f;

// Ordered: the variation of a call is the largest of its arguments'.
enum class Variation : uint8_t {
    Constant,  // a Const term (after folding)
    Uniform,   // depends on shader parameters (Param terms) or time, the same at every point
    UV,        // varies over the surface parameterisation u, v only: bakeable over UV
    Position,  // depends on P, N, Ng, I, dPdu, dPdv (or backfacing): needs a mesh to bake
};
const char* variation_name(Variation v);  // "constant", "uniform", "uv", "position"

// The variation of every term of the arena, indexed by term id (one forward pass).
// Closure terms get the largest variation of their arguments.
std::vector<Variation> classify(const Material& m);
Variation classify(const Material& m, TermId t);

struct FoldReport {
    struct Folded {
        TermId texture_call;  // the texture() term
        std::string file;     // resolved path
        float value[3];       // the constant it folded to
    };
    std::vector<Folded> textures;
};

// Folds constant texture() lookups in the graph below each root and re-folds what
// depends on them. Returns the new term for each root (the same id when nothing
// changed). Function terms only; closure roots are rebuilt with the canonicalising
// builder. Files that cannot be opened are left alone (the evaluator reports them).
std::vector<TermId> fold_constant_textures(Material& m, std::span<const TermId> roots, const CompileOptions& opt,
                                           FoldReport* report = nullptr);

// Rebuilds `root` with the substitutions applied (old term -> new term), re-folding
// calls whose arguments became constant. Shared by the baker.
TermId substitute(Material& m, TermId root, const std::unordered_map<TermId, TermId>& subst);

}  // namespace cl::eval
