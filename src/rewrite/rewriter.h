#pragma once
// The table-driven bottom-up rewriter: one pass over the closure terms reachable from
// the material's closure outputs, in increasing id order (children before parents),
// memoised on term id, so a shared sub-term is rewritten once and the time is linear
// in the size of the closure DAG (the function graph is only read where rules bind
// closure arguments). Each closure node gets the state and field values of a normal
// form from the RuleSet tables; the root's normal form is then realised as catalog
// closures in the same arena.
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "algebra/material.h"
#include "rewrite/rule_set.h"

namespace cl::rw {

// One applied rule, for --trace.
struct TraceEvent {
    uint16_t rule = 0;
    TermId node = kNoTerm;  // the node of the input that the rule rewrote
    int state = -1;         // the normal form it produced
};

struct RewriteOptions {
    // Overrides of the rule set's options (name, value); see check_option_overrides.
    std::vector<std::pair<std::string, double>> overrides;
    std::vector<TraceEvent>* trace = nullptr;   // when set, every applied rule is appended
    std::vector<uint32_t>* rule_hits = nullptr;  // when set (size = rule count), counts per rule
};

// One field of a normal form: its name (the RuleSet's: valid while the rule set
// lives; a copy of each name per rewrite cost more than the rest of building this
// value) and its term. A constant field that the realisation did not need has no term
// yet (kNoTerm) and its value in `value`, until intern_fields() builds it: most fields
// are constants that the realised closures do not use (a zero clearcoat, emission or
// transparency), and interning them cost a tenth of a rewrite.
struct FormField {
    std::string_view name;
    TermId term = kNoTerm;
    FoldValue value;
};

// The normal form the root reached: its state and its fields.
struct NormalFormValue {
    int state = -1;
    std::string name;
    std::vector<FormField> fields;
};

// Builds the terms of the fields that have none yet (rewrite() does it for its result).
void intern_fields(Material& m, NormalFormValue& form);

struct RewriteResult {
    Material material;         // the input's arena plus the new terms; root is the realised form
    NormalFormValue form;      // of material.root
    std::vector<std::string> approximated;  // opaque closures replaced by a fallback rule
    size_t rules_applied = 0;
};

// Empty if every override names an option of `rs`, else a message naming the bad one
// and the valid options.
std::string check_option_overrides(const RuleSet& rs, const std::vector<std::pair<std::string, double>>& overrides);

// Rewrites a copy of `in`. Throws std::invalid_argument for an unknown option override.
RewriteResult rewrite(const Material& in, const RuleSet& rs, const RewriteOptions& opt = {});

// Rewrites `m` in place: new terms are added to its arena, m.root and its closure
// outputs are replaced by their realised normal forms, and notes are appended.
// Returns the root's normal form, whose constant fields may have no term yet (see
// FormField); `approximated` and `applied` report the rest.
NormalFormValue rewrite_in_place(Material& m, const RuleSet& rs, const RewriteOptions& opt,
                                 std::vector<std::string>* approximated = nullptr, size_t* applied = nullptr);

// Builds the terms of a template of `rs` with no slots (a closed expression) in m.
TermId build_template(Material& m, const RuleSet& rs, uint32_t tmpl);

// One line for a trace event: rule name and location, node, and resulting state.
std::string format_trace(const TraceEvent& e, const Material& m, const RuleSet& rs, const Diagnostics& diag);

}  // namespace cl::rw
