// The load-time proofs of a rule set (Kettner 2017, section 2.1, steps 1-4):
//  - totality: every table cell reachable from the catalog and the reachable states
//    ends with an unguarded candidate, so every material has a match;
//  - termination: replacements are normal forms by construction (the compiler
//    rejects anything else), so a single bottom-up pass reaches a normal form;
//  - no dead rules: a rule that every cell tries only after an unguarded one is
//    shadowed, reported at both locations.
#include <fmt/format.h>

#include <cstdlib>

#include "rewrite/compiled_rules.h"
#include "rewrite/rule_compiler.h"
#include "rewrite/rule_parser.h"

namespace cl::rw {

std::string state_pattern(const RuleSet& rs, int state) {
    const NormalForm& n = rs.states[state];
    if (n.fields.empty()) return n.name;
    std::string s = n.name + "(";
    for (size_t i = 0; i < n.fields.size(); ++i) s += (i ? ", " : "") + n.fields[i].name;
    return s + ")";
}

namespace {

std::string leaf_pattern(const ClosureDecl& d) {
    std::string s = d.name + "(";
    for (size_t i = 0; i < d.params.size(); ++i) s += (i ? ", " : "") + d.params[i].name;
    return s + ")";
}

// Result state of a candidate in a cell with children (a, b); -1 if unknown.
int result_of(const RuleSet& rs, const Candidate& c, int a, int b) {
    const Rule& r = rs.rules[c.rule];
    if (r.result_state >= 0) return r.result_state;
    if (r.passthrough < 0) return -1;
    if (r.shape == Shape::Scale) return b;
    int k = r.passthrough ^ (c.swapped ? 1 : 0);
    return k == 0 ? a : b;
}

struct CellRef {
    const Cell* cell;
    std::string pattern;  // shown when the cell is not total
};

}  // namespace

bool check_rules(const RuleSet& rs, Diagnostics& diag) {
    size_t errors = diag.error_count();
    const Catalog& cat = *rs.catalog;
    size_t S = rs.nstates();

    // Reachable states: fixpoint over the leaf results, then the composite cells.
    std::vector<char> reach(S, 0);
    if (rs.null_state >= 0) reach[rs.null_state] = 1;
    for (size_t id = 0; id <= cat.size(); ++id) {
        const Cell& c = rs.leaf[id];
        for (uint32_t i = 0; i < c.count; ++i) {
            int s = result_of(rs, rs.candidates[c.begin + i], -1, -1);
            if (s >= 0) reach[s] = 1;
        }
    }
    for (bool changed = true; changed;) {
        changed = false;
        auto mark = [&](const Cell& c, int a, int b) {
            for (uint32_t i = 0; i < c.count; ++i) {
                int s = result_of(rs, rs.candidates[c.begin + i], a, b);
                if (s >= 0 && !reach[s]) reach[s] = 1, changed = true;
            }
        };
        for (size_t a = 0; a < S; ++a) {
            if (!reach[a]) continue;
            mark(rs.scale[a], -1, int(a));
            for (size_t b = 0; b < S; ++b) {
                if (!reach[b]) continue;
                mark(rs.add_cell(int(a), int(b)), int(a), int(b));
                mark(rs.layer_cell(int(a), int(b)), int(a), int(b));
            }
        }
    }

    // The cells that a material can reach.
    std::vector<CellRef> cells;
    for (const ClosureDecl& d : cat.all()) {
        if (!d.variant.empty() || d.kind == ClosureKind::Combinator) continue;
        cells.push_back({&rs.leaf[d.id], "closure " + leaf_pattern(d)});
    }
    cells.push_back({&rs.leaf[cat.size()], "an opaque closure: any(opaque)"});
    for (size_t a = 0; a < S; ++a) {
        if (!reach[a]) continue;
        cells.push_back({&rs.scale[a], "w * " + state_pattern(rs, int(a))});
        for (size_t b = 0; b < S; ++b) {
            if (!reach[b]) continue;
            if (b >= a)  // a + b and b + a are the same sum; report it once
                cells.push_back({&rs.add_cell(int(a), int(b)),
                                 state_pattern(rs, int(a)) + " + " + state_pattern(rs, int(b))});
            cells.push_back({&rs.layer_cell(int(a), int(b)),
                             "layer(" + state_pattern(rs, int(a)) + ", " + state_pattern(rs, int(b)) + ")"});
        }
    }

    // Totality, and for each rule whether it is live in some reachable cell.
    std::vector<int> live(rs.rules.size(), 0), seen(rs.rules.size(), 0), shadower(rs.rules.size(), -1);
    size_t missing = 0;
    for (const CellRef& ref : cells) {
        const Cell& c = *ref.cell;
        int first_total = -1;
        for (uint32_t i = 0; i < c.count; ++i) {
            const Candidate& cand = rs.candidates[c.begin + i];
            seen[cand.rule] = 1;
            if (first_total >= 0) {
                if (shadower[cand.rule] < 0) shadower[cand.rule] = first_total;
                continue;
            }
            live[cand.rule] = 1;
            if (rs.rules[cand.rule].unconditional()) first_total = cand.rule;
        }
        if (first_total >= 0) continue;
        ++missing;
        if (c.count == 0) {
            diag.error(rs.target_loc, "the table of target '{}' is not total: no rule matches {}; add a rule for that pattern",
                       rs.target, ref.pattern);
        } else {
            const Rule& last = rs.rules[rs.candidates[c.begin + c.count - 1].rule];
            diag.error(rs.target_loc,
                       "the table of target '{}' is not total: every rule for {} is guarded; add an unguarded rule for "
                       "that pattern after rule '{}'",
                       rs.target, ref.pattern, last.name);
        }
    }
    for (size_t i = 0; i < rs.rules.size(); ++i) {
        const Rule& r = rs.rules[i];
        if (!seen[i]) {
            diag.warning(r.loc, "rule '{}' can never match: its pattern only covers states that no rule produces", r.name);
        } else if (!live[i]) {
            const Rule& by = rs.rules[shadower[i]];
            diag.error(r.loc, "rule '{}' is shadowed by the earlier rule '{}', which matches everything it matches",
                       r.name, by.name);
            diag.note(by.loc, "the shadowing rule '{}' is here", by.name);
        }
    }
    for (size_t s = 0; s < S; ++s)
        if (!reach[s])
            diag.warning(rs.states[s].loc, "normal form '{}' is never produced by any rule", rs.states[s].name);
    (void)missing;
    return diag.error_count() == errors;
}

std::unique_ptr<RuleSet> compile_rule_set(uint32_t file, const SourceManager& sm, Diagnostics& diag,
                                          const Catalog& catalog) {
    size_t errors = diag.error_count();
    ast::File f = parse_rule_file(sm, file, diag);
    auto rs = std::make_unique<RuleSet>();
    rs->catalog = &catalog;
    rs->path = sm.name(file);
    rs->target_loc = {file, 1, 1};
    if (diag.error_count() != errors) return nullptr;
    if (!compile_rules(f, *rs, diag)) return nullptr;
    if (!check_rules(*rs, diag)) return nullptr;
    attach_compiled_programs(*rs);
    return rs;
}

std::unique_ptr<RuleSet> load_rule_set(const std::string& path, SourceManager& sm, Diagnostics& diag,
                                       const Catalog& catalog) {
    auto id = sm.load(path);
    if (!id) {
        diag.error({}, "cannot read rule file '{}'", path);
        return nullptr;
    }
    return compile_rule_set(*id, sm, diag, catalog);
}

std::string rules_path_for_target(const std::string& name) {
    const char* env = std::getenv("CLOSURE_LOD_RULES_DIR");
    std::string dir = env && *env ? env : CL_RULES_DIR;
    return dir + "/" + name + ".rules";
}

}  // namespace cl::rw
