#include "emit/lobe_count.h"

#include <vector>

namespace cl::emit {

size_t count_lobes(const Material& m, TermId root) {
    if (root == kNoTerm || !m.term(root).is_closure()) return 0;
    // Children have smaller ids than parents: one forward pass up to root.
    std::vector<size_t> lobes(root + 1, 0);
    for (TermId id = 0; id <= root; ++id) {
        const Term& t = m.term(id);
        switch (t.op) {
            case Op::Closure: lobes[id] = 1; break;
            case Op::Scale: lobes[id] = lobes[m.kid(id, 1)]; break;
            case Op::Sum:
            case Op::Layer:
                for (TermId k : m.kids(id)) lobes[id] += lobes[k];
                break;
            default: break;
        }
    }
    return lobes[root];
}

}  // namespace cl::emit
