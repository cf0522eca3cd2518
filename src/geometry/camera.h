// pbrt-v4's "perspective" and "orthographic" cameras: screen window (default: [−1, 1] on the
// shorter image axis), pixel centres at +0.5, raster y down; perspective: fov on the shorter axis;
// orthographic: parallel rays along camera +z from the screen-window point on the z = 0 plane;
// optional thin lens (lensradius, focaldistance) for both.
#pragma once

#include <cstdint>

#include "core/transform.h"

namespace tessera {

struct CameraParams {
    Transform camera_from_world;  ///< the CTM at the Camera directive
    int xres = 1280, yres = 720;
    float fov_degrees = 90;
    bool has_screen_window = false;
    float screen_window[4] = {0, 0, 0, 0};  ///< x0 x1 y0 y1
    float lens_radius = 0, focal_distance = 1e6f;
    bool orthographic = false;  ///< pbrt-v4 "orthographic" (fov unused)
    /// Samples per pixel of the render (0: unlimited), for pbrt-v4's ray-differential scale
    /// max(1/8, 1/√spp) (RayDifferentialScale below).
    uint64_t samples_per_pixel = 1;
    /// Some texture filters over the ray footprint (image maps, checkerboards, bump maps): the
    /// integrators then carry ray differentials (integrators/footprint.h).
    bool texture_footprints = false;
};

/// A camera ray's two offset rays, for one pixel step in raster x and in raster y (pbrt-v4's
/// RayDifferential rx/ry), already scaled by the render's ray-differential scale.
struct RayDifferentials {
    Vec3f rx_o, rx_d, ry_o, ry_d;
};

/// pbrt-v4's camera-ray differential scale, max(1/8, 1/√spp) (RayIntegrator::EvaluatePixelSample
/// and CameraBase::Approximate_dp_dxy); 1/8 for an unlimited render (spp = 0), the limit.
float ray_differential_scale(uint64_t samples_per_pixel);

/// pbrt-v4's projective cameras ("perspective", "orthographic": CameraParams::orthographic).
class ProjectiveCamera {
public:
    explicit ProjectiveCamera(const CameraParams& p);
    /// World-space ray through continuous raster position (px, py) (pixel (i,j) spans
    /// [i,i+1)×[j,j+1), row 0 at the top), lens sample (u, v) in [0,1)². Direction normalised.
    /// Camera ray weight is 1 (pbrt-v4: no cos⁴ factor).
    Ray generate_ray(float px, float py, float lens_u = 0.5f, float lens_v = 0.5f) const;
    /// Camera-space depth (z) of a world point.
    float camera_depth(const Vec3f& p) const;
    /// The differentials of a ray made by generate_ray (pbrt-v4's GenerateRayDifferential, then
    /// ScaleDifferentials by ray_differential_scale): a pure function of the ray, which fixes
    /// its film point and lens point. Perspective: the offset rays leave the same lens point
    /// towards the focus-plane point (the pinhole's point) of the film point moved by one pixel;
    /// orthographic: from the moved film point (thin lens: the same origin, refocused).
    RayDifferentials differentials(const Ray& camera_ray) const;
    /// pbrt-v4's CameraBase::Approximate_dp_dxy: the screen-space change of a point p (world)
    /// on the plane with normal n, from the camera's smallest ray differentials turned to look
    /// at p, times the differential scale. For hits after a non-specular bounce.
    void approximate_dp_dxy(const Vec3f& p, const Vec3f& n, Vec3f& dpdx, Vec3f& dpdy) const;
    int xres() const { return xres_; }
    bool texture_footprints() const { return footprints_; }
    int yres() const { return yres_; }

private:
    Transform world_from_camera_, camera_from_world_;
    int xres_, yres_;
    float x0_, x1_, y0_, y1_;  ///< screen window
    float tan_half_;
    float lens_radius_, focal_distance_;
    bool orthographic_;
    float diff_scale_;  ///< ray_differential_scale(samples_per_pixel)
    bool footprints_;
    /// pbrt-v4's FindMinimumDifferentials (camera space, unscaled): the smallest origin and
    /// (ray-local) direction differentials over 512 rays along the film's diagonal.
    Vec3f min_pos_dx_, min_pos_dy_, min_dir_dx_, min_dir_dy_;
    void find_minimum_differentials();
    /// Unscaled differentials of a camera-space ray (origin o, unit direction d).
    void camera_space_differentials(const Vec3d& o, const Vec3d& d, Vec3d& rxo, Vec3d& rxd,
                                    Vec3d& ryo, Vec3d& ryd) const;
};

}  // namespace tessera
