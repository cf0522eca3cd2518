// Analytic quadric shapes of pbrt (disk, cylinder, cone, paraboloid, hyperboloid) on a common
// base that owns the object-to-world transform, world-space area, area sampling and pdfs; each
// shape supplies object-space intersection, parameterisation and uniform sampling.
#pragma once

#include "core/transform.h"
#include "geometry/shape.h"

namespace tessera {

/// Real roots of a·t² + b·t + c = 0 with t0 <= t1, in the cancellation-free form
/// q = −(b + sign(b)·√(b² − 4ac))/2, t = q/a and c/q. a == 0 gives the linear root twice.
/// Returns false when there is no real root (or a == b == 0).
bool solve_quadratic(double a, double b, double c, double& t0, double& t1);

/// Both roots of |o + t·d|² = r² (sphere of radius r about the origin; pass o, d with zero z
/// for the z-axis cylinder) with t0 <= t1. Same robust form as sphere_roots (the discriminant
/// from the perpendicular distance of the centre to the line), in double precision.
bool centred_sphere_roots(const Vec3d& o, const Vec3d& d, double r, double& t0, double& t1);

/// Azimuth atan2(y, x) mapped to [0, 2π).
double azimuth(const Vec3d& p);

/// ∂p/∂u of a surface of revolution about z with u = φ/φmax: φmax·(−y, x, 0) (pbrt's dpdu
/// for every quadric; zero on the axis).
inline Vec3d azimuthal_dpdu(const Vec3d& p, double phimax) {
    return {-phimax * p.y, phimax * p.x, 0};
}

/// ∂n/∂u and ∂n/∂v of the unit normal normalize(dpdu × dpdv) of a surface with these first and
/// second partial derivatives (the Weingarten equations, from the first and second fundamental
/// forms, as pbrt-v4's quadrics and bilinear patches compute them). Zero where dpdu × dpdv or
/// EG − F² vanishes.
void weingarten(const Vec3d& dpdu, const Vec3d& dpdv, const Vec3d& d2pduu, const Vec3d& d2pduv,
                const Vec3d& d2pdvv, Vec3d& dndu, Vec3d& dndv);

/// Base of every quadric: the shape is defined in object space and placed by an affine
/// object-to-world transform. Rays are intersected in object space (an affine map preserves the
/// ray parameter t). Normals are the object-space orientation normal transformed as a normal,
/// negated when `flip` (ReverseOrientation xor a handedness-swapping transform; the caller
/// combines the two, as for SphereShape). Immutable after construction, hence thread-safe.
///
/// Area and pdfs: for a similarity transform (rotation, translation, uniform scale, mirror) the
/// world area is exact and area sampling is uniform (pdf = 1/area). Otherwise sample_area maps a
/// uniform object-space sample, whose world density is 1 / (A_object · J(p)) with J = |det M| ·
/// |M⁻ᵀ n̂| the area Jacobian at p; pdf_area and pdf_solid_angle return that exact density, and
/// area() is the documented approximation A_object · mean J over a 64×64 midpoint grid of the
/// sampling parameterisation (relative error ~1e-4 for moderate anisotropy).
class QuadricShape : public AnalyticShape {
  public:
    /// World area in world units² (exact for similarity transforms, see class comment).
    float area() const override { return area_; }
    /// Point from a uniform object-space sample; pdf in area measure (see class comment). Its
    /// dpdv, dndu, dndv are left zero (lights need none).
    ShapeSample sample_area(float u0, float u1) const override;
    /// Solid-angle density at ref of sample_solid_angle (the default: area sampling converted
    /// by dist²/|cos θ|), consistent with sample_area's position-dependent density.
    float pdf_solid_angle(const Vec3f& ref, const SurfacePoint& on) const override;
    /// Area-measure density of sample_area at the surface point `on`, per world unit².
    float pdf_area(const SurfacePoint& on) const;
    /// World bounds of the object bounds' 8 corners, padded by a relative 1e-5.
    void bounds(Vec3f& lo, Vec3f& hi) const override;
    /// Nearest unclipped hit with t in (tmin, tmax); world t (d need not be normalised).
    bool intersect(const Vec3f& o, const Vec3f& d, float tmin, float tmax, float& t) const override;
    /// Surface data at o + t·d, reprojected onto the exact surface; uv and derivatives as pbrt.
    SurfacePoint surface_at(const Vec3f& o, const Vec3f& d, float t) const override;
    SurfacePoint surface_at_without_derivatives(const Vec3f& o, const Vec3f& d,
                                                float t) const override;

