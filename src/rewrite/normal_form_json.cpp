#include "rewrite/normal_form_json.h"

#include "emit/expr_printer.h"

namespace cl::rw {

nlohmann::ordered_json normal_form_json(const RewriteResult& r, const RuleSet& rs) {
    const Material& m = r.material;
    emit::ExprPrinter printer(m, [](TermId) -> const std::string* { return nullptr; });
    nlohmann::ordered_json j;
    j["target"] = rs.target;
    j["rules"] = rs.path;
    j["normal_form"] = r.form.name;
    nlohmann::ordered_json fields = nlohmann::ordered_json::object();
    for (const FormField& field : r.form.fields) {
        const TermId id = field.term;
        nlohmann::ordered_json f;
        f["type"] = std::string(type_name(m.term(id).type));
        f["expr"] = printer.print(id);
        float v[3];
        if (m.const_value(id, v)) {
            if (is_triple(m.term(id).type)) f["value"] = {v[0], v[1], v[2]};
            else f["value"] = v[0];
        } else {
            f["value"] = nullptr;  // varying: a function expression (bake it, issue 4)
        }
        fields[std::string(field.name)] = std::move(f);
    }
    j["fields"] = std::move(fields);
    j["approximated"] = r.approximated;
    j["rules_applied"] = r.rules_applied;
    return j;
}

}  // namespace cl::rw
