#pragma once
// # Scene files
//
// A scene is a JSON document of closure-lod's own. Conventions (camera rays, UVs,
// texture and environment lookups, emitters, max depth) are those of the Mitsuba
// reference set, ../shared/reference/README.md section 1. Relative paths resolve
// against the scene file's folder joined with "root" (default "."); texture() file
// names inside materials resolve against the same folder.
//
// ```json
// {
//   "root": "../../../shared/reference",
//   "camera": {"eye": [0, 0, 4], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_x": 30},
//   "film": {"width": 256, "height": 256, "spp": 64},
//   "environment": {"type": "latlong", "file": "env/sky_a.exr", "scale": 1},
//   "objects": [
//     {"name": "ball", "mesh": "meshes/sphere.obj",
//      "material": {"expression": "color(0.5) * diffuse(N)"}},
//     {"sphere": {"center": [2, 0, 0], "radius": 0.5, "segments": 64, "rings": 32},
//      "material": {"shader": "shaders/plastic.osl", "params": {"Kd": 0.8, "Cs": [1, 0, 0]}}},
//     {"quad": {"origin": [-1, 1, 0], "edge_u": [2, 0, 0], "edge_v": [0, -2, 0]},
//      "material": {"expression": "texture(\"textures/quadrants_8x8.exr\", u, v) * diffuse(N)"}}
//   ],
//   "lights": [
//     {"mesh": "meshes/light_quad.obj", "material": {"expression": "color(10) * emission()"}}
//   ],
//   "integrator": {"max_depth": 64, "rr_depth": 5, "seed": 0}
// }
// ```
//
// | key | meaning |
// | --- | --- |
// | `camera` | pinhole: `eye`, `look_at`, `up`, horizontal field of view `fov_x` in degrees (`fov_x_deg` is accepted too) |
// | `film` | `width`, `height` in pixels, `spp` samples per pixel (box filter over each pixel) |
// | `environment` | `{"type": "none"}` (default, black), `{"type": "constant", "radiance": [r, g, b]}`, or `{"type": "latlong", "file": F, "scale": s}` (linear RGB EXR, importance sampled) |
// | `objects`, `lights` | shapes, each with a `material`; `lights` is the same list (objects whose material emits are area lights wherever they are listed) |
// | shape | exactly one of `mesh` (OBJ file: v/vt/vn triangles, used as stored, t not flipped), `sphere` (`center`, `radius`, optional `segments` 256, `rings` 128; UVs as the reference sphere.obj), `quad` (`origin` = uv (0,0), `edge_u` to uv (1,0), `edge_v` to uv (0,1); it faces the side from which u runs right and v down) |
// | `material` | `{"expression": "closure expression"}` (OSL syntax, globals N, u, v, P, I...) or `{"shader": "file.osl", "params": {"name": value}}` (overrides of shader parameters: numbers, [r, g, b] triples, strings) |
// | `integrator` | `max_depth` (path segments from the camera; 1 = emitters seen directly, 2 = direct lighting, default 64), `rr_depth` (Russian roulette from this bounce on, default 5), `seed` (default 0) |
//
// Materials emit with `emission()` (radiance = its weight) or `uniform_edf(color)`:
// one-sided, towards the shading normal. An emitter is also sampled for next-event
// estimation, by area.
//
// Volume closures in a material are the homogeneous medium inside its (closed) object;
// its surface closures are the boundary, index-matched when they give no lobe
// (README "Participating media", medium.h for the coefficients).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "algebra/material.h"
#include "core/diagnostics.h"
#include "core/source_manager.h"
#include "render/environment.h"
#include "render/mesh.h"

namespace cl::render {

struct CameraDesc {
    Vec3 eye{0, 0, 4}, look_at{0, 0, 0}, up{0, 1, 0};
    float fov_x_deg = 30;
};

struct FilmDesc {
    int width = 256, height = 256, spp = 16;
};

struct IntegratorDesc {
    int max_depth = 64;
    int rr_depth = 5;
    uint64_t seed = 0;
};

// What a scene says about one material; the MaterialLoader turns it into a Material.
struct MaterialSpec {
    std::string expression;   // inline closure expression, or
    std::string shader_path;  // resolved OSL file path
    nlohmann::json params = nlohmann::json::object();  // parameter overrides of the shader
    std::string asset_root;   // folder texture() names resolve against
    SourceLoc loc;            // the "material" entry in the scene file
};

// Builds a Material (front-end); reports problems to diag and returns null on error.
using MaterialLoader =
    std::function<std::unique_ptr<Material>(const MaterialSpec&, SourceManager&, Diagnostics&)>;

struct SceneObject {
    std::string name;
    TriangleMesh mesh;
    MaterialSpec material_spec;
    std::unique_ptr<Material> material;
    SourceLoc loc;
};

struct Scene {
    std::string path;        // the scene file
    std::string asset_root;  // folder relative asset names resolve against
    CameraDesc camera;
    FilmDesc film;
    Environment environment;
    std::vector<SceneObject> objects;
    IntegratorDesc integrator;
};

// Parses a scene file, loads its meshes, environment and materials. Errors go to diag
// as "file:line:col: error: ..."; returns nullopt if there was any.
std::optional<Scene> load_scene(const std::string& path, const MaterialLoader& loader, SourceManager& sm,
                                Diagnostics& diag);

}  // namespace cl::render
