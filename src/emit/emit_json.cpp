#include "emit/emit_json.h"

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace cl {
namespace {

using Json = nlohmann::ordered_json;

// A float as the double with the same shortest spelling (0.1f -> 0.1, not 0.100000001).
double json_float(float v) { return std::stod(fmt::format("{}", v)); }

Json json_loc(SourceLoc loc, const SourceManager* sm) {
    if (!loc.valid()) return nullptr;
    Json j;
    if (sm)
        j["file"] = sm->name(loc.file);
    else
        j["file"] = loc.file;
    j["line"] = loc.line;
    j["col"] = loc.col;
    return j;
}

Json json_value(const Material& m, TermId id) {
    const Term& t = m.term(id);
    if (t.op == Op::Global) return std::string(global_name(t.global()));
    if (t.op == Op::Param) {
        auto i = static_cast<size_t>(t.ival);
        return Json{{"param", i < m.params.size() ? m.params[i].name : ""}, {"index", i}};
    }
    if (t.type == Type::String) return m.const_str(id);
    if (t.type == Type::Int) return t.ival;
    if (is_triple(t.type)) return Json::array({json_float(t.f[0]), json_float(t.f[1]), json_float(t.f[2])});
    if (!std::isfinite(t.f[0])) return fmt::format("{}", t.f[0]);  // JSON has no inf/nan
    return json_float(t.f[0]);
}

}  // namespace

Json material_to_json(const Material& m, const SourceManager* sm) {
    std::vector<TermId> roots;
    for (const ShaderOutput& o : m.outputs)
        if (o.value != kNoTerm) roots.push_back(o.value);
    if (m.root != kNoTerm) roots.push_back(m.root);
    for (const ShaderParam& p : m.params)
        if (p.default_value != kNoTerm) roots.push_back(p.default_value);
    // Numbered in the order of a depth-first walk from the roots, children first in
    // argument order: the numbering depends on the DAG alone, not on the order in
    // which the arena happened to build its terms. Iterative, for deep DAGs.
    std::vector<int64_t> renum(m.size(), -1);
    std::vector<TermId> order;
    std::vector<std::pair<TermId, uint32_t>> stack;  // term, next child to visit
    constexpr int64_t kOnStack = -2;
    for (TermId r : roots) {
        if (r >= m.size() || renum[r] != -1) continue;
        renum[r] = kOnStack;
        stack.push_back({r, 0});
        while (!stack.empty()) {
            auto& [id, next_kid] = stack.back();
            if (next_kid < m.term(id).nkids) {
                TermId k = m.kid(id, next_kid++);
                if (renum[k] == -1) {
                    renum[k] = kOnStack;
                    stack.push_back({k, 0});  // may move `id`: not used again below
                }
                continue;
            }
            renum[id] = int64_t(order.size());
            order.push_back(id);
            stack.pop_back();
        }
    }
    auto ref = [&](TermId id) -> Json {
        if (id == kNoTerm || id >= m.size()) return nullptr;
        return renum[id];
    };

    Json j;
    j["name"] = m.name;
    j["kind"] = m.kind;
    j["source"] = m.source_path;
    Json params = Json::array();
    for (const ShaderParam& p : m.params) {
        Json jp;
        jp["name"] = p.name;
        jp["type"] = std::string(type_name(p.type));
        jp["output"] = p.is_output;
        jp["default"] = ref(p.default_value);
        Json md = Json::object();
        for (const auto& [k, v] : p.metadata) md[k] = v;
        jp["metadata"] = std::move(md);
        params.push_back(std::move(jp));
    }
    j["params"] = std::move(params);
    Json outputs = Json::array();
    for (const ShaderOutput& o : m.outputs) outputs.push_back(Json{{"name", o.name}, {"value", ref(o.value)}});
    j["outputs"] = std::move(outputs);
    j["root"] = ref(m.root);

    Json terms = Json::array();
    for (TermId id : order) {
        const Term& t = m.term(id);
        Json jt;
        jt["id"] = renum[id];
        jt["op"] = op_name(t.op);
        jt["type"] = std::string(type_name(t.type));
        if (t.op == Op::Call) jt["fn"] = std::string(builtin_info(t.fn()).name);
        if (t.op == Op::Closure) {
            const ClosureDecl& d = m.closure_decl(static_cast<uint32_t>(t.ival));
            jt["closure"] = d.name;
            Json names = Json::array();
            for (const ClosureParam& p : d.params) names.push_back(p.name);
            for (const ClosureParam& p : d.keywords) names.push_back(p.name);
            jt["args"] = std::move(names);
        }
        if (t.op == Op::Const || t.op == Op::Global || t.op == Op::Param) jt["value"] = json_value(m, id);
        Json kids = Json::array();
        for (TermId k : m.kids(id)) kids.push_back(renum[k]);
        jt["kids"] = std::move(kids);
        jt["loc"] = json_loc(t.loc, sm);
        terms.push_back(std::move(jt));
    }
    j["terms"] = std::move(terms);
    j["notes"] = m.notes;
    return j;
}

std::string emit_json(const Material& m, const SourceManager* sm, int indent) {
    // Strings from OSL escapes may hold invalid UTF-8; those bytes become U+FFFD.
    return material_to_json(m, sm).dump(indent, ' ', false, Json::error_handler_t::replace) + "\n";
}

}  // namespace cl
