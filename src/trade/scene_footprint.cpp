#include "trade/scene_footprint.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "render/math.h"

namespace cl::trade {

namespace fs = std::filesystem;
using render::Vec3;

int screen_pixels(const render::Scene& scene, size_t object, int width, int height) {
    if (object >= scene.objects.size() || width <= 0 || height <= 0) return 0;
    const render::CameraDesc& c = scene.camera;
    // The pinhole of render/camera.h, inverted: a point at camera depth z > 0 lands
    // at film x = (1 + dot(d, r) / (z tx)) W / 2, y = (1 - dot(d, u) / (z ty)) H / 2.
    Vec3 f = render::normalize(c.look_at - c.eye);
    Vec3 r = render::normalize(render::cross(f, c.up));
    Vec3 u = render::cross(r, f);
    double tx = std::tan(0.5 * c.fov_x_deg * M_PI / 180.0), ty = tx * height / width;
    double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
    for (const Vec3& p : scene.objects[object].mesh.positions) {
        Vec3 d = p - c.eye;
        double z = render::dot(d, f);
        if (!(z > 1e-6)) continue;
        double x = (1 + render::dot(d, r) / (z * tx)) * 0.5 * width;
        double y = (1 - render::dot(d, u) / (z * ty)) * 0.5 * height;
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    if (x1 < x0) return 0;
    double w = std::clamp(x1, 0.0, double(width)) - std::clamp(x0, 0.0, double(width));
    double h = std::clamp(y1, 0.0, double(height)) - std::clamp(y0, 0.0, double(height));
    return static_cast<int>(std::ceil(std::max(w, h)));
}

std::string object_mesh_path(const render::Scene& scene, size_t object) {
    // The loaded Scene keeps the triangles, not the file name: read it back from the
    // scene file (already validated by load_scene).
    std::ifstream in(scene.path);
    nlohmann::json doc = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    size_t i = object;
    for (const char* list : {"objects", "lights"}) {
        if (!doc.is_object() || !doc.contains(list) || !doc[list].is_array()) continue;
        if (i < doc[list].size()) {
            const nlohmann::json& o = doc[list][i];
            if (!o.is_object() || !o.contains("mesh") || !o["mesh"].is_string()) return {};
            fs::path p(o["mesh"].get<std::string>());
            return (p.is_absolute() ? p : fs::path(scene.asset_root) / p).lexically_normal().string();
        }
        i -= doc[list].size();
    }
    return {};
}

}  // namespace cl::trade
