// The one bridge to Embree 3: owns the device and the scene, registers triangle meshes and
// analytic shapes (user geometry with our intersectors), and answers closest-hit and shadow
// queries. Embree errors become tessera::EmbreeError carrying Embree's message.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include "core/math.h"
#include "geometry/shape.h"
#include "geometry/triangle_mesh.h"

namespace tessera {

struct EmbreeError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct RayHit {
    float t = kInfinity;
    uint32_t geom_id = ~0u;  ///< id returned by add_*
    uint32_t prim_id = 0;    ///< triangle index for meshes, 0 for analytic shapes
    float u = 0, v = 0;      ///< barycentrics (meshes)
};

class EmbreeScene {
public:
    EmbreeScene();
    ~EmbreeScene();
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    /// The mesh must outlive this scene and stay unmodified (its buffers are shared with Embree).
    uint32_t add_mesh(const TriangleMesh& mesh);
    /// The shape must outlive this scene.
    uint32_t add_analytic(const AnalyticShape* shape);
    /// Builds the BVH; call once after all add_* and before any query.
    void commit();
    /// World bounds of everything committed (lo > hi when empty).
    void bounds(Vec3f& lo, Vec3f& hi) const;

    /// Closest hit with t in (ray.tmin, ray.tmax). Thread-safe after commit().
    bool intersect(const Ray& ray, RayHit& hit) const;
    /// Any hit with t in (ray.tmin, ray.tmax). Thread-safe after commit().
    bool occluded(const Ray& ray) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace tessera
