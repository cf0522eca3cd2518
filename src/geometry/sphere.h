// Spheres (pbrt-v4 "sphere": radius, centred at the object origin, any object-to-world
// transform) intersected by our own numerically robust quadratic solver.
#pragma once

#include "core/transform.h"
#include "geometry/shape.h"

namespace tessera {

/// Both roots of |o + t·d − c|² = r² with t0 <= t1, computed in the robust form of Haines et al.
/// (Ray Tracing Gems, ch. 7): the discriminant from the perpendicular distance of the centre to
/// the line, and the second root from the product of roots (no cancellation). Returns false when
/// the line misses (a tangent line returns t0 == t1).
bool sphere_roots(const Vec3f& o, const Vec3f& d, const Vec3f& c, float r, float& t0, float& t1);

/// Nearest root in (tmin, tmax): t0 if valid, else t1 (origin inside the sphere); false if none.
bool intersect_sphere(const Vec3f& o, const Vec3f& d, const Vec3f& c, float r, float tmin,
                      float tmax, float& t);

class SphereShape final : public AnalyticShape {
public:
    /// reverse: normals point inwards (ReverseOrientation, or a handedness-swapping transform).
    SphereShape(const Transform& object_to_world, float radius, bool reverse);

    float area() const override;
    ShapeSample sample_area(float u0, float u1) const override;
    /// Uniform cone sampling of the visible cap when ref is outside and the transform is a
    /// similarity (no shear/anisotropic scale); area sampling otherwise.
    bool sample_solid_angle(const Vec3f& ref, float u0, float u1, ShapeSample& out) const override;
    float pdf_solid_angle(const Vec3f& ref, const SurfacePoint& on) const override;
    void bounds(Vec3f& lo, Vec3f& hi) const override;
    bool intersect(const Vec3f& o, const Vec3f& d, float tmin, float tmax, float& t) const override;
    SurfacePoint surface_at(const Vec3f& o, const Vec3f& d, float t) const override;

private:
    Transform to_world_, to_object_;
    float radius_;
    bool reverse_;
    bool similarity_;       ///< world shape is a sphere: centre_, world_radius_ valid
    Vec3f centre_;
    float world_radius_;
};

}  // namespace tessera
