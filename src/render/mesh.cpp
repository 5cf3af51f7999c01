#include "render/mesh.h"

#include <tiny_obj_loader.h>

#include <cmath>
#include <map>
#include <tuple>

namespace cl::render {

float TriangleMesh::triangle_area(size_t t) const {
    const Vec3& a = positions[indices[3 * t]];
    const Vec3& b = positions[indices[3 * t + 1]];
    const Vec3& c = positions[indices[3 * t + 2]];
    return 0.5f * length(cross(b - a, c - a));
}

bool load_obj(const std::string& path, TriangleMesh& mesh, std::string& error) {
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = false;
    config.mtl_search_path = "";
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(path, config)) {
        error = reader.Error().empty() ? "cannot read OBJ file" : reader.Error();
        while (!error.empty() && error.back() == '\n') error.pop_back();
        return false;
    }
    const tinyobj::attrib_t& attrib = reader.GetAttrib();
    mesh = TriangleMesh{};
    // Corners sharing (v, vt, vn) share a vertex; faces without vn get their own.
    std::map<std::tuple<int, int, int>, uint32_t> corner_vertex;
    for (const tinyobj::shape_t& shape : reader.GetShapes()) {
        const auto& idx = shape.mesh.indices;
        for (size_t f = 0; f + 2 < idx.size(); f += 3) {
            Vec3 p[3];
            for (int k = 0; k < 3; ++k) {
                int vi = idx[f + size_t(k)].vertex_index;
                if (vi < 0 || size_t(3 * vi + 2) >= attrib.vertices.size()) {
                    error = "face refers to a missing vertex";
                    return false;
                }
                p[k] = Vec3(attrib.vertices[3 * size_t(vi)], attrib.vertices[3 * size_t(vi) + 1],
                            attrib.vertices[3 * size_t(vi) + 2]);
            }
            Vec3 face_n = normalize(cross(p[1] - p[0], p[2] - p[0]));
            for (int k = 0; k < 3; ++k) {
                const tinyobj::index_t& ix = idx[f + size_t(k)];
                bool has_n = ix.normal_index >= 0 && size_t(3 * ix.normal_index + 2) < attrib.normals.size();
                bool has_t = ix.texcoord_index >= 0 && size_t(2 * ix.texcoord_index + 1) < attrib.texcoords.size();
                auto key = std::make_tuple(ix.vertex_index, has_t ? ix.texcoord_index : -1,
                                           has_n ? ix.normal_index : -1 - int(f));
                auto it = corner_vertex.find(key);
                if (it != corner_vertex.end()) {
                    mesh.indices.push_back(it->second);
                    continue;
                }
                uint32_t id = uint32_t(mesh.positions.size());
                corner_vertex.emplace(key, id);
                mesh.positions.push_back(p[k]);
                Vec3 n = has_n ? normalize(Vec3(attrib.normals[3 * size_t(ix.normal_index)],
                                                attrib.normals[3 * size_t(ix.normal_index) + 1],
                                                attrib.normals[3 * size_t(ix.normal_index) + 2]))
                               : face_n;
                mesh.normals.push_back(n);
                mesh.uvs.push_back(has_t ? attrib.texcoords[2 * size_t(ix.texcoord_index)] : 0.0f);
                mesh.uvs.push_back(has_t ? attrib.texcoords[2 * size_t(ix.texcoord_index) + 1] : 0.0f);
                mesh.indices.push_back(id);
            }
        }
    }
    if (mesh.indices.empty()) {
        error = "the OBJ file has no triangles";
        return false;
    }
    return true;
}

TriangleMesh make_sphere(Vec3 center, float radius, int segments, int rings) {
    TriangleMesh m;
    segments = std::max(segments, 3);
    rings = std::max(rings, 2);
    auto vertex = [&](float u, float v) {
        float theta = kPi * v, phi = kTwoPi * u;
        Vec3 d(-std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi));
        m.positions.push_back(center + d * radius);
        m.normals.push_back(d);
        m.uvs.push_back(u);
        m.uvs.push_back(v);
        return uint32_t(m.positions.size() - 1);
    };
    // Rings 1..rings-1 have segments+1 vertices (the seam is duplicated for the UVs).
    std::vector<uint32_t> grid;
    for (int j = 1; j < rings; ++j)
        for (int i = 0; i <= segments; ++i) grid.push_back(vertex(float(i) / segments, float(j) / rings));
    auto at = [&](int j, int i) { return grid[size_t((j - 1) * (segments + 1) + i)]; };
    for (int i = 0; i < segments; ++i) {
        // Pole triangles: one per segment, pole vertex at the segment's mid longitude.
        uint32_t top = vertex((i + 0.5f) / segments, 0.0f);
        m.indices.insert(m.indices.end(), {top, at(1, i), at(1, i + 1)});
        uint32_t bottom = vertex((i + 0.5f) / segments, 1.0f);
        m.indices.insert(m.indices.end(), {bottom, at(rings - 1, i + 1), at(rings - 1, i)});
    }
    for (int j = 1; j + 1 < rings; ++j)
        for (int i = 0; i < segments; ++i) {
            uint32_t a = at(j, i), b = at(j, i + 1), c = at(j + 1, i + 1), d = at(j + 1, i);
            m.indices.insert(m.indices.end(), {a, d, c, a, c, b});
        }
    // Wind counter-clockwise seen from outside (the side the normals point to).
    for (size_t t = 0; t < m.triangle_count(); ++t) {
        Vec3 p0 = m.positions[m.indices[3 * t]], p1 = m.positions[m.indices[3 * t + 1]],
             p2 = m.positions[m.indices[3 * t + 2]];
        if (dot(cross(p1 - p0, p2 - p0), p0 + p1 + p2 - 3.0f * center) < 0) std::swap(m.indices[3 * t + 1], m.indices[3 * t + 2]);
    }
    return m;
}

TriangleMesh make_quad(Vec3 origin, Vec3 edge_u, Vec3 edge_v) {
    TriangleMesh m;
    Vec3 n = normalize(cross(edge_v, edge_u));
    Vec3 corners[4] = {origin, origin + edge_u, origin + edge_u + edge_v, origin + edge_v};
    float uv[8] = {0, 0, 1, 0, 1, 1, 0, 1};
    for (int k = 0; k < 4; ++k) {
        m.positions.push_back(corners[k]);
        m.normals.push_back(n);
        m.uvs.push_back(uv[2 * k]);
        m.uvs.push_back(uv[2 * k + 1]);
    }
    // Counter-clockwise seen from the side n points to.
    m.indices = {0, 2, 1, 0, 3, 2};
    if (dot(cross(corners[2] - corners[0], corners[1] - corners[0]), n) < 0) m.indices = {0, 1, 2, 0, 2, 3};
    return m;
}

}  // namespace cl::render
