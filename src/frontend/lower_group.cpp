// Shader groups: the layers of a group lowered in order into one Material. A layer's
// instance values become parameter overrides; a connection binds the downstream
// parameter to the upstream layer's final output value, so the whole network ends up
// as one term DAG whose root is the last layer's closure.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "frontend/compile.h"
#include "frontend/shader_group.h"

namespace cl {

namespace {

std::string quote(const std::string& s) {
    std::string q = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') q += '\\';
        q += c;
    }
    return q + "\"";
}

// An instance value as OSL source: `0.5`, `color(1, 0, 0)`, `"tex.exr"`, `{1, 2}`.
std::string value_text(const GroupParam& p) {
    int comps = p.components();
    auto element = [&](size_t first) {
        if (p.is_string()) return quote(first < p.values.size() ? p.values[first] : "");
        if (comps == 1) return first < p.values.size() ? p.values[first] : std::string("0");
        std::string s = p.type + "(";
        for (int c = 0; c < comps; ++c) {
            size_t i = first + c;
            s += (c ? ", " : "") + (i < p.values.size() ? p.values[i] : std::string("0"));
        }
        return s + ")";
    };
    if (p.array_length < 0) {
        // A single value for a triple broadcasts, as testrender does.
        if (comps == 3 && p.values.size() == 1) return p.type + "(" + p.values[0] + ")";
        return element(0);
    }
    size_t n = p.array_length > 0 ? static_cast<size_t>(p.array_length) : (p.values.size() + comps - 1) / comps;
    std::string s = "{";
    for (size_t i = 0; i < n; ++i) s += (i ? ", " : "") + element(i * comps);
    return s + "}";
}

// "out", "out.x" or "out[1]" of a layer's outputs.
bool output_value(lower::Lowerer& L, const std::map<std::string, lower::Value>& outs, const std::string& spec,
                  lower::Value& v) {
    std::string name = spec;
    int comp = -1;
    if (auto dot = spec.find('.'); dot != std::string::npos) {
        name = spec.substr(0, dot);
        std::string f = spec.substr(dot + 1);
        comp = f == "x" || f == "r" ? 0 : f == "y" || f == "g" ? 1 : f == "z" || f == "b" ? 2 : -2;
    } else if (auto br = spec.find('['); br != std::string::npos) {
        name = spec.substr(0, br);
        comp = std::atoi(spec.c_str() + br + 1);
    }
    auto it = outs.find(name);
    if (it == outs.end() || comp == -2) return false;
    v = it->second;
    if (comp < 0) return true;
    if (v.type.is_array()) {
        if (comp >= static_cast<int>(v.elems.size())) return false;
        v = lower::Value(v.elems[comp]);
        return true;
    }
    if (!v.type.is_term() || !is_triple(v.type.base) || comp > 2) return false;
    v = lower::Value::of(lower::scalar_type(Type::Float), L.m.component(v.term, comp));
    return true;
}

// The file of a group's shader: <folder>/<shader>.osl, else the .osl file of the
// folder that declares a shader of that name (testrender's raytype_envmap lives in
// raytype-envmap.osl), else the first guess (whose loading reports the error).
std::string shader_file(const std::string& folder, const std::string& shader) {
    namespace fs = std::filesystem;
    fs::path guess = fs::path(folder) / (shader + ".osl");
    std::error_code ec;
    if (fs::exists(guess, ec)) return guess.string();
    std::vector<fs::path> candidates;
    for (const auto& e : fs::directory_iterator(folder, ec))
        if (e.path().extension() == ".osl") candidates.push_back(e.path());
    std::sort(candidates.begin(), candidates.end());
    const std::regex decl("\\b(shader|surface|volume|displacement)\\s+" + shader + "\\b");
    for (const fs::path& c : candidates) {
        std::ifstream in(c);
        std::stringstream text;
        text << in.rdbuf();
        if (std::regex_search(text.str(), decl)) return c.string();
    }
    return guess.string();
}

}  // namespace

std::unique_ptr<Material> load_shader_group(const std::string& spec, SourceManager& sm, Diagnostics& diag,
                                            const FrontendOptions& opt) {
    std::optional<ShaderGroup> g = read_shader_group(spec, sm, diag);
    if (!g) return nullptr;
    if (g->layers.empty()) {
        diag.error(g->loc, "the shader group has no layers");
        return nullptr;
    }
    auto m = std::make_unique<Material>();
    size_t errors_before = diag.error_count();
    std::map<std::string, std::map<std::string, lower::Value>> outputs;  // by layer name
    for (size_t li = 0; li < g->layers.size(); ++li) {
        const GroupLayer& layer = g->layers[li];
        std::string path = shader_file(g->folder, layer.shader);
        lower::Program prog;
        lower::Lowerer L(*m, sm, diag, prog);
        FrontendOptions lopt = opt;
        const ast::ShaderDecl* shader = lower::parse_shader_file(path, sm, diag, lopt, prog, L);
        if (!shader) {
            diag.note(layer.loc, "in layer '{}' (shader '{}') of the group", layer.name, layer.shader);
            return nullptr;
        }
        auto has_param = [&](const std::string& n) {
            for (const ast::Param& p : shader->params)
                if (p.name == n) return true;
            return false;
        };
        std::map<std::string, lower::ParamBinding> bindings;
        for (const GroupParam& p : layer.params) {
            if (!has_param(p.name)) {
                // testrender and OSL ignore instance values of unknown parameters too.
                diag.warning(p.loc, "shader '{}' has no parameter '{}'; the value is ignored", layer.shader, p.name);
                continue;
            }
            bindings[p.name].override_expr = value_text(p);
        }
        for (const GroupConnection& c : g->connections) {
            if (c.dst_index != li) continue;
            if (!has_param(c.dst_param)) {
                diag.error(c.loc, "shader '{}' (layer '{}') has no parameter '{}' to connect to", layer.shader,
                           layer.name, c.dst_param);
                continue;
            }
            lower::ParamBinding& b = bindings[c.dst_param];
            if (!output_value(L, outputs[c.src_layer], c.src_param, b.value)) {
                diag.error(c.loc, "layer '{}' has no output '{}'", c.src_layer, c.src_param);
                continue;
            }
            b.connected = true;
        }
        if (diag.error_count() != errors_before) return nullptr;
        size_t first_param = m->params.size();
        m->outputs.clear();
        m->source_path = path;
        if (!L.lower_shader(*shader, opt.bind_params, bindings)) {
            diag.note(layer.loc, "in layer '{}' (shader '{}') of the group", layer.name, layer.shader);
            return nullptr;
        }
        for (size_t i = first_param; i < m->params.size(); ++i) m->params[i].name = layer.name + "." + m->params[i].name;
        outputs[layer.name] = L.output_values();
    }
    m->source_path = spec;
    if (!g->name.empty()) m->name = g->name;
    return m;
}

}  // namespace cl
