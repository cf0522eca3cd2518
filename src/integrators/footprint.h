// Ray differentials along a path, for the texture footprint (pbrt-v4's RayDifferential through
// PathIntegrator::Li): the camera ray's offset rays, kept through medium interfaces, bent by
// perfectly specular bounces (SurfaceInteraction::SpawnRay with a BSDF) and dropped after any
// other bounce, where the camera's approximation (Approximate_dp_dxy) takes over. At each hit
// they give dp/dx, dp/dy and the uv derivatives (ComputeDifferentials) that textures read from
// the surface point. Pure functions of the path's rays: renders stay bit-reproducible.
#pragma once

#include "geometry/camera.h"
#include "geometry/shape.h"
#include "materials/material.h"

namespace tessera {

/// pbrt-v4's ComputeDifferentials after dp/dx, dp/dy are known: the least-squares uv change
/// (dpdu, dpdv against dpdx, dpdy), clamped to ±1e8, 0 where not finite. Sets sp.dudx….
void set_uv_differentials(SurfacePoint& sp, const Vec3f& dpdx, const Vec3f& dpdy);

/// The tangent-plane (p, n) points of a ray differential: dp/dx, dp/dy. False when an offset
/// ray is parallel to the plane.
bool plane_dp_dxy(const RayDifferentials& rd, const Vec3f& p, const Vec3f& n, Vec3f& dpdx,
                  Vec3f& dpdy);

/// pbrt-v4's SpawnRay(rayi, bsdf, wi, flags, eta) differentials for a perfectly specular
/// reflection or transmission at the shading point sp (ns, dndu, dndv, uv derivatives), seen
/// along wo, with dp/dx, dp/dy of the hit. False when pbrt-v4 squashes them (too large).
bool specular_differentials(const RayDifferentials& in, const SurfacePoint& sp, const Vec3f& wo,
                            const Vec3f& wi, bool transmission, float eta, const Vec3f& dpdx,
                            const Vec3f& dpdy, RayDifferentials& out);

/// A path's differential state. Inactive (every call a no-op) unless the camera says that some
/// texture filters over the footprint, so scenes without such textures pay one branch per hit.
class PathFootprint {
public:
    PathFootprint(const ProjectiveCamera& camera, const Ray& camera_ray)
        : camera_(camera), active_(camera.texture_footprints()) {
        if (active_) {
            rd_ = camera.differentials(camera_ray);
            has_rd_ = true;
        }
    }
    /// At a scattering hit: dp/dx, dp/dy from the ray differentials (or the camera's
    /// approximation without them), and sp's uv derivatives.
    void at_hit(SurfacePoint& sp) {
        if (active_) compute(sp);
    }
    /// After the BSDF sample at shading point sp (the one at_hit's point became).
    void after_bounce(const SurfacePoint& sp, const Vec3f& wo, const BsdfSample& bs) {
        if (active_) bounce(sp, wo, bs);
    }
    /// A new ray that is not a specular continuation (a medium scattering): no differentials.
    void drop() { has_rd_ = false; }

private:
    void compute(SurfacePoint& sp);
    void bounce(const SurfacePoint& sp, const Vec3f& wo, const BsdfSample& bs);

    const ProjectiveCamera& camera_;
    bool active_;
    bool has_rd_ = false;
    RayDifferentials rd_;
    Vec3f dpdx_, dpdy_;
};

}  // namespace tessera
