#pragma once
// The traceable form of a Scene: one Embree 3 scene over every object's triangles,
// each object's ClosurePlan, and the emitters (the environment and every object whose
// material may emit, sampled uniformly by area for next-event estimation).
// An object whose material has volume closures holds the homogeneous medium they give
// (medium.h), evaluated once at the object's first vertex.
#include <embree3/rtcore.h>

#include <array>
#include <memory>
#include <vector>

#include "render/closure_plan.h"
#include "render/distribution.h"
#include "render/scene.h"

namespace cl::render {

struct Hit {
    static constexpr uint32_t kMiss = ~0u;  // `object` of a ray that found nothing
    uint32_t object = kMiss, prim = 0;
    float t = 0, b1 = 0, b2 = 0;  // Embree barycentrics: P = (1-b1-b2) p0 + b1 p1 + b2 p2
};

// A point on an emitter, for light sampling.
struct LightSample {
    Vec3 P, N, Ng;
    float u = 0, v = 0;
    float pdf_area = 0;  // including nothing else: the emitter choice is separate
};

// A material that does not compile (an evaluator or plan error, located in the
// material's own source), with its object, so that callers can point at the object in
// the scene file as well.
struct MaterialError : std::runtime_error {
    MaterialError(const SceneObject& obj, const std::string& what)
        : std::runtime_error(what), object_name(obj.name), material_loc(obj.material_spec.loc) {}
    std::string object_name;
    SourceLoc material_loc;  // the object's "material" entry in the scene file
};

class World {
public:
    // Compiles every object's material; throws MaterialError on an evaluator or plan
    // error. The scene must outlive the world.
    World(const Scene& scene, const eval::CompileOptions& opt);
    ~World();
    World(const World&) = delete;
    World& operator=(const World&) = delete;

    // The rays traced together by one packet call. 8, not 16: on AVX2 Embree splits a
    // 16-wide call into two 8-wide ones, and on this AVX-512 machine 16-wide packets
    // were no faster natively (single-thread A/B of both widths, issue 5 note).
    static constexpr int kPacketSize = 8;

    bool intersect(Vec3 o, Vec3 d, float tmax, Hit& hit) const;
    // Traces n <= kPacketSize rays from one origin without a distance limit as one
    // coherent Embree packet (camera rays of neighbouring pixels): hits[i].object is
    // Hit::kMiss where ray i found nothing. The same hits as n calls of intersect but for
    // about one ray in 10^6, which Embree's coherent packet intersector rounds differently:
    // trace_path traces its camera rays through this too (packets of one).
    void intersect_coherent(Vec3 o, const Vec3* dirs, int n, Hit* hits) const;
    // n <= kPacketSize independent rays without a distance limit, as one packet.
    void intersect_packet(const Vec3* origins, const Vec3* dirs, int n, Hit* hits) const;
    // occluded[i] for n <= kPacketSize segments (origins[i], dirs[i], tmax[i]), as one packet.
    void occluded_packet(const Vec3* origins, const Vec3* dirs, const float* tmax, int n, bool* occluded) const;
    bool occluded(Vec3 o, Vec3 d, float tmax) const;
    // The hit's shading point. u, v, dPdu and dPdv are filled only when the object's
    // plan reads them (ClosurePlan::reads_surface_params, reads_surface_tangents), else
    // left zero.
    ShadingPoint shading_point(const Hit& hit, Vec3 ray_dir) const {
        ShadingPoint sp;
        shading_point(hit, ray_dir, sp);
        return sp;
    }
    // The same, written into sp (the block renderer's array, no copy).
    void shading_point(const Hit& hit, Vec3 ray_dir, ShadingPoint& sp) const;
    const ClosurePlan& plan(uint32_t object) const { return *plans_[object]; }
    // Some object's plan varies (ClosurePlan::varies): hits may need root values.
    bool has_varying_plan() const { return has_varying_plan_; }
    // Some object's closure is (partly) transparent: shadow rays must look at the hits.
    bool has_pass_through() const { return has_pass_through_; }
    // Participating media: some object holds one (shadow rays then cross the media and
    // the index-matched boundaries), and object's own.
    bool has_media() const { return has_media_; }
    bool has_medium(uint32_t object) const { return media_[object] != nullptr; }
    const Medium& medium(uint32_t object) const { return *media_[object]; }
    const Environment& environment() const { return scene_.environment; }
    const Scene& scene() const { return scene_; }

    // Emitters: the environment (if present) and the area lights.
    size_t emitter_count() const { return area_lights_.size() + (scene_.environment.present() ? 1 : 0); }
    size_t area_light_count() const { return area_lights_.size(); }
    // The probability of choosing one emitter (uniform choice; 0 without emitters),
    // computed once rather than at every path vertex.
    float emitter_select_prob() const { return select_prob_; }
    uint32_t area_light_object(size_t i) const { return area_lights_[i].object; }
    // The emission of area light i when it is the same at every point (a fixed plan,
    // ClosurePlan::fixed), else null: its light samples then need no shading.
    const Rgb* fixed_light_emission(size_t i) const {
        return area_lights_[i].fixed ? &area_lights_[i].emission : nullptr;
    }
    // Probability density (per area) of sampling a point on `object` given it was chosen;
    // 0 if the object is not an area light.
    float area_pdf(uint32_t object) const { return inv_area_[object]; }
    void sample_area_light(size_t i, float u1, float u2, float u3, LightSample& s) const;
    // The emission-only shading point at a light sample.
    ShadingPoint light_point(const LightSample& s, uint32_t object, Vec3 towards_light) const;
    size_t triangle_count() const;

private:
    struct AreaLight {
        uint32_t object;
        std::vector<AliasEntry> triangles;  // chosen by area, in O(1)
        float area;
        bool fixed;    // the plan is fixed: `emission` is its emission everywhere
        Rgb emission;
    };
    // What shading_point reads of one object, as plain pointers in one entry: a hit
    // then loads one entry instead of the mesh through the scene and two nested vectors.
    struct ObjectView {
        const uint32_t* indices;
        const Vec3 *positions, *normals, *face_normals;
        const float* uvs;
        const std::array<Vec3, 2>* tangents;  // dPdu, dPdv per triangle
        bool reads_params;                    // the plan reads u, v (and maybe dPdu, dPdv)
        bool reads_tangents;                  // the plan reads dPdu, dPdv
    };
    const Scene& scene_;
    std::vector<ObjectView> views_;
    RTCDevice device_ = nullptr;
    RTCScene rtc_ = nullptr;
    std::vector<std::unique_ptr<ClosurePlan>> plans_;
    std::vector<AreaLight> area_lights_;
    std::vector<float> inv_area_;
    std::vector<std::vector<Vec3>> face_normals_;
    std::vector<std::vector<std::array<Vec3, 2>>> uv_tangents_;  // dPdu, dPdv per triangle
    std::vector<std::unique_ptr<Medium>> media_;  // null: no medium inside
    float select_prob_ = 0;
    bool has_pass_through_ = false, has_media_ = false, has_varying_plan_ = false;
    bool empty_ = true;  // no triangle: every ray misses, Embree is not asked
};

}  // namespace cl::render
