#pragma once
// The scene's MaterialLoader backed by the front-end. Header-only on purpose: the
// render stage library does not depend on the front-end; the programs that load scenes
// (the CLI, tests, benchmarks) link both and include this.
#include <fmt/format.h>

#include <memory>
#include <string>

#include "frontend/frontend.h"
#include "render/scene.h"

namespace cl::render {

// OSL text for a JSON parameter override, spelled for the parameter's type.
inline bool override_text(const nlohmann::json& v, Type t, std::string& out) {
    if (v.is_number()) {
        out = fmt::format("{}", v.get<double>());
        return true;
    }
    if (v.is_boolean()) {
        // (std::string, not a literal: g++ 12 raises a false -Wrestrict on literal assignment)
        out = std::string(1, v.get<bool>() ? '1' : '0');
        return true;
    }
    if (v.is_string()) {
        out = nlohmann::json(v.get<std::string>()).dump();  // a quoted, escaped literal
        return true;
    }
    if (v.is_array() && v.size() == 3 && v[0].is_number() && v[1].is_number() && v[2].is_number()) {
        const char* ctor = t == Type::Point ? "point" : t == Type::Vector ? "vector" : t == Type::Normal ? "normal" : "color";
        out = fmt::format("{}({}, {}, {})", ctor, v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
        return true;
    }
    return false;
}

// Loads one material: an expression, or a shader file with the overrides applied
// (the shader is read once to learn the parameter types).
inline std::unique_ptr<Material> load_material_with_frontend(const MaterialSpec& spec, SourceManager& sm,
                                                             Diagnostics& diag) {
    if (!spec.expression.empty()) {
        // The expression's own diagnostics are located in "<expr>"; say where in the
        // scene file that expression is.
        auto m = load_expression(spec.expression, sm, diag);
        if (!m) diag.note(spec.loc, "in this object's closure expression");
        return m;
    }
    FrontendOptions opt;
    opt.include_dirs = default_include_dirs(spec.shader_path);
    if (spec.params.empty()) return load_shader_file(spec.shader_path, sm, diag, opt);
    std::unique_ptr<Material> probe = load_shader_file(spec.shader_path, sm, diag, opt);
    if (!probe) return nullptr;
    for (auto it = spec.params.begin(); it != spec.params.end(); ++it) {
        const ShaderParam* p = nullptr;
        for (const ShaderParam& q : probe->params)
            if (q.name == it.key()) p = &q;
        if (!p) {
            std::string names;
            for (const ShaderParam& q : probe->params) names += (names.empty() ? "" : ", ") + q.name;
            diag.error(spec.loc, "shader '{}' has no parameter '{}' (parameters: {})", probe->name, it.key(), names);
            return nullptr;
        }
        std::string text;
        if (!override_text(it.value(), p->type, text)) {
            diag.error(spec.loc, "parameter '{}': expected a number, a string or [r, g, b]", it.key());
            return nullptr;
        }
        opt.param_overrides.emplace_back(it.key(), text);
    }
    return load_shader_file(spec.shader_path, sm, diag, opt);
}

}  // namespace cl::render
