#include "emit/emit_tree.h"

#include <fmt/format.h>

#include "emit/expr_printer.h"
#include "emit/term_uses.h"

namespace cl {
namespace {

struct Item {
    TermId id;
    int depth;
    std::string label;  // "top: ", "base: " or empty
};

}  // namespace

std::string emit_tree(const Material& m) {
    std::string out = (m.kind.empty() ? "material" : m.kind) + " " + (m.name.empty() ? "-" : m.name);
    const std::string* root_name = nullptr;
    for (const ShaderOutput& o : m.outputs)
        if (o.value == m.root) {
            root_name = &o.name;
            break;
        }
    out += root_name ? ": " + *root_name + "\n" : "\n";
    if (m.root == kNoTerm) return out + "(no closure)\n";

    TermId roots[] = {m.root};
    emit::TermUses uses(m, roots);
    std::vector<std::string> names(m.size());
    std::vector<TermId> shared;
    for (TermId id = 0; id < m.size(); ++id) {
        if (!uses.reachable(id) || m.term(id).is_closure() || uses.trivial(id) || uses.uses(id) < 2)
            continue;
        names[id] = fmt::format("%{}", id);
        shared.push_back(id);
    }
    emit::ExprPrinter expr(m, [&](TermId id) -> const std::string* {
        return names[id].empty() ? nullptr : &names[id];
    });

    // A closure call with its arguments named.
    auto call = [&](TermId id) {
        const ClosureDecl& d = m.closure_decl(static_cast<uint32_t>(m.term(id).ival));
        auto kids = m.kids(id);
        std::string s = d.name + "(";
        bool first = true;
        for (size_t i = 0; i < kids.size(); ++i) {
            const ClosureParam* p = nullptr;
            if (i < d.params.size()) {
                p = &d.params[i];
            } else if (i - d.params.size() < d.keywords.size()) {
                p = &d.keywords[i - d.params.size()];
                if (emit::ExprPrinter::is_default_keyword(m, *p, kids[i])) continue;
            }
            s += (first ? "" : ", ") + (p ? p->name : fmt::format("arg{}", i)) + ": " + expr.print(kids[i]);
            first = false;
        }
        return s + ")";
    };

    std::vector<bool> shown(m.size(), false);
    std::vector<Item> stack{{m.root, 0, ""}};
    while (!stack.empty()) {
        Item it = std::move(stack.back());
        stack.pop_back();
        std::string line(2 * static_cast<size_t>(it.depth), ' ');
        line += it.label;
        TermId id = it.id;
        std::string weight;
        if (m.term(id).op == Op::Scale) {
            weight = expr.print(m.kid(id, 0)) + " * ";
            id = m.kid(id, 1);
        }
        const Term& t = m.term(id);
        bool composite = t.op == Op::Sum ? t.nkids > 0 : t.op == Op::Layer;
        if (!composite) {
            line += weight + (t.op == Op::Closure ? call(id) : expr.print(id));
            out += line + "\n";
            continue;
        }
        line += weight + (t.op == Op::Sum ? "sum" : "layer");
        bool repeated = uses.uses(id) > 1;
        if (repeated && shown[id]) {
            out += line + fmt::format(" (#{}, shown above)\n", id);
            continue;
        }
        shown[id] = true;
        out += line + (repeated ? fmt::format(" #{}\n", id) : "\n");
        auto kids = m.kids(id);
        // Pushed in reverse so that they print in order.
        for (size_t i = kids.size(); i-- > 0;) {
            std::string label = t.op == Op::Layer ? (i == 0 ? "top:  " : "base: ") : "";
            stack.push_back({kids[i], it.depth + 1, std::move(label)});
        }
    }
    if (!shared.empty()) {
        out += "where\n";
        for (TermId id : shared) out += "  " + names[id] + " = " + expr.print_definition(id) + "\n";
    }
    return out;
}

}  // namespace cl
