#include "render/world.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace cl::render {
namespace {

// dPdu, dPdv of every triangle from its UV parametrisation (zero when degenerate): a
// property of the mesh, so computed once rather than at every hit.
std::vector<std::array<Vec3, 2>> uv_tangents(const TriangleMesh& m) {
    std::vector<std::array<Vec3, 2>> out(m.triangle_count());
    for (size_t t = 0; t < out.size(); ++t) {
        uint32_t i0 = m.indices[3 * t], i1 = m.indices[3 * t + 1], i2 = m.indices[3 * t + 2];
        Vec3 e1 = m.positions[i1] - m.positions[i0], e2 = m.positions[i2] - m.positions[i0];
        float du1 = m.uvs[2 * i1] - m.uvs[2 * i0], dv1 = m.uvs[2 * i1 + 1] - m.uvs[2 * i0 + 1];
        float du2 = m.uvs[2 * i2] - m.uvs[2 * i0], dv2 = m.uvs[2 * i2 + 1] - m.uvs[2 * i0 + 1];
        float det = du1 * dv2 - dv1 * du2;
        if (std::fabs(det) > 1e-20f) {
            float inv = 1.0f / det;
            out[t] = {(e1 * dv2 - e2 * dv1) * inv, (e2 * du1 - e1 * du2) * inv};
        }
    }
    return out;
}

}  // namespace

World::World(const Scene& scene, const eval::CompileOptions& opt) : scene_(scene) {
    device_ = rtcNewDevice(nullptr);
    if (!device_) throw std::runtime_error("cannot create the Embree device");
    rtc_ = rtcNewScene(device_);
    rtcSetSceneBuildQuality(rtc_, RTC_BUILD_QUALITY_HIGH);
    inv_area_.assign(scene.objects.size(), 0.0f);
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const SceneObject& obj = scene.objects[i];
        const TriangleMesh& m = obj.mesh;
        RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), m.positions.size()));
        std::memcpy(vb, m.positions.data(), m.positions.size() * sizeof(Vec3));
        auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                  3 * sizeof(uint32_t), m.triangle_count()));
        std::memcpy(ib, m.indices.data(), m.indices.size() * sizeof(uint32_t));
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(rtc_, g, unsigned(i));
        rtcReleaseGeometry(g);

        std::vector<Vec3> fn(m.triangle_count());
        for (size_t t = 0; t < m.triangle_count(); ++t) {
            Vec3 p0 = m.positions[m.indices[3 * t]], p1 = m.positions[m.indices[3 * t + 1]],
                 p2 = m.positions[m.indices[3 * t + 2]];
            fn[t] = normalize(cross(p1 - p0, p2 - p0));
        }
        face_normals_.push_back(std::move(fn));
        uv_tangents_.push_back(uv_tangents(m));
        empty_ = empty_ && m.triangle_count() == 0;

        eval::CompileOptions o = opt;
        if (o.texture_roots.empty()) o.texture_roots = {obj.material_spec.asset_root};
        try {
            plans_.push_back(std::make_unique<ClosurePlan>(*obj.material, o));
        } catch (const std::exception& e) {
            throw MaterialError(obj, fmt::format("material of object '{}': {}", obj.name, e.what()));
        }
        has_pass_through_ = has_pass_through_ || plans_.back()->may_pass();
        has_varying_plan_ = has_varying_plan_ || plans_.back()->varies();
        media_.push_back(nullptr);
        if (plans_.back()->has_medium() && !m.positions.empty()) {
            ShadingPoint sp;
            sp.P = m.positions[0];
            sp.N = sp.Ng = m.normals.empty() ? Vec3(0, 0, 1) : m.normals[0];
            sp.I = -sp.N;
            if (!m.uvs.empty()) sp.u = m.uvs[0], sp.v = m.uvs[1];
            ShadeScratch scratch;
            media_.back() = std::make_unique<Medium>(plans_.back()->medium(sp, scratch));
            has_media_ = true;
        }
        if (plans_.back()->may_emit()) {
            std::vector<float> areas(m.triangle_count());
            double total = 0;
            for (size_t t = 0; t < areas.size(); ++t) total += areas[t] = m.triangle_area(t);
            if (total > 0) {
                std::vector<AliasEntry> table(areas.size());
                build_alias_table(areas.data(), areas.size(), table.data());
                const ClosurePlan& plan = *plans_.back();
                area_lights_.push_back(
                    AreaLight{uint32_t(i), std::move(table), float(total), plan.fixed(), plan.fixed_emission()});
                inv_area_[i] = float(1.0 / total);
            }
        }
    }
    rtcCommitScene(rtc_);
    // After the loop: the per-object vectors no longer move.
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const TriangleMesh& m = scene.objects[i].mesh;
        views_.push_back(ObjectView{m.indices.data(), m.positions.data(), m.normals.data(), face_normals_[i].data(),
                                    m.uvs.data(), uv_tangents_[i].data(), plans_[i]->reads_surface_params(),
                                    plans_[i]->reads_surface_tangents()});
    }
    if (const size_t n = emitter_count()) select_prob_ = 1.0f / float(n);
}