    const Transform& object_to_world() const { return to_world_; }
    /// True when the transform is a similarity (area exact, sampling uniform).
    bool is_similarity() const { return similarity_; }

  protected:
    /// Object-space surface point, its (unnormalised, non-zero) orientation normal, uv, ∂p/∂u
    /// (pbrt's: u = φ/φmax, see azimuthal_dpdu), and — filled by local_derivatives only — ∂p/∂v
    /// and the normal's derivatives (pbrt-v3/v4's parameterisations; zero at a singular point of
    /// the parameterisation, e.g. an apex).
    struct Local {
        Vec3d p;
        Vec3d n;
        Vec2f uv;
        Vec3d dpdu;
        Vec3d dpdv;
        Vec3d dndu, dndv;
    };

    QuadricShape(const Transform& object_to_world, bool flip);
    /// Computes the world area; derived constructors call it last (it uses the virtual hooks).
    void finish_setup();

    /// Nearest unclipped object-space hit with t in (tmin, tmax).
    virtual bool intersect_local(const Vec3d& o, const Vec3d& d, double tmin, double tmax,
                                 double& t) const = 0;
    /// Projects a point near the surface onto it and returns normal and uv there.
    virtual Local local_at(const Vec3d& p) const = 0;
    /// Fills dpdv, dndu, dndv of a point local_at returned (only ray hits need them: bump maps).
    virtual void local_derivatives(Local& l) const = 0;
    /// Point uniformly distributed in object-space area for (u0, u1) uniform in [0,1)².
    virtual Vec3d sample_local(double u0, double u1) const = 0;
    /// Object-space area.
    virtual double local_area() const = 0;
    virtual void local_bounds(Vec3d& lo, Vec3d& hi) const = 0;

    /// World surface point of an object-space one (normal transformed, normalised, flipped;
    /// dpdu, dpdv transformed as vectors; dndu, dndv as normals, unnormalised and never flipped,
    /// as pbrt-v4 transforms a SurfaceInteraction).
    SurfacePoint to_world_point(const Local& l, bool derivatives) const;
    /// The surface point nearest-by-projection to a world point, as surface_at returns it;
    /// without `derivatives` dpdv, dndu, dndv stay zero (light sampling needs none).
    SurfacePoint world_point_at(const Vec3d& pw, bool derivatives) const;
    /// World area per object area at a point with object normal n.
    double jacobian(const Vec3d& n) const;

    Transform to_world_, to_object_;
    bool flip_;
    bool similarity_;
    double scale_ = 1;  ///< uniform scale factor when similarity_
    double det_ = 1;    ///< |det| of the linear part
    float area_ = 0;
};

/// pbrt-v4 "disk": the annulus innerradius <= ρ <= radius, 0 <= φ <= phimax in the plane
/// z = height. Normal +z (object space). uv = (φ/phimax, (radius − ρ)/(radius − innerradius)).
class DiskShape final : public QuadricShape {
  public:
    /// radius > inner_radius >= 0, phimax_deg in (0, 360] (validated by the factory).
    DiskShape(const Transform& object_to_world, float height, float radius, float inner_radius,
              float phimax_deg, bool flip);

  private:
    bool intersect_local(const Vec3d& o, const Vec3d& d, double tmin, double tmax,
                         double& t) const override;
    Local local_at(const Vec3d& p) const override;
    void local_derivatives(Local& l) const override;
    Vec3d sample_local(double u0, double u1) const override;
    double local_area() const override;
    void local_bounds(Vec3d& lo, Vec3d& hi) const override;

    double height_, radius_, inner_, phimax_;
};

/// pbrt-v4 "cylinder": the open tube ρ = radius, zmin <= z <= zmax, 0 <= φ <= phimax (no caps).
/// Normal points away from the axis. uv = (φ/phimax, (z − zmin)/(zmax − zmin)).
class CylinderShape final : public QuadricShape {
  public:
    /// radius > 0, zmin < zmax (swapped if not), phimax_deg in (0, 360].
    CylinderShape(const Transform& object_to_world, float radius, float zmin, float zmax,
                  float phimax_deg, bool flip);

