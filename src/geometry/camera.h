// pbrt-v4's "perspective" and "orthographic" cameras: screen window (default: [−1, 1] on the
// shorter image axis), pixel centres at +0.5, raster y down; perspective: fov on the shorter axis;
// orthographic: parallel rays along camera +z from the screen-window point on the z = 0 plane;
// optional thin lens (lensradius, focaldistance) for both.
#pragma once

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
};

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
    int xres() const { return xres_; }
    int yres() const { return yres_; }

private:
    Transform world_from_camera_, camera_from_world_;
    int xres_, yres_;
    float x0_, x1_, y0_, y1_;  ///< screen window
    float tan_half_;
    float lens_radius_, focal_distance_;
    bool orthographic_;
};

}  // namespace tessera
