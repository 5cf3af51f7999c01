#include "bake/uv_mesh.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "bake/baker.h"

namespace cl::bake {

namespace {

void cross(const float* a, const float* b, float* o) {
    o[0] = a[1] * b[2] - a[2] * b[1], o[1] = a[2] * b[0] - a[0] * b[2], o[2] = a[0] * b[1] - a[1] * b[0];
}

}  // namespace

UvMesh load_obj(const std::string& path) {
    tinyobj::ObjReaderConfig cfg;
    cfg.triangulate = true;
    cfg.vertex_color = false;
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(path, cfg)) {
        std::string e = reader.Error();
        while (!e.empty() && (e.back() == '\n' || e.back() == '\r')) e.pop_back();
        throw BakeError(path + ": error: cannot read the mesh" + (e.empty() ? std::string() : ": " + e));
    }
    const tinyobj::attrib_t& a = reader.GetAttrib();
    UvMesh m;
    std::set<int> tiles;
    size_t skipped = 0;
    for (const tinyobj::shape_t& s : reader.GetShapes()) {
        const auto& idx = s.mesh.indices;
        for (size_t f = 0; f + 2 < idx.size(); f += 3) {
            bool ok = true;
            for (int k = 0; k < 3; ++k) ok &= idx[f + k].texcoord_index >= 0 && idx[f + k].vertex_index >= 0;
            if (!ok) {
                ++skipped;
                continue;
            }
            float p[3][3], uv[3][2], n[3][3];
            bool has_n = true;
            for (int k = 0; k < 3; ++k) {
                const tinyobj::index_t& i = idx[f + k];
                for (int c = 0; c < 3; ++c) p[k][c] = a.vertices[3 * size_t(i.vertex_index) + c];
                uv[k][0] = a.texcoords[2 * size_t(i.texcoord_index)];
                uv[k][1] = a.texcoords[2 * size_t(i.texcoord_index) + 1];
                if (i.normal_index >= 0)
                    for (int c = 0; c < 3; ++c) n[k][c] = a.normals[3 * size_t(i.normal_index) + c];
                else
                    has_n = false;
            }
            float e1[3], e2[3], fn[3];
            for (int c = 0; c < 3; ++c) e1[c] = p[1][c] - p[0][c], e2[c] = p[2][c] - p[0][c];
            cross(e1, e2, fn);
            double len = std::sqrt(double(fn[0]) * fn[0] + double(fn[1]) * fn[1] + double(fn[2]) * fn[2]);
            m.world_area += 0.5 * len;
            double uva = 0.5 * std::fabs((uv[1][0] - uv[0][0]) * (uv[2][1] - uv[0][1]) -
                                         (uv[2][0] - uv[0][0]) * (uv[1][1] - uv[0][1]));
            m.uv_area += uva;
            if (!has_n)
                for (int k = 0; k < 3; ++k)
                    for (int c = 0; c < 3; ++c) n[k][c] = len > 0 ? float(fn[c] / len) : (c == 2 ? 1.0f : 0.0f);
            for (int k = 0; k < 3; ++k) {
                m.P.insert(m.P.end(), p[k], p[k] + 3);
                m.N.insert(m.N.end(), n[k], n[k] + 3);
                m.uv.insert(m.uv.end(), uv[k], uv[k] + 2);
            }
            // Tiles of the triangle's UV bounding box (UDIM: 10 tiles across).
            float u0 = std::min({uv[0][0], uv[1][0], uv[2][0]}), u1 = std::max({uv[0][0], uv[1][0], uv[2][0]});
            float v0 = std::min({uv[0][1], uv[1][1], uv[2][1]}), v1 = std::max({uv[0][1], uv[1][1], uv[2][1]});
            int tu0 = std::max(0, int(std::floor(u0))), tu1 = std::min(9, int(std::ceil(u1)) - 1);
            int tv0 = std::max(0, int(std::floor(v0))), tv1 = std::min(99, int(std::ceil(v1)) - 1);
            for (int tv = tv0; tv <= std::max(tv0, tv1); ++tv)
                for (int tu = tu0; tu <= std::max(tu0, tu1); ++tu) tiles.insert(udim_of(tu, tv));
        }
    }
    if (m.triangles() == 0)
        throw BakeError(path + ": error: the mesh has no triangles with UV coordinates" +
                        (skipped ? " (" + std::to_string(skipped) + " faces without UVs)" : std::string()));
    m.udims.assign(tiles.begin(), tiles.end());
    return m;
}

