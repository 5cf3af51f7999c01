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
#include "algebra/fold.h"
#include "algebra/material.h"
#include "rewrite/rule_set.h"

namespace cl::rw {

struct Val {
    TermId id = kNoTerm;  // the term, when there is one
    bool is_const = false;
    FoldValue c;          // the value when is_const (type, broadcast scalars)
};

class TemplateEval {
public:
    static constexpr size_t kMaxArgs = 48;

    TemplateEval(Material& m, const RuleSet& rs, TermId* const_cache, TermId* option_cache, const double* option_values);

    void set_slots(const TermId* slots) { slots_ = slots; }
    Val val(uint32_t node);
    TermId eval(uint32_t node) { return term(val(node)); }
    TermId term(const Val& v);

private:
    Val of_term(TermId t) const;
    TermId constant(int32_t index);

    Material& m_;
    const RuleSet& rs_;
    TermId* consts_;
    TermId* options_;
    const double* option_values_;
    const TermId* slots_ = nullptr;
    TermId globals_[size_t(GlobalId::Count)];
};

}  // namespace cl::rw
