#include "render/scene.h"

#include <cmath>
#include <filesystem>
#include <set>

#include "render/json_locator.h"

namespace fs = std::filesystem;

namespace cl::render {
namespace {

using nlohmann::json;

class SceneParser {
public:
    SceneParser(const json& doc, std::string_view text, uint32_t file, Diagnostics& diag)
        : doc_(doc), locator_(text), file_(file), diag_(diag) {}

    SourceLoc at(const std::string& pointer) const {
        auto [line, col] = locator_.position(pointer);
        return SourceLoc{file_, line, col};
    }
    template <class... A>
    void error(const std::string& pointer, fmt::format_string<A...> f, A&&... a) {
        diag_.error(at(pointer), f, std::forward<A>(a)...);
    }
    // Warns about keys nothing reads: they are usually typos.
    void check_keys(const json& obj, const std::string& pointer, std::initializer_list<const char*> known) {
        if (!obj.is_object()) return;
        std::set<std::string> k(known.begin(), known.end());
        for (auto it = obj.begin(); it != obj.end(); ++it)
            if (!k.count(it.key())) {
                std::string list;
                for (const char* s : known) list += std::string(list.empty() ? "" : ", ") + s;
                diag_.warning(at(pointer + "/" + it.key()), "unknown key \"{}\" (expected one of: {})", it.key(), list);
            }
    }

