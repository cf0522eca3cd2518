// The one bridge to Embree 3: owns the device and the scene, registers triangle meshes, curves
// (Embree's native curve geometry) and analytic shapes (user geometry with our intersectors), and
// answers closest-hit and shadow queries. Alpha cut-outs: a triangle geometry with a mask gets
// Embree intersection/occlusion filters; a masked analytic shape gets intersectors that skip
// rejected hits and look further along the ray. Opaque geometry has neither. Embree errors
// become tessera::EmbreeError.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include "core/math.h"
#include "geometry/alpha_mask.h"
#include "geometry/curve.h"
#include "geometry/shape.h"
#include "geometry/triangle_mesh.h"

namespace tessera {

struct EmbreeError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// The queries one render makes, recorded for `scripts/bench --vs-embree`, which replays them
/// through Embree alone (EmbreeScene::trace_raw) to measure the traversal bound. Installed with
/// EmbreeScene::set_ray_log; while installed, every intersect/occluded call appends its ray to
/// the calling thread's buffer. Not installed (always, outside that benchmark), a query pays one
/// relaxed atomic load.
class RayLog {
public:
    struct Entry {
        Ray ray;
        bool shadow = false;  ///< occluded() rather than intersect()
    };
    RayLog();
    ~RayLog();
    RayLog(const RayLog&) = delete;
    RayLog& operator=(const RayLog&) = delete;
    void record(const Ray& ray, bool shadow);
    /// Every recorded ray, thread by thread (each thread's in the order it cast them).
    std::vector<Entry> take();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

struct RayHit {
    float t = kInfinity;
    uint32_t geom_id = ~0u;  ///< id returned by add_*
    uint32_t prim_id = 0;    ///< triangle index for meshes, 0 for analytic shapes
    uint32_t inst_id = ~0u;  ///< instance id (add_instance) when the hit is inside an instance
    float u = 0, v = 0;      ///< barycentrics (meshes)
};

class EmbreeScene {
public:
    EmbreeScene();
    ~EmbreeScene();
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    /// Adds a mesh to the top-level scene (prototype -1) or to a prototype (create_prototype);
    /// returns its geometry id within that scene. The data is copied into Embree's buffers.
    /// With `alpha`, every query (intersect and occluded) sees a hit only where the mask accepts
    /// it (α at the hit's surface point, the decision hashed from the ray and t); the mesh and
    /// the mask must then outlive this scene. nullptr: opaque, no filter.
    uint32_t add_mesh(const TriangleMesh& mesh, int prototype = -1,
                      const AlphaMask* alpha = nullptr);
    /// The shape (and the mask, when given: as for add_mesh) must outlive this scene.
    uint32_t add_analytic(const AnalyticShape* shape, int prototype = -1,
                          const AlphaMask* alpha = nullptr);
    /// Adds curve segments as Embree's native curve geometry (flat → RTC_GEOMETRY_TYPE_FLAT_
    /// BEZIER_CURVE, round → ROUND_BEZIER, normal-oriented → NORMAL_ORIENTED_BEZIER; RayHit::u
    /// is the segment's t, prim_id the segment). The set must outlive this scene: its filter
    /// drops hits on a curve whose tube holds the ray's origin (CurveSet::origin_inside), so a
    /// ray leaving a hair does not hit that hair again.
    uint32_t add_curves(const CurveSet& curves, int prototype = -1);
    /// A separate BVH for an object definition, instanced with add_instance (Embree instances:
    /// the prototype's geometry is stored once however many instances there are).
    int create_prototype();
    /// Builds the prototype's BVH; call after adding its geometry and before add_instance.
    void commit_prototype(int prototype);
    /// Places a committed prototype with an affine world-from-instance transform; returns the
    /// instance's id (RayHit::inst_id).
    uint32_t add_instance(int prototype, const Transform& world_from_instance);
    /// Builds the BVH; call once after all add_* and before any query.
    void commit();
    /// World bounds of everything committed (lo > hi when empty).
    void bounds(Vec3f& lo, Vec3f& hi) const;

    /// Closest hit with t in (ray.tmin, ray.tmax). Thread-safe after commit().
    bool intersect(const Ray& ray, RayHit& hit) const;
    /// Any hit with t in (ray.tmin, ray.tmax). Thread-safe after commit().
    bool occluded(const Ray& ray) const;

    /// Installs (nullptr: removes) the process-wide log of queries; not thread-safe against
    /// queries in flight, so set it between renders.
    static void set_ray_log(RayLog* log);
    /// The benchmark's bound: rtcIntersect1 / rtcOccluded1 on these rays and nothing else (no
    /// hit conversion, no log); returns how many hit. Thread-safe after commit().
    uint64_t trace_raw(const RayLog::Entry* rays, size_t count) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace tessera
