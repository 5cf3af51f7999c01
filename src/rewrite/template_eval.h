#pragma once
// Builds the terms of a rule template in a material's arena. Used by the rewriter for
// where-bindings, guards, replacement fields and realisations.
//
// Speed: most rule arithmetic runs on constants (the parameters of the corpus are
// mostly constant). Values are therefore carried as `Val`, a term or a folded constant
// that is interned only when a term is really needed (a field, a closure argument, a
// non-constant operation). Folding uses the arena's own folder (fold_builtin) with the
// arena's conversions, so the terms built are exactly those the Material builder would
// build. No allocation: the caller owns the slot array and the caches.
// A scaled closure whose weight folds to 0 is not built at all (Material::scale would
// drop it anyway), so realising a normal form with empty lobes costs nothing for them.
#include "algebra/fold.h"
#include "algebra/material.h"
#include "rewrite/rule_set.h"

namespace cl::rw {

struct Val {
    TermId id = kNoTerm;  // the term, when there is one
    bool is_const = false;
    FoldValue c;          // the value when is_const (type, broadcast scalars)
};

// Whether two values would be the same term: equal constants (hash-consing merges
// them) or the identical term.
bool same_value(const Val& a, const Val& b);

class TemplateEval {
public:
    static constexpr size_t kMaxArgs = 48;

    TemplateEval(Material& m, const RuleSet& rs, TermId* const_cache, const double* option_values);

    void set_slots(const Val* slots) { slots_ = slots; }
    Val val(uint32_t node);
    TermId eval(uint32_t node) { return term(val(node)); }
    TermId term(const Val& v);
    Val of_term(TermId t) const;

private:
    TermId constant(int32_t index);
    Val call(const TNode& t, const uint32_t* kids);
    Val scale(const uint32_t* kids);

    Material& m_;
    const RuleSet& rs_;
    TermId* consts_;
    const double* option_values_;
    const Val* slots_ = nullptr;
    TermId globals_[size_t(GlobalId::Count)];
};

}  // namespace cl::rw
