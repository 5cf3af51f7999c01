#pragma once
// A rewritten material as canonical text, for comparing two builds whose arenas may
// order their terms differently (bench_rewrite --dump-canonical): the terms reachable
// from the outputs and the root, numbered by a depth-first walk from them (children
// first, in argument order), so that equal DAGs print equal text whatever their arena
// ids. Strings print by value, constants exactly (floats as their bit patterns too),
// closures by name. Uses only Material's public interface, so that the same file can
// be compiled against an older tree for the other side of a comparison.
#include <fmt/format.h>

#include <bit>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "algebra/material.h"

namespace cl::bench {

inline std::string canonical_dump(const Material& m) {
    std::vector<TermId> roots;
    for (const ShaderOutput& o : m.outputs)
        if (o.value != kNoTerm) roots.push_back(o.value);
    if (m.root != kNoTerm) roots.push_back(m.root);
    std::vector<int64_t> num(m.size(), -1);
    std::vector<TermId> order;
    std::vector<std::pair<TermId, uint32_t>> stack;
    for (TermId r : roots) {
        if (r >= m.size() || num[r] != -1) continue;
        num[r] = -2;
        stack.push_back({r, 0});
        while (!stack.empty()) {
            const TermId id = stack.back().first;
            const uint32_t next = stack.back().second;
            if (next < m.term(id).nkids) {
                ++stack.back().second;
                const TermId k = m.kid(id, next);
                if (num[k] == -1) {
                    num[k] = -2;
                    stack.push_back({k, 0});
                }
                continue;
            }
            num[id] = int64_t(order.size());
            order.push_back(id);
            stack.pop_back();
        }
    }
    auto exact = [](float f) { return fmt::format("{}/{:08x}", f, std::bit_cast<uint32_t>(f)); };
    std::string out;
    for (TermId id : order) {
        const Term& t = m.term(id);
        out += fmt::format("{} {} {}", num[id], op_name(t.op), type_name(t.type));
        switch (t.op) {
            case Op::Const:
                if (t.type == Type::String) out += fmt::format(" \"{}\"", m.const_str(id));
                else if (t.type == Type::Int) out += fmt::format(" {}", t.ival);
                else out += " " + exact(t.f[0]) + " " + exact(t.f[1]) + " " + exact(t.f[2]);
                break;
            case Op::Global: out += fmt::format(" {}", global_name(t.global())); break;
            case Op::Param: out += fmt::format(" param{}", t.ival); break;
            case Op::Call: out += fmt::format(" {}", builtin_info(t.fn()).name); break;
            case Op::Closure: out += " " + m.closure_decl(uint32_t(t.ival)).name; break;
            default: break;
        }
        out += " [";
        for (size_t i = 0; i < t.nkids; ++i) out += fmt::format("{}{}", i ? " " : "", num[m.kid(id, i)]);
        out += "]\n";
    }
    out += "root " + (m.root == kNoTerm ? std::string("none") : std::to_string(num[m.root])) + "\n";
    for (const ShaderOutput& o : m.outputs)
        out += "output " + o.name + " " + (o.value == kNoTerm ? std::string("none") : std::to_string(num[o.value])) + "\n";
    for (const std::string& n : m.notes) out += "note " + n + "\n";
    return out;
}

}  // namespace cl::bench
