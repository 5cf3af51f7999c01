#pragma once
// Triangle meshes: per-vertex positions, shading normals and UVs, triangles as index
// triples. Loaded from Wavefront OBJ (tinyobjloader) or generated (sphere, quad).
#include <cstdint>
#include <string>
#include <vector>

#include "render/math.h"

namespace cl::render {

struct TriangleMesh {
    std::vector<Vec3> positions;
    std::vector<Vec3> normals;  // one per position (unit)
    std::vector<float> uvs;     // two per position
    std::vector<uint32_t> indices;  // three per triangle

    size_t triangle_count() const { return indices.size() / 3; }
    float triangle_area(size_t t) const;
};

// Loads an OBJ file (triangulated; f v/vt/vn). A face without vn gets its face
// normal, without vt gets (0,0). Every (v, vt, vn) corner becomes its own vertex
// where needed. Returns false with `error` set on failure.
bool load_obj(const std::string& path, TriangleMesh& mesh, std::string& error);

// A UV sphere with the parametrisation of the reference sphere.obj: u = longitude
// fraction (seam facing -Z, u = 0.5 facing +Z, increasing towards +X on the +Z side),
// v = 0 at the +Y pole; normals outward. `segments` longitude, `rings` latitude.
TriangleMesh make_sphere(Vec3 center, float radius, int segments, int rings);

// A parallelogram with corners origin (uv 0,0), origin + edge_u (uv 1,0),
// origin + edge_u + edge_v (uv 1,1), origin + edge_v (uv 0,1). It faces the side from
// which u runs to the right and v downwards, as in an image: normal = edge_v x edge_u.
TriangleMesh make_quad(Vec3 origin, Vec3 edge_u, Vec3 edge_v);

}  // namespace cl::render