World::~World() {
    if (rtc_) rtcReleaseScene(rtc_);
    if (device_) rtcReleaseDevice(device_);
}

size_t World::triangle_count() const {
    size_t n = 0;
    for (const SceneObject& o : scene_.objects) n += o.mesh.triangle_count();
    return n;
}

namespace {

void set_ray(RTCRay& r, Vec3 o, Vec3 d, float tmax) {
    r.org_x = o.x;
    r.org_y = o.y;
    r.org_z = o.z;
    r.dir_x = d.x;
    r.dir_y = d.y;
    r.dir_z = d.z;
    r.tnear = 0.0f;
    r.tfar = tmax;
    r.time = 0;
    r.mask = 0xFFFFFFFFu;
    r.id = 0;
    r.flags = 0;
}

}  // namespace

bool World::intersect(Vec3 o, Vec3 d, float tmax, Hit& hit) const {
    hit.object = Hit::kMiss;
    if (empty_) return false;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    set_ray(rh.ray, o, d, tmax);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(rtc_, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    hit.object = rh.hit.geomID;
    hit.prim = rh.hit.primID;
    hit.t = rh.ray.tfar;
    hit.b1 = rh.hit.u;
    hit.b2 = rh.hit.v;
    return true;
}

namespace {

// Packet lanes [0, n) hold the rays (origins[i] or the shared origin, dirs[i], tmax[i]
// or no limit); the others are masked off.
void fill_packet(RTCRay8& r, int* valid, const Vec3* origins, Vec3 origin, const Vec3* dirs, const float* tmax,
                 int n) {
    constexpr int kW = World::kPacketSize;
    // One loop per source, the null tests out of the loops (a per-lane select of the
    // origin cost more than the copies).
    if (origins) {
        for (int i = 0; i < n; ++i) r.org_x[i] = origins[i].x, r.org_y[i] = origins[i].y, r.org_z[i] = origins[i].z;
    } else {
        for (int i = 0; i < n; ++i) r.org_x[i] = origin.x, r.org_y[i] = origin.y, r.org_z[i] = origin.z;
    }
    for (int i = 0; i < n; ++i) r.dir_x[i] = dirs[i].x, r.dir_y[i] = dirs[i].y, r.dir_z[i] = dirs[i].z;
    if (tmax) {
        for (int i = 0; i < n; ++i) r.tfar[i] = tmax[i];
    } else {
        for (int i = 0; i < n; ++i) r.tfar[i] = std::numeric_limits<float>::infinity();
    }
    for (int i = n; i < kW; ++i) {  // masked lanes repeat lane 0: finite, never traced
        r.org_x[i] = r.org_x[0], r.org_y[i] = r.org_y[0], r.org_z[i] = r.org_z[0];
        r.dir_x[i] = r.dir_x[0], r.dir_y[i] = r.dir_y[0], r.dir_z[i] = r.dir_z[0];
        r.tfar[i] = r.tfar[0];
    }
    // The fields that are the same in every lane, as loops the compiler vectorises.
    for (int i = 0; i < kW; ++i) valid[i] = i < n ? -1 : 0;
    for (int i = 0; i < kW; ++i) r.tnear[i] = 0.0f;
    for (int i = 0; i < kW; ++i) r.time[i] = 0.0f;
    for (int i = 0; i < kW; ++i) r.mask[i] = 0xFFFFFFFFu;
    for (int i = 0; i < kW; ++i) r.id[i] = unsigned(i);
    for (int i = 0; i < kW; ++i) r.flags[i] = 0;
}

// One packet of n rays without a distance limit, coherent or not, to hits[0, n).
void intersect8(RTCScene scene, const Vec3* origins, Vec3 origin, const Vec3* dirs, int n, bool coherent,
                Hit* hits) {
    alignas(32) int valid[World::kPacketSize];
    alignas(32) RTCRayHit8 rh;
    fill_packet(rh.ray, valid, origins, origin, dirs, nullptr, n);
    for (int i = 0; i < World::kPacketSize; ++i) {
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    if (coherent) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect8(valid, scene, &ctx, &rh);
    for (int i = 0; i < n; ++i) {
        hits[i].object = Hit::kMiss;
        if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
        hits[i].object = rh.hit.geomID[i];
        hits[i].prim = rh.hit.primID[i];
        hits[i].t = rh.ray.tfar[i];
        hits[i].b1 = rh.hit.u[i];
        hits[i].b2 = rh.hit.v[i];
    }
}

}  // namespace

static_assert(World::kPacketSize == 8, "World's packets are RTCRayHit8");

void World::intersect_coherent(Vec3 o, const Vec3* dirs, int n, Hit* hits) const {
    if (empty_) {
        for (int i = 0; i < n; ++i) hits[i].object = Hit::kMiss;
        return;
    }
    if (n > 0) intersect8(rtc_, nullptr, o, dirs, n, true, hits);
}

// Below this many rays a packet costs more than single rays (the same hits either way).
constexpr int kMinPacket = 4;

void World::intersect_packet(const Vec3* origins, const Vec3* dirs, int n, Hit* hits) const {
    if (n < kMinPacket) {
        for (int i = 0; i < n; ++i) intersect(origins[i], dirs[i], std::numeric_limits<float>::infinity(), hits[i]);
        return;
    }
    if (empty_) {
        for (int i = 0; i < n; ++i) hits[i].object = Hit::kMiss;
        return;
    }
    intersect8(rtc_, origins, Vec3(), dirs, n, false, hits);
}

void World::occluded_packet(const Vec3* origins, const Vec3* dirs, const float* tmax, int n, bool* occluded) const {
    if (n < kMinPacket || empty_) {
        for (int i = 0; i < n; ++i) occluded[i] = this->occluded(origins[i], dirs[i], tmax[i]);
        return;
    }
    alignas(32) int valid[kPacketSize];
    alignas(32) RTCRay8 r;
    fill_packet(r, valid, origins, Vec3(), dirs, tmax, n);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcOccluded8(valid, rtc_, &ctx, &r);
    for (int i = 0; i < n; ++i) occluded[i] = r.tfar[i] < 0;  // Embree sets tfar = -inf on a hit
}

bool World::occluded(Vec3 o, Vec3 d, float tmax) const {
    if (empty_) return false;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r;
    set_ray(r, o, d, tmax);
    rtcOccluded1(rtc_, &ctx, &r);
    return r.tfar < 0;  // Embree sets tfar = -inf on a hit
}

void World::shading_point(const Hit& hit, Vec3 ray_dir, ShadingPoint& sp) const {
    const ObjectView& m = views_[hit.object];
    const uint32_t* tri = m.indices + 3 * size_t(hit.prim);
    const uint32_t i0 = tri[0], i1 = tri[1], i2 = tri[2];
    float b0 = 1.0f - hit.b1 - hit.b2;
    sp.P = m.positions[i0] * b0 + m.positions[i1] * hit.b1 + m.positions[i2] * hit.b2;
    sp.N = normalize(m.normals[i0] * b0 + m.normals[i1] * hit.b1 + m.normals[i2] * hit.b2);
    sp.Ng = m.face_normals[hit.prim];
    if (dot(sp.Ng, sp.N) < 0) sp.Ng = -sp.Ng;  // geometric normal on the shading side
    sp.I = ray_dir;
    if (!m.reads_params) {
        sp.dPdu = sp.dPdv = Vec3();
        sp.u = sp.v = 0;
        return;
    }
    sp.u = m.uvs[2 * i0] * b0 + m.uvs[2 * i1] * hit.b1 + m.uvs[2 * i2] * hit.b2;
    sp.v = m.uvs[2 * i0 + 1] * b0 + m.uvs[2 * i1 + 1] * hit.b1 + m.uvs[2 * i2 + 1] * hit.b2;
    if (!m.reads_tangents) {  // a texture-only plan: no per-triangle tangent load
        sp.dPdu = sp.dPdv = Vec3();
        return;
    }
    const std::array<Vec3, 2>& tangents = m.tangents[hit.prim];
    sp.dPdu = tangents[0];
    sp.dPdv = tangents[1];
}

void World::sample_area_light(size_t i, float u1, float u2, float u3, LightSample& s) const {
    const AreaLight& l = area_lights_[i];
    const ObjectView& m = views_[l.object];
    float p, u_rest;
    size_t t = sample_alias_table(l.triangles.data(), l.triangles.size(), u1, &p, &u_rest);
    // Uniform point on the triangle (square-root warp).
    float su = std::sqrt(u2), b1 = 1.0f - su, b2 = u3 * su, b0 = 1.0f - b1 - b2;
    uint32_t i0 = m.indices[3 * t], i1 = m.indices[3 * t + 1], i2 = m.indices[3 * t + 2];
    s.P = m.positions[i0] * b0 + m.positions[i1] * b1 + m.positions[i2] * b2;
    s.N = normalize(m.normals[i0] * b0 + m.normals[i1] * b1 + m.normals[i2] * b2);
    s.Ng = m.face_normals[t];
    if (dot(s.Ng, s.N) < 0) s.Ng = -s.Ng;
    s.pdf_area = 1.0f / l.area;
    if (!m.reads_params) return;  // the light's plan reads no u, v
    s.u = m.uvs[2 * i0] * b0 + m.uvs[2 * i1] * b1 + m.uvs[2 * i2] * b2;
    s.v = m.uvs[2 * i0 + 1] * b0 + m.uvs[2 * i1 + 1] * b1 + m.uvs[2 * i2 + 1] * b2;
}

ShadingPoint World::light_point(const LightSample& s, uint32_t, Vec3 towards_light) const {
    ShadingPoint sp;
    sp.P = s.P;
    sp.N = s.N;
    sp.Ng = s.Ng;
    sp.u = s.u;
    sp.v = s.v;
    sp.I = towards_light;
    return sp;
}

}  // namespace cl::render
