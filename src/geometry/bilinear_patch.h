// Bilinear patches (pbrt-v4 "bilinearmesh"): exact ray–patch intersection, pbrt's surface
// parameterisation, accurate area, and area sampling with an exactly known density.
#pragma once

#include <array>
#include <optional>

#include "geometry/shape.h"

namespace tessera {

/// Per-patch vertex data in world space, in pbrt's corner order p00, p10, p01, p11 (so the
/// boundary runs p00 → p10 → p11 → p01) and p(u, v) = lerp(u, lerp(v, p00, p01),
/// lerp(v, p10, p11)).
struct BilinearPatchCorners {
    std::array<Vec3f, 4> p;
    std::optional<std::array<Vec2f, 4>> uv;  ///< texture uv per corner (else uv = (u, v))
    /// World shading normals per corner (interpolated, then normalised), already negated for
    /// ReverseOrientation (pbrt flips N by ReverseOrientation only: the inverse transpose keeps
    /// them outward under mirrors).
    std::optional<std::array<Vec3f, 4>> n;
};

/// One bilinear patch as Embree user geometry. Geometric normal normalize(∂p/∂u × ∂p/∂v),
/// negated when `flip` (ReverseOrientation xor a handedness-swapping transform); with shading
/// normals the geometric normal is turned to their side (pbrt-v4). uv and dpdu as pbrt-v4: the
/// patch's (u, v) and ∂p/∂u, or, with per-corner uv, their bilinear interpolation and pbrt's
/// ∂p/∂s. Area sampling draws (u, v) from the bilinear interpolation of |∂p/∂u × ∂p/∂v| at the
/// corners (pbrt-v4's warp; uniform for parallelograms) and reports that exact density per unit
/// area. Degenerate (zero-area) patches are never hit and sample with pdf 0. Immutable.
/// dpdv, dndu, dndv as pbrt-v4: with per-corner uv ∂p/∂t (turned to keep the orientation), and
/// ∂n from fundamental forms that mix (s, t) first with (u, v) second derivatives before
/// converting to (s, t) — exact without uv, off by ∂t/∂v (∂n/∂s) and ∂s/∂u (∂n/∂t) for
/// (s, t) = (a·u, b·v); with corner normals ∂n is that of their interpolation.
class BilinearPatchShape final : public AnalyticShape {
  public:
    BilinearPatchShape(const BilinearPatchCorners& corners, bool flip);

    /// Exact for parallelograms; otherwise adaptive Gauss–Legendre quadrature of
    /// |∂p/∂u × ∂p/∂v| (relative error < 1e-7).
    float area() const override { return area_; }
    /// pdf in area measure: the density of the bilinear warp divided by |∂p/∂u × ∂p/∂v|.
    ShapeSample sample_area(float u0, float u1) const override;
    /// Solid-angle density of sample_solid_angle (area sampling converted) at the point `on`,
    /// whose (u, v) is recovered by intersecting the line ref → on.p.
    float pdf_solid_angle(const Vec3f& ref, const SurfacePoint& on) const override;
    /// Corner bounds (the patch lies in their convex hull), padded.
    void bounds(Vec3f& lo, Vec3f& hi) const override;
    /// Nearest hit with t in (tmin, tmax), solved in double precision (see the .cpp).
    bool intersect(const Vec3f& o, const Vec3f& d, float tmin, float tmax, float& t) const override;
    SurfacePoint surface_at(const Vec3f& o, const Vec3f& d, float t) const override;
    SurfacePoint surface_at_without_derivatives(const Vec3f& o, const Vec3f& d,
                                                float t) const override;

    /// Surface point at patch parameters (u, v) in [0, 1]²; without `derivatives` dndu and dndv
    /// stay zero (area sampling for lights leaves them out).
    SurfacePoint point_at(double u, double v, bool derivatives = true) const;
    /// Area density of sample_area at patch parameters (u, v) (0 where the patch is degenerate).
    double pdf_area_at(double u, double v) const;

  private:
    /// A solution of o + t·d = p(u, v).
    struct Root {
        double u, v, t;
    };
    /// The (at most two) solutions; `clip`: only those with u, v in [0, 1]; otherwise u, v are
    /// clamped into [0, 1] (used to recover the parameters of a known surface point).
    int roots(const Vec3d& o, const Vec3d& d, bool clip, Root out[2]) const;
    /// (u, v) of the root whose t is closest to `t`; false when the line misses the patch.
    bool params_near(const Vec3d& o, const Vec3d& d, double t, double& u, double& v) const;
    Vec3d position(double u, double v) const;
    Vec3d normal_unnormalised(double u, double v) const;  ///< ∂p/∂u × ∂p/∂v

    Vec3d p00_, p10_, p01_, p11_;
    BilinearPatchCorners data_;
    bool flip_;
    std::array<double, 4> w_;  ///< |∂p/∂u × ∂p/∂v| at (0,0), (1,0), (0,1), (1,1)
    float area_ = 0;
};

}  // namespace tessera
