#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "algebra/material.h"

namespace cl::emit {

// Reachability and use counts of the terms under a set of roots, computed in one
// backward pass over the ids (parents have larger ids than their children).
class TermUses {
public:
    TermUses(const Material& m, std::span<const TermId> roots);

    bool reachable(TermId id) const { return uses_[id] > 0; }
    // References from reachable parents, plus one per appearance among the roots.
    uint32_t uses(TermId id) const { return uses_[id]; }
    // Whether a printer should bind the term to a name: shared non-trivial terms, and
    // terms whose OSL type only the context gives (texture, noise ...), arrays, and getattribute()
    // (whose value comes back through a variable).
    bool wants_local(TermId id) const;
    // Constants, globals and parameters print as short as any name.
    bool trivial(TermId id) const;

private:
    const Material& m_;
    std::vector<uint32_t> uses_;
};

}  // namespace cl::emit
