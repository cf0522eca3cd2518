// Triangle meshes in world space (transformed at load) and single triangles as Shapes for
// area lights (pbrt-v4 makes one area light per triangle).
#pragma once

#include <cstdint>
#include <vector>

#include "core/transform.h"
#include "geometry/shape.h"

namespace tessera {

struct TriangleMesh {
    std::vector<Vec3f> p;           ///< world-space positions
    std::vector<Vec3f> n;           ///< optional per-vertex shading normals (world, unit)
    std::vector<Vec2f> uv;          ///< optional per-vertex uv
    std::vector<uint32_t> indices;  ///< 3 per triangle
    /// Geometric normals are cross(p1−p0, p2−p0) (pbrt-v4), negated when true
    /// (ReverseOrientation xor a handedness-swapping transform). With shading normals present,
    /// pbrt-v4 instead aligns ng with the interpolated normal; so do we.
    bool flip_normals = false;

    size_t triangle_count() const { return indices.size() / 3; }
    /// Surface data at barycentrics (b1, b2) of triangle `tri` (Embree's u, v).
    SurfacePoint surface_at(uint32_t tri, float b1, float b2) const;
    /// surface_at without the derivatives (∂p/∂u, ∂p/∂v, ∂n/∂u, ∂n/∂v stay zero): p, the normals
    /// and uv, bit for bit as surface_at has them. What a light sample needs.
    SurfacePoint point_at(uint32_t tri, float b1, float b2) const;
    float triangle_area(uint32_t tri) const;
    /// ∂p/∂u and ∂p/∂v of triangle `tri` as pbrt-v4 computes them: from the vertex uv, or from
    /// pbrt's default uv (0,0), (1,0), (1,1) (which gives p1 − p0, p2 − p1) when the mesh has
    /// none; pbrt's coordinate system about cross(p2 − p0, p1 − p0) when the uv or the triangle
    /// is degenerate. World space, not normalised.
    void triangle_derivatives(uint32_t tri, Vec3f& dpdu, Vec3f& dpdv) const;
    Vec3f triangle_dpdu(uint32_t tri) const;  ///< the dpdu of triangle_derivatives
    /// ∂n/∂u, ∂n/∂v of the interpolated vertex normal (zero without normals), by pbrt-v4's solve
    /// over the same uv. pbrt differentiates the normals as transformed (not normalised); ours
    /// are unit, which is the same for unit normals under a rigid transform.
    void normal_derivatives(uint32_t tri, Vec3f& dndu, Vec3f& dndv) const;
};

/// Builds a world-space mesh from object-space data (validates indices; throws
/// std::invalid_argument with a message naming the problem).
TriangleMesh make_triangle_mesh(const Transform& object_to_world, bool reverse_orientation,
                                const std::vector<Vec3f>& p, const std::vector<int>& indices,
                                const std::vector<Vec3f>& n, const std::vector<Vec2f>& uv);

class TriangleShape final : public Shape {
public:
    /// The mesh's vertices must not change afterwards (the area is computed here, once: every
    /// light sample and emitter hit divides by it).
    TriangleShape(const TriangleMesh* mesh, uint32_t tri)
        : mesh_(mesh), tri_(tri), area_(mesh->triangle_area(tri)) {}
    float area() const override { return area_; }
    /// Uniform in area (square-root parameterisation); pdf = 1/area.
    ShapeSample sample_area(float u0, float u1) const override;

private:
    const TriangleMesh* mesh_;
    uint32_t tri_;
    float area_;
};

}  // namespace tessera