    bool number(const json& obj, const std::string& pointer, const char* key, float& out, bool required = false) {
        if (!obj.contains(key)) {
            if (required) error(pointer, "missing \"{}\" (a number)", key);
            return !required;
        }
        const json& v = obj[key];
        if (!v.is_number() || !std::isfinite(v.get<double>())) {
            error(pointer + "/" + key, "\"{}\" must be a finite number", key);
            return false;
        }
        out = v.get<float>();
        return true;
    }
    bool integer(const json& obj, const std::string& pointer, const char* key, int& out, int lo, int hi) {
        if (!obj.contains(key)) return true;
        const json& v = obj[key];
        if (!v.is_number_integer() || v.get<int64_t>() < lo || v.get<int64_t>() > hi) {
            error(pointer + "/" + key, "\"{}\" must be an integer in [{}, {}]", key, lo, hi);
            return false;
        }
        out = int(v.get<int64_t>());
        return true;
    }
    bool vec3(const json& obj, const std::string& pointer, const char* key, Vec3& out, bool required = false) {
        if (!obj.contains(key)) {
            if (required) error(pointer, "missing \"{}\" (an array of 3 numbers)", key);
            return !required;
        }
        const json& v = obj[key];
        bool ok = v.is_array() && v.size() == 3;
        for (size_t i = 0; ok && i < 3; ++i) ok = v[i].is_number() && std::isfinite(v[i].get<double>());
        if (!ok) {
            error(pointer + "/" + key, "\"{}\" must be an array of 3 finite numbers", key);
            return false;
        }
        out = Vec3(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
        return true;
    }
    bool string(const json& obj, const std::string& pointer, const char* key, std::string& out, bool required) {
        if (!obj.contains(key)) {
            if (required) error(pointer, "missing \"{}\" (a string)", key);
            return !required;
        }
        if (!obj[key].is_string()) {
            error(pointer + "/" + key, "\"{}\" must be a string", key);
            return false;
        }
        out = obj[key].get<std::string>();
        return true;
    }

    const json& doc_;
    JsonLocator locator_;
    uint32_t file_;
    Diagnostics& diag_;
};

std::string resolve(const std::string& root, const std::string& name) {
    fs::path p(name);
    if (p.is_absolute()) return p.lexically_normal().string();
    return (fs::path(root) / p).lexically_normal().string();
}

}  // namespace

std::optional<Scene> load_scene(const std::string& path, const MaterialLoader& loader, SourceManager& sm,
                                Diagnostics& diag) {
    std::optional<uint32_t> file = sm.load(path);
    if (!file) {
        // Name the file in the location (line 0: no source line to show).
        diag.error(sm.file_location(path), "cannot read scene file");
        return std::nullopt;
    }
    std::string_view text = sm.text(*file);
    json doc;
    try {
        doc = json::parse(text.begin(), text.end());
    } catch (const json::parse_error& e) {
        JsonLocator none("");
        // Byte offsets from nlohmann are 1-based positions just past the bad token.
        size_t off = e.byte > 0 ? e.byte - 1 : 0;
        uint32_t line = 1, col = 1;
        for (size_t i = 0; i < off && i < text.size(); ++i) {
            if (text[i] == '\n') {
                ++line;
                col = 1;
            } else {
                ++col;
            }
        }
        std::string msg = e.what();
        auto p = msg.find("parse error");
        diag.error(SourceLoc{*file, line, col}, "invalid JSON: {}", p != std::string::npos ? msg.substr(p) : msg);
        return std::nullopt;
    }
    SceneParser sp(doc, text, *file, diag);
    if (!doc.is_object()) {
        sp.error("", "a scene must be a JSON object");
        return std::nullopt;
    }
    sp.check_keys(doc, "", {"root", "camera", "film", "environment", "objects", "lights", "integrator", "name",
                            "description"});
    Scene scene;
    scene.path = path;
    std::string root = ".";
    sp.string(doc, "", "root", root, false);
    scene.asset_root = (fs::path(path).parent_path() / root).lexically_normal().string();
    if (scene.asset_root.empty()) scene.asset_root = ".";

    // ---- camera and film ----------------------------------------------------------------
    if (!doc.contains("camera") || !doc["camera"].is_object()) {
        sp.error(doc.contains("camera") ? "/camera" : "", "missing \"camera\" (an object with eye, look_at, up, fov_x)");
    } else {
        const json& c = doc["camera"];
        sp.check_keys(c, "/camera", {"eye", "look_at", "up", "fov_x", "fov_x_deg"});
        sp.vec3(c, "/camera", "eye", scene.camera.eye, true);
        sp.vec3(c, "/camera", "look_at", scene.camera.look_at, true);
        sp.vec3(c, "/camera", "up", scene.camera.up);
        const char* fov_key = c.contains("fov_x_deg") ? "fov_x_deg" : "fov_x";
        if (sp.number(c, "/camera", fov_key, scene.camera.fov_x_deg, true) &&
            !(scene.camera.fov_x_deg > 0 && scene.camera.fov_x_deg < 180))
            sp.error(std::string("/camera/") + fov_key, "the field of view must be in (0, 180) degrees");
        Vec3 f = scene.camera.look_at - scene.camera.eye;
        if (length(f) == 0) sp.error("/camera/look_at", "look_at must differ from eye");
        else if (length(cross(normalize(f), scene.camera.up)) < 1e-6f) sp.error("/camera/up", "up must not be parallel to the view direction");
    }
    if (doc.contains("film")) {
        const json& f = doc["film"];
        if (!f.is_object()) {
            sp.error("/film", "\"film\" must be an object with width, height, spp");
        } else {
            sp.check_keys(f, "/film", {"width", "height", "spp", "pixel_filter"});
            sp.integer(f, "/film", "width", scene.film.width, 1, 65536);
            sp.integer(f, "/film", "height", scene.film.height, 1, 65536);
            sp.integer(f, "/film", "spp", scene.film.spp, 1, 1 << 24);
        }
    }
    if (doc.contains("integrator")) {
        const json& g = doc["integrator"];
        if (!g.is_object()) {
            sp.error("/integrator", "\"integrator\" must be an object");
        } else {
            sp.check_keys(g, "/integrator", {"max_depth", "rr_depth", "seed", "hide_emitters", "description", "mitsuba"});
            sp.integer(g, "/integrator", "max_depth", scene.integrator.max_depth, 1, 1 << 16);
            sp.integer(g, "/integrator", "rr_depth", scene.integrator.rr_depth, 0, 1 << 16);
            int seed = 0;
            sp.integer(g, "/integrator", "seed", seed, 0, 2147483647);
            scene.integrator.seed = uint64_t(seed);
            if (g.contains("hide_emitters") && !(g["hide_emitters"].is_boolean() && !g["hide_emitters"].get<bool>()))
                sp.error("/integrator/hide_emitters", "only \"hide_emitters\": false is supported");
        }
    }

    // ---- environment ------------------------------------------------------------------------
    if (doc.contains("environment")) {
        const json& e = doc["environment"];
        std::string type = "none";
        if (!e.is_object() || !sp.string(e, "/environment", "type", type, true)) {
            if (!e.is_object()) sp.error("/environment", "\"environment\" must be an object with a \"type\"");
        } else if (type == "none") {
        } else if (type == "constant") {
            sp.check_keys(e, "/environment", {"type", "radiance", "note", "mitsuba"});
            Vec3 c;
            if (sp.vec3(e, "/environment", "radiance", c, true)) {
                if (min_comp(c) < 0) sp.error("/environment/radiance", "radiance must not be negative");
                scene.environment = Environment::constant(c);
            }
        } else if (type == "latlong") {
            sp.check_keys(e, "/environment", {"type", "file", "scale", "mapping", "mitsuba"});
            std::string file_name;
            float scale = 1;
            if (sp.string(e, "/environment", "file", file_name, true) && sp.number(e, "/environment", "scale", scale)) {
                ImageRgb map;
                std::string err;
                if (scale < 0) sp.error("/environment/scale", "scale must not be negative");
                else if (!read_image(resolve(scene.asset_root, file_name), map, err))
                    sp.error("/environment/file", "{}: {}", resolve(scene.asset_root, file_name), err);
                else if (map.height < 2)
                    sp.error("/environment/file", "a lat-long map needs at least 2 rows");
                else
                    scene.environment = Environment::latlong(std::move(map), scale);
            }
        } else {
            sp.error("/environment/type", "unknown environment type \"{}\" (expected none, constant or latlong)", type);
        }
    }

    // ---- objects -------------------------------------------------------------------------------
    for (const char* list : {"objects", "lights"}) {
        if (!doc.contains(list)) continue;
        std::string lp = std::string("/") + list;
        if (!doc[list].is_array()) {
            sp.error(lp, "\"{}\" must be an array of objects", list);
            continue;
        }
        for (size_t i = 0; i < doc[list].size(); ++i) {
            const json& o = doc[list][i];
            std::string op = lp + "/" + std::to_string(i);
            if (!o.is_object()) {
                sp.error(op, "an object entry must be a JSON object");
                continue;
            }
            sp.check_keys(o, op, {"name", "mesh", "sphere", "quad", "material", "closure", "note", "description",
                                  "mitsuba_bsdf", "mitsuba_shape_options", "mitsuba_emitter"});
            SceneObject obj;
            obj.loc = sp.at(op);
            obj.name = o.value("name", std::string(list) + "[" + std::to_string(i) + "]");
            int shapes = int(o.contains("mesh")) + int(o.contains("sphere")) + int(o.contains("quad"));
            if (shapes != 1) {
                sp.error(op, "an object needs exactly one shape: \"mesh\", \"sphere\" or \"quad\"");
                continue;
            }
            bool ok = true;
            if (o.contains("mesh")) {
                std::string mesh_name;
                if (!sp.string(o, op, "mesh", mesh_name, true)) continue;
                std::string err;
                if (!load_obj(resolve(scene.asset_root, mesh_name), obj.mesh, err)) {
                    sp.error(op + "/mesh", "{}: {}", resolve(scene.asset_root, mesh_name), err);
                    continue;
                }
                if (o.value("name", std::string()).empty()) obj.name = fs::path(mesh_name).stem().string();
            } else if (o.contains("sphere")) {
                const json& s = o["sphere"];
                std::string p = op + "/sphere";
                Vec3 c;
                float r = 1;
                int seg = 256, rings = 128;
                ok = s.is_object() && sp.vec3(s, p, "center", c) && sp.number(s, p, "radius", r) &&
                     sp.integer(s, p, "segments", seg, 3, 1 << 14) && sp.integer(s, p, "rings", rings, 2, 1 << 14);
                if (!s.is_object()) sp.error(p, "\"sphere\" must be an object with center and radius");
                if (ok && !(r > 0)) {
                    sp.error(p + "/radius", "the radius must be positive");
                    ok = false;
                }
                if (ok) obj.mesh = make_sphere(c, r, seg, rings);
            } else {
                const json& q = o["quad"];
                std::string p = op + "/quad";
                Vec3 org, eu, ev;
                ok = q.is_object() && sp.vec3(q, p, "origin", org, true) && sp.vec3(q, p, "edge_u", eu, true) &&
                     sp.vec3(q, p, "edge_v", ev, true);
                if (!q.is_object()) sp.error(p, "\"quad\" must be an object with origin, edge_u, edge_v");
                if (ok && length(cross(eu, ev)) == 0) {
                    sp.error(p, "the quad's edges must not be parallel");
                    ok = false;
                }
                if (ok) obj.mesh = make_quad(org, eu, ev);
            }
            if (!ok) continue;
            // The material: {"expression": ...} or {"shader": ..., "params": {...}}; the
            // reference cases' "closure" string is accepted as an expression.
            MaterialSpec& ms = obj.material_spec;
            ms.asset_root = scene.asset_root;
            if (o.contains("material")) {
                const json& m = o["material"];
                std::string mp = op + "/material";
                ms.loc = sp.at(mp);
                if (!m.is_object()) {
                    sp.error(mp, "\"material\" must be an object with \"expression\" or \"shader\"");
                    continue;
                }
                sp.check_keys(m, mp, {"expression", "shader", "params"});
                if (m.contains("expression") == m.contains("shader")) {
                    sp.error(mp, "a material needs exactly one of \"expression\" and \"shader\"");
                    continue;
                }
                if (m.contains("expression")) {
                    if (!sp.string(m, mp, "expression", ms.expression, true)) continue;
                    ms.loc = sp.at(mp + "/expression");
                } else {
                    std::string shader;
                    if (!sp.string(m, mp, "shader", shader, true)) continue;
                    ms.shader_path = resolve(scene.asset_root, shader);
                    if (m.contains("params")) {
                        if (!m["params"].is_object()) {
                            sp.error(mp + "/params", "\"params\" must be an object of name: value");
                            continue;
                        }
                        ms.params = m["params"];
                    }
                }
            } else if (o.contains("closure")) {
                if (!sp.string(o, op, "closure", ms.expression, true)) continue;
                ms.loc = sp.at(op + "/closure");
            } else {
                sp.error(op, "missing \"material\"");
                continue;
            }
            scene.objects.push_back(std::move(obj));
        }
    }
    if (diag.has_errors()) return std::nullopt;
    for (SceneObject& obj : scene.objects) {
        obj.material = loader(obj.material_spec, sm, diag);
        if (!obj.material && !diag.has_errors()) diag.error(obj.material_spec.loc, "cannot load the material");
    }
    if (diag.has_errors()) return std::nullopt;
    return scene;
}

}  // namespace cl::render
