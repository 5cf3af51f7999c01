#include "emit/emit_osl.h"

#include <fmt/format.h>

#include <unordered_set>

#include "emit/expr_printer.h"
#include "emit/term_uses.h"

namespace cl {
namespace {

using emit::osl_string;
using emit::osl_type;

// The declaration of a variable of type t holding `value` ("color x[8]" for arrays).
std::string declare(const Material& m, Type t, const std::string& name, TermId value) {
    if (t == Type::Array && value != kNoTerm && m.term(value).op == Op::Call &&
        m.term(value).fn() == Fn::MakeArray) {
        auto kids = m.kids(value);
        Type elem = kids.empty() ? Type::Float : m.term(kids[0]).type;
        return fmt::format("{} {}[{}]", osl_type(elem), name, kids.size());
    }
    return osl_type(t) + " " + name;
}

std::string zero_of(Type t) {
    if (t == Type::String) return "\"\"";
    if (t == Type::Matrix) return "matrix(0)";
    return "0";
}

// Metadata values are kept as text; numbers print as int or float, the rest as strings.
std::string metadatum(const std::string& name, const std::string& value) {
    size_t used = 0;
    bool is_int = !value.empty() && value.find_first_not_of("-0123456789") == std::string::npos;
    if (is_int) return fmt::format("int {} = {}", name, value);
    try {
        (void)std::stod(value, &used);
        if (used == value.size() && !value.empty()) return fmt::format("float {} = {}", name, value);
    } catch (const std::exception&) {
    }
    return fmt::format("string {} = {}", name, osl_string(value));
}

std::string closure_prototype(const ClosureDecl& d) {
    std::string out = "closure color " + d.name + "(";
    for (size_t i = 0; i < d.params.size(); ++i) {
        const ClosureParam& p = d.params[i];
        out += (i ? ", " : "") + osl_type(p.type) + " " + p.name;
        if (p.array_len > 0) out += fmt::format("[{}]", p.array_len);
    }
    return out + ") [[ int builtin = 1 ]];\n";
}

// The front-end lowers getattribute(q..., dest) into two terms that differ in a last
// flag child: 1 for the value stored into dest, 0 for the returned status. Both print
// as the call with a variable destination.
std::string getattribute_statements(const Material& m, TermId id, const std::string& name,
                                    emit::ExprPrinter& body, std::unordered_set<std::string>& taken) {
    auto kids = m.kids(id);
    std::string query;
    for (size_t i = 0; i + 1 < kids.size(); ++i) query += (i ? ", " : "") + body.print(kids[i]);
    const Term& flag = m.term(kids.back());
    const Term& t = m.term(id);
    if (flag.op == Op::Const && flag.ival == 1)
        return fmt::format("    {} {} = {};\n    getattribute({}, {});\n", osl_type(t.type), name,
                           zero_of(t.type), query, name);
    std::string dest = name + "_value";
    while (taken.count(dest)) dest += "_";
    taken.insert(dest);
    return fmt::format("    float {} = 0;\n    int {} = getattribute({}, {});\n", dest, name, query,
                       dest);
}

}  // namespace

std::string emit_osl(const Material& m) {
    std::string out;
    for (const ClosureDecl& d : m.opaque_closures()) out += closure_prototype(d);
    if (!out.empty()) out += "\n";

    // Which terms become locals.
    std::vector<TermId> roots;
    for (const ShaderOutput& o : m.outputs)
        if (o.value != kNoTerm) roots.push_back(o.value);
    bool ci_from_root = roots.empty() && m.root != kNoTerm;
    if (ci_from_root) roots.push_back(m.root);
    emit::TermUses uses(m, roots);

    std::unordered_set<std::string> taken;
    for (const ShaderParam& p : m.params) taken.insert(p.name);
    for (int g = 0; g < static_cast<int>(GlobalId::Count); ++g)
        taken.insert(std::string(global_name(static_cast<GlobalId>(g))));
    taken.insert("Ci");
    std::vector<std::string> names(m.size());
    std::vector<TermId> locals;
    for (TermId id = 0; id < m.size(); ++id) {
        if (!uses.reachable(id) || !uses.wants_local(id)) continue;
        std::string n = fmt::format("t{}", locals.size());
        while (taken.count(n)) n += "_";
        taken.insert(n);
        names[id] = std::move(n);
        locals.push_back(id);
    }
    emit::ExprPrinter body(m, [&](TermId id) -> const std::string* {
        return names[id].empty() ? nullptr : &names[id];
    });
    // Defaults are in the parameter scope: printed inline, never through locals.
    emit::ExprPrinter defaults(m, [](TermId) -> const std::string* { return nullptr; });

    // Header. An expression (-e) prints as a surface setting Ci.
    std::string kind = m.kind == "shader" || m.kind == "surface" || m.kind == "volume" ||
                               m.kind == "displacement"
                           ? m.kind
                           : "surface";
    std::string name = m.name.empty() ? "expr" : m.name;
    out += kind + " " + name + "(";
    bool first = true;
    for (const ShaderParam& p : m.params) {
        // Struct-typed parameters (MaterialX's `surfaceshader` inputs) have no term type;
        // their uses were lowered member by member, so they do not appear in the DAG.
        if (p.type == Type::Void) continue;
        out += first ? "\n    " : ",\n    ";
        first = false;
        if (p.is_output) out += "output ";
        out += declare(m, p.type, p.name, p.default_value) + " = ";
        out += p.default_value == kNoTerm ? zero_of(p.type) : defaults.print(p.default_value);
        if (!p.metadata.empty()) {
            out += " [[ ";
            for (size_t k = 0; k < p.metadata.size(); ++k)
                out += (k ? ", " : "") + metadatum(p.metadata[k].first, p.metadata[k].second);
            out += " ]]";
        }
    }
    out += ")\n{\n";

    for (TermId id : locals) {
        const Term& t = m.term(id);
        if (t.op == Op::Call && t.fn() == Fn::GetAttribute) {
            out += getattribute_statements(m, id, names[id], body, taken);
            continue;
        }
        out += "    " + declare(m, t.type, names[id], id) + " = " + body.print_definition(id) + ";\n";
    }
    for (const ShaderOutput& o : m.outputs)
        if (o.value != kNoTerm) out += "    " + o.name + " = " + body.print(o.value) + ";\n";
    if (ci_from_root) out += "    Ci = " + body.print(m.root) + ";\n";
    out += "}\n";
    return out;
}

}  // namespace cl
