// Spheres (pbrt-v4 "sphere": radius, zmin, zmax, phimax about the object origin, any
// object-to-world transform) intersected by our own numerically robust quadratic solver.
#pragma once

#include "core/transform.h"
#include "geometry/quadrics.h"

namespace tessera {

/// Both roots of |o + t·d − c|² = r² with t0 <= t1, computed in the robust form of Haines et al.
/// (Ray Tracing Gems, ch. 7): the discriminant from the perpendicular distance of the centre to
/// the line, and the second root from the product of roots (no cancellation). Returns false when
/// the line misses (a tangent line returns t0 == t1).
bool sphere_roots(const Vec3f& o, const Vec3f& d, const Vec3f& c, float r, float& t0, float& t1);

/// Nearest root in (tmin, tmax): t0 if valid, else t1 (origin inside the sphere); false if none.
bool intersect_sphere(const Vec3f& o, const Vec3f& d, const Vec3f& c, float r, float tmin,
                      float tmax, float& t);

/// Full or partial sphere (pbrt-v4): the part of |p| = radius with zmin <= z <= zmax and
/// 0 <= φ <= phimax; a ray whose near hit is clipped away goes on to the far hit. Normal outward
/// (object space). uv = (φ/phimax, (θ − θ(zmin)) / (θ(zmax) − θ(zmin))), θ = acos(z/r), so the
/// full sphere has v = 1 − θ/π.
class SphereShape final : public QuadricShape {
  public:
    /// Full sphere. reverse: normals point inwards (ReverseOrientation xor a
    /// handedness-swapping transform; the caller combines the two).
    SphereShape(const Transform& object_to_world, float radius, bool reverse);
    /// Partial sphere: zmin/zmax are swapped if needed and clamped to [−radius, radius];
    /// phimax_deg in (0, 360]. Requires radius > 0 and zmin < zmax after clamping (the factory
    /// validates).
    SphereShape(const Transform& object_to_world, float radius, float zmin, float zmax,
                float phimax_deg, bool reverse);

    /// Uniform cone sampling of the visible cap when ref is outside a full sphere and the
    /// transform is a similarity (no shear/anisotropic scale); area sampling otherwise.
    bool sample_solid_angle(const Vec3f& ref, float u0, float u1, ShapeSample& out) const override;
    /// Solid-angle density matching sample_solid_angle.
    float pdf_solid_angle(const Vec3f& ref, const SurfacePoint& on) const override;
    bool intersect(const Vec3f& o, const Vec3f& d, float tmin, float tmax, float& t) const override;
    /// True when no clipping applies (zmin = −r, zmax = r, phimax = 360°).
    bool is_full() const { return full_; }

  private:
    bool intersect_local(const Vec3d& o, const Vec3d& d, double tmin, double tmax,
                         double& t) const override;
    Local local_at(const Vec3d& p) const override;
    void local_derivatives(Local& l) const override;
    Vec3d sample_local(double u0, double u1) const override;
    double local_area() const override;
    void local_bounds(Vec3d& lo, Vec3d& hi) const override;
    /// Full sphere seen from outside under a similarity: the cone-sampling case.
    bool cone_case(const Vec3f& ref) const;

    double radius_, zmin_, zmax_, phimax_;
    double theta_zmin_, theta_zmax_;
    bool full_;
    Vec3f centre_;        ///< world centre (similarity only)
    float world_radius_;  ///< world radius (similarity only)
};

}  // namespace tessera
