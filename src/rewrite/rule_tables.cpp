// The BURS tables of a compiled rule set: for every cell (leaf closure, scale of a
// state, add or layer of two states) the candidate rules in file order. A + B is
// commutative, so an Add rule also covers its mirrored cell with the operands swapped.
#include <algorithm>

#include "rewrite/compiler.h"

namespace cl::rw::detail {

void build_tables(RuleSet& rs) {
    size_t S = rs.nstates();
    auto fill = [&](std::vector<Cell>& cells, size_t n, auto&& candidates_for) {
        cells.assign(n, {});
        for (size_t c = 0; c < n; ++c) {
            cells[c].begin = uint32_t(rs.candidates.size());
            candidates_for(c);
            cells[c].count = uint32_t(rs.candidates.size()) - cells[c].begin;
        }
    };
    auto matches = [](const ChildPattern& p, size_t s) { return p.state < 0 || size_t(p.state) == s; };
    fill(rs.leaf, rs.catalog->size() + 1, [&](size_t c) {
        for (size_t i = 0; i < rs.rules.size(); ++i) {
            const Rule& r = rs.rules[i];
            if (r.shape != Shape::Leaf) continue;
            bool hit = c == rs.catalog->size() ? r.leaf_opaque
                                               : std::find(r.leaf_ids.begin(), r.leaf_ids.end(), c) != r.leaf_ids.end();
            if (hit) rs.candidates.push_back({uint16_t(i), 0});
        }
    });
    fill(rs.scale, S, [&](size_t s) {
        for (size_t i = 0; i < rs.rules.size(); ++i)
            if (rs.rules[i].shape == Shape::Scale && matches(rs.rules[i].child[1], s))
                rs.candidates.push_back({uint16_t(i), 0});
    });
    fill(rs.add, S * S, [&](size_t c) {
        size_t a = c / S, b = c % S;
        for (size_t i = 0; i < rs.rules.size(); ++i) {
            const Rule& r = rs.rules[i];
            if (r.shape != Shape::Add) continue;
            // A + B is commutative: a rule also covers the mirrored cell.
            if (matches(r.child[0], a) && matches(r.child[1], b))
                rs.candidates.push_back({uint16_t(i), 0});
            else if (a != b && matches(r.child[0], b) && matches(r.child[1], a))
                rs.candidates.push_back({uint16_t(i), 1});
        }
    });
    fill(rs.layer, S * S, [&](size_t c) {
        size_t a = c / S, b = c % S;
        for (size_t i = 0; i < rs.rules.size(); ++i) {
            const Rule& r = rs.rules[i];
            if (r.shape == Shape::Layer && matches(r.child[0], a) && matches(r.child[1], b))
                rs.candidates.push_back({uint16_t(i), 0});
        }
    });
}

}  // namespace cl::rw::detail
