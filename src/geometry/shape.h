// Shape interfaces: what lights need (area, sampling with pdfs) and what analytic shapes add
// for ray casting through Embree user geometry. All shapes live in world space and are immutable.
#pragma once

#include <cstdint>

#include "core/math.h"

namespace tessera {

/// How pbrt-v4 derives a point's shading tangents (its shading.dpdu and shading.dpdv, where bump
/// and normal maps start) from dpdu, dpdv and the normals; materials/bump.h computes them.
enum class ShadingTangents : uint8_t {
    kSurface,    ///< dpdu and dpdv themselves (analytic shapes, meshes without shading normals)
    kProjected,  ///< triangles with per-vertex normals: t = ns × dpdu, s = t × ns
    kRotated,    ///< bilinear patches with per-corner normals: dpdu, dpdv turned by the
                 ///< rotation that takes ng to ns
};

/// A point on a surface as the integrators see it.
struct SurfacePoint {
    Vec3f p;   ///< world position
    Vec3f ng;  ///< unit geometric normal, on the shape's outside (orientation rules: see shapes)
    Vec3f ns;  ///< unit shading normal, same hemisphere as ng
    Vec2f uv;  ///< surface parameterisation
    Vec3f dpdu{0, 0, 0};  ///< ∂p/∂u (not normalised; zero where a shape has no u direction)
    Vec3f dpdv{0, 0, 0};  ///< ∂p/∂v, as dpdu (pbrt-v4's conventions per shape)
    /// ∂n/∂u and ∂n/∂v of the shading normal (pbrt-v4's shading.dndu/dndv, which bump mapping's
    /// d·∂n/∂u term uses): the derivative of the unit surface normal (Weingarten equations) on
    /// analytic shapes and bilinear patches, of the interpolated vertex normal where a mesh has
    /// normals, zero on flat triangles and disks. World space as pbrt-v4 transforms them: as
    /// normals (inverse transpose, not normalised), and not negated when ng is flipped. Hits on
    /// materials with bump or normal maps carry dpdv, dndu, dndv; other hits and light samples
    /// may leave them zero (AnalyticShape::surface_at_without_derivatives).
    Vec3f dndu{0, 0, 0}, dndv{0, 0, 0};
    /// Screen-space derivatives of uv, per pixel step in x and y (pbrt-v4's dudx, dvdx, dudy,
    /// dvdy from ComputeDifferentials: integrators/footprint.h). Zero where no footprint is
    /// known (light samples; scenes whose textures do not filter): textures then read their
    /// full resolution.
    float dudx = 0, dvdx = 0, dudy = 0, dvdy = 0;
    ShadingTangents tangents = ShadingTangents::kSurface;
};

/// The shading frame of a surface point: z = ns, x along dpdu (arbitrary when dpdu is zero).
inline Frame shading_frame(const SurfacePoint& sp) { return Frame::from_normal_tangent(sp.ns, sp.dpdu); }

struct ShapeSample {
    SurfacePoint sp;
    float pdf = 0;  ///< density of sp.p: per unit area (sample_area) or per steradian (sample_solid_angle)
};

class Shape {
public:
    virtual ~Shape() = default;
    /// Surface area in world units².
    virtual float area() const = 0;
    /// Uniform point on the surface; pdf = 1/area (area measure).
    virtual ShapeSample sample_area(float u0, float u1) const = 0;
    /// A point that `ref` sees, pdf in solid angle at ref. Default: area sampling converted with
    /// dist²/|cos θ_light|. Returns false when the sample has zero density.
    virtual bool sample_solid_angle(const Vec3f& ref, float u0, float u1, ShapeSample& out) const;
    /// Solid-angle density at `ref` of sampling the point `on` (found by a ray from ref).
    virtual float pdf_solid_angle(const Vec3f& ref, const SurfacePoint& on) const;
};

/// A shape intersected by our own code (Embree user geometry).
class AnalyticShape : public Shape {
public:
    /// World-space bounds.
    virtual void bounds(Vec3f& lo, Vec3f& hi) const = 0;
    /// Nearest hit with t in (tmin, tmax); returns false when none. d need not be normalised.
    virtual bool intersect(const Vec3f& o, const Vec3f& d, float tmin, float tmax, float& t) const = 0;
    /// Surface data at a hit found by intersect (p = o + t·d).
    virtual SurfacePoint surface_at(const Vec3f& o, const Vec3f& d, float t) const = 0;
    /// surface_at where dpdv, dndu, dndv may be left zero to save work (a hit whose material
    /// maps no shading, an alpha test). Default: surface_at.
    virtual SurfacePoint surface_at_without_derivatives(const Vec3f& o, const Vec3f& d,
                                                        float t) const {
        return surface_at(o, d, t);
    }
};

/// An area density at the surface point `on` converted to solid angle at `ref`:
/// pdf_area · dist² / |cos θ_on|; 0 when ref lies on `on` or sees it edge-on.
float area_to_solid_angle(const Vec3f& ref, const SurfacePoint& on, float pdf_area);

/// Pads world bounds by a relative 1e-5 (at least 1e-5 absolute), so float rounding of a
/// shape's transform or a flat box never culls a hit.
void pad_bounds(Vec3f& lo, Vec3f& hi);

}  // namespace tessera