Coverage rasterize(const UvMesh& mesh, int udim, int width, int height) {
    Coverage c;
    c.width = width, c.height = height;
    c.tri.assign(size_t(width) * height, -1);
    const float ou = float(udim_u(udim)), ov = float(udim_v(udim));
    for (size_t t = 0; t < mesh.triangles(); ++t) {
        const float* uv = &mesh.uv[t * 6];
        // Texel space: x = u * W - 0.5 has texel centres at integers.
        float x[3], y[3];
        for (int k = 0; k < 3; ++k) x[k] = (uv[2 * k] - ou) * width - 0.5f, y[k] = (uv[2 * k + 1] - ov) * height - 0.5f;
        float area = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
        if (area == 0.0f) continue;
        int xa = std::max(0, int(std::ceil(std::min({x[0], x[1], x[2]}))));
        int xb = std::min(width - 1, int(std::floor(std::max({x[0], x[1], x[2]}))));
        int ya = std::max(0, int(std::ceil(std::min({y[0], y[1], y[2]}))));
        int yb = std::min(height - 1, int(std::floor(std::max({y[0], y[1], y[2]}))));
        const float s = area > 0 ? 1.0f : -1.0f;
        for (int py = ya; py <= yb; ++py)
            for (int px = xa; px <= xb; ++px) {
                float w0 = s * ((x[1] - px) * (y[2] - py) - (x[2] - px) * (y[1] - py));
                float w1 = s * ((x[2] - px) * (y[0] - py) - (x[0] - px) * (y[2] - py));
                float w2 = s * ((x[0] - px) * (y[1] - py) - (x[1] - px) * (y[0] - py));
                if (w0 < 0 || w1 < 0 || w2 < 0) continue;
                int32_t& cell = c.tri[size_t(py) * width + px];
                if (cell < 0) {  // the first triangle wins on shared edges (deterministic)
                    cell = int32_t(t);
                    ++c.covered;
                }
            }
    }
    return c;
}

void interpolate(const UvMesh& mesh, int32_t t, int udim, float u, float v, float P[3], float N[3]) {
    const float* uv = &mesh.uv[size_t(t) * 6];
    const float ou = float(udim_u(udim)), ov = float(udim_v(udim));
    float x0 = uv[0] - ou, y0 = uv[1] - ov, x1 = uv[2] - ou, y1 = uv[3] - ov, x2 = uv[4] - ou, y2 = uv[5] - ov;
    float det = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
    float b1 = det != 0 ? ((u - x0) * (y2 - y0) - (x2 - x0) * (v - y0)) / det : 0.0f;
    float b2 = det != 0 ? ((x1 - x0) * (v - y0) - (u - x0) * (y1 - y0)) / det : 0.0f;
    float b0 = 1.0f - b1 - b2;
    const float* p = &mesh.P[size_t(t) * 9];
    const float* n = &mesh.N[size_t(t) * 9];
    float len = 0;
    for (int c = 0; c < 3; ++c) {
        P[c] = b0 * p[c] + b1 * p[3 + c] + b2 * p[6 + c];
        N[c] = b0 * n[c] + b1 * n[3 + c] + b2 * n[6 + c];
        len += N[c] * N[c];
    }
    len = std::sqrt(len);
    if (len > 0)
        for (int c = 0; c < 3; ++c) N[c] /= len;
    else
        N[0] = 0, N[1] = 0, N[2] = 1;
}

void surface_derivatives(const UvMesh& mesh, int32_t t, float dPdu[3], float dPdv[3]) {
    const float* uv = &mesh.uv[size_t(t) * 6];
    const float du1 = uv[2] - uv[0], dv1 = uv[3] - uv[1], du2 = uv[4] - uv[0], dv2 = uv[5] - uv[1];
    const float det = du1 * dv2 - du2 * dv1;
    const float* p = &mesh.P[size_t(t) * 9];
    for (int c = 0; c < 3; ++c) {
        const float e1 = p[3 + c] - p[c], e2 = p[6 + c] - p[c];
        dPdu[c] = det != 0 ? (e1 * dv2 - e2 * dv1) / det : 0.0f;
        dPdv[c] = det != 0 ? (e2 * du1 - e1 * du2) / det : 0.0f;
    }
}

void dilate(float* img, int width, int height, int channels, std::vector<uint8_t>& mask, int padding) {
    std::vector<uint8_t> next;
    std::vector<float> acc(static_cast<size_t>(channels), 0.0f);
    for (int ring = 0; ring < padding; ++ring) {
        next = mask;
        bool any = false;
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                size_t i = size_t(y) * width + x;
                if (mask[i]) continue;
                std::fill(acc.begin(), acc.end(), 0.0f);
                int n = 0;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        int xx = x + dx, yy = y + dy;
                        if ((dx == 0 && dy == 0) || xx < 0 || yy < 0 || xx >= width || yy >= height) continue;
                        size_t j = size_t(yy) * width + xx;
                        if (!mask[j]) continue;
                        for (int c = 0; c < channels; ++c) acc[c] += img[j * channels + c];
                        ++n;
                    }
                if (n == 0) continue;
                for (int c = 0; c < channels; ++c) img[i * channels + c] = acc[c] / float(n);
                next[i] = 1;
                any = true;
            }
        mask.swap(next);
        if (!any) break;
    }
}

}  // namespace cl::bake