  private:
    bool intersect_local(const Vec3d& o, const Vec3d& d, double tmin, double tmax,
                         double& t) const override;
    Local local_at(const Vec3d& p) const override;
    void local_derivatives(Local& l) const override;
    Vec3d sample_local(double u0, double u1) const override;
    double local_area() const override;
    void local_bounds(Vec3d& lo, Vec3d& hi) const override;

    double radius_, zmin_, zmax_, phimax_;
};

/// pbrt-v3 "cone": base circle of `radius` at z = 0, apex at z = height, 0 <= φ <= phimax, no
/// base cap. Normal points away from the axis (and up). uv = (φ/phimax, z/height).
class ConeShape final : public QuadricShape {
  public:
    /// radius > 0, height > 0, phimax_deg in (0, 360].
    ConeShape(const Transform& object_to_world, float radius, float height, float phimax_deg,
              bool flip);

  private:
    bool intersect_local(const Vec3d& o, const Vec3d& d, double tmin, double tmax,
                         double& t) const override;
    Local local_at(const Vec3d& p) const override;
    void local_derivatives(Local& l) const override;
    Vec3d sample_local(double u0, double u1) const override;
    double local_area() const override;
    void local_bounds(Vec3d& lo, Vec3d& hi) const override;

    double radius_, height_, phimax_;
};

/// pbrt-v3 "paraboloid": z = zmax·ρ²/radius², zmin <= z <= zmax, 0 <= φ <= phimax. Normal points
/// away from the axis (out of the bowl). uv = (φ/phimax, (z − zmin)/(zmax − zmin)).
class ParaboloidShape final : public QuadricShape {
  public:
    /// radius > 0, 0 <= zmin < zmax (swapped if not), phimax_deg in (0, 360].
    ParaboloidShape(const Transform& object_to_world, float radius, float zmin, float zmax,
                    float phimax_deg, bool flip);

  private:
    bool intersect_local(const Vec3d& o, const Vec3d& d, double tmin, double tmax,
                         double& t) const override;
    Local local_at(const Vec3d& p) const override;
    void local_derivatives(Local& l) const override;
    Vec3d sample_local(double u0, double u1) const override;
    double local_area() const override;
    void local_bounds(Vec3d& lo, Vec3d& hi) const override;

    double radius_, zmin_, zmax_, phimax_;
    double k_;  ///< z = k·ρ²
};

/// pbrt-v3 "hyperboloid": the surface swept by rotating the segment p1→p2 about the z axis by
/// 0..phimax, p(u, v) = Rz(u·phimax)·lerp(v, p1, p2) (pbrt-v3's uv). We intersect this exact
/// ruled surface, ρ²(s) = |q1 + s·e|² at s = (z − z1)/Δz; pbrt-v3 instead fits a z-centred
/// quadric through p2 and a further point of the line, which is the same surface only when the
/// waist lies at z = 0 (and never terminates for lines through the axis). The normal is pbrt's
/// ∂p/∂u × ∂p/∂v: away from the axis when p1.z < p2.z, towards it when p1.z > p2.z.
class HyperboloidShape final : public QuadricShape {
  public:
    /// p1.z != p2.z, phimax_deg in (0, 360].
    HyperboloidShape(const Transform& object_to_world, const Vec3f& p1, const Vec3f& p2,
                     float phimax_deg, bool flip);

  private:
    bool intersect_local(const Vec3d& o, const Vec3d& d, double tmin, double tmax,
                         double& t) const override;
    Local local_at(const Vec3d& p) const override;
    void local_derivatives(Local& l) const override;
    Vec3d sample_local(double u0, double u1) const override;
    double local_area() const override;
    void local_bounds(Vec3d& lo, Vec3d& hi) const override;
    /// ∫₀ˢ |∂p/∂φ × ∂p/∂s| ds: the area between v = 0 and v = s per radian of φ.
    double profile_integral(double s) const;
    double profile_density(double s) const;  ///< the integrand, |∂p/∂φ × ∂p/∂s| at s

    Vec3d p1_, p2_;
    double phimax_;
    double qx_, qy_, ex_, ey_, dz_;  ///< q1 = p1.xy, e = (p2 − p1).xy, Δz = p2.z − p1.z
    double qq_, qe_, ee_;            ///< |q1|², q1·e, |e|²
    double alpha_, beta_, gamma_;  ///< |∂p/∂φ × ∂p/∂s|² = α s² + β s + γ (per unit φ)
    double total_;                 ///< profile_integral(1)
};

}  // namespace tessera
