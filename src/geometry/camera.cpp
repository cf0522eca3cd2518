// Perspective and orthographic camera rays with pbrt-v4's screen-window and raster conventions.
#include "geometry/camera.h"

#include <cmath>

namespace tessera {

ProjectiveCamera::ProjectiveCamera(const CameraParams& p)
    : world_from_camera_(p.camera_from_world.inverse()), camera_from_world_(p.camera_from_world),
      xres_(p.xres), yres_(p.yres), lens_radius_(p.lens_radius), focal_distance_(p.focal_distance),
      orthographic_(p.orthographic) {
    const float aspect = float(xres_) / float(yres_);
    if (p.has_screen_window) {
        x0_ = p.screen_window[0];
        x1_ = p.screen_window[1];
        y0_ = p.screen_window[2];
        y1_ = p.screen_window[3];
    } else if (aspect > 1) {
        x0_ = -aspect, x1_ = aspect, y0_ = -1, y1_ = 1;
    } else {
        x0_ = -1, x1_ = 1, y0_ = -1 / aspect, y1_ = 1 / aspect;
    }
    tan_half_ = float(std::tan(double(p.fov_degrees) * M_PI / 360.0));
}

Ray ProjectiveCamera::generate_ray(float px, float py, float lens_u, float lens_v) const {
    const double xs = x0_ + (double(px) / xres_) * (double(x1_) - x0_);
    const double ys = y1_ - (double(py) / yres_) * (double(y1_) - y0_);
    // Perspective: from the eye towards the screen point scaled by tan(fov/2) on the plane z = 1;
    // orthographic: from the screen point itself on z = 0, along +z (pbrt-v4's
    // OrthographicCamera: screen space is camera space).
    Vec3d dir = orthographic_ ? Vec3d{0, 0, 1} : Vec3d{xs * tan_half_, ys * tan_half_, 1.0};
    Vec3d org = orthographic_ ? Vec3d{xs, ys, 0} : Vec3d{0, 0, 0};
    if (lens_radius_ > 0) {
        // Concentric disk sample (Shirley–Chiu), then refocus through the plane z = focal distance.
        const double a = 2.0 * lens_u - 1, b = 2.0 * lens_v - 1;
        double r = 0, phi = 0;
        if (a != 0 || b != 0) {
            if (std::abs(a) > std::abs(b)) {
                r = a, phi = M_PI / 4 * (b / a);
            } else {
                r = b, phi = M_PI / 2 - M_PI / 4 * (a / b);
            }
        }
        const Vec3d lens{lens_radius_ * r * std::cos(phi), lens_radius_ * r * std::sin(phi), 0};
        const Vec3d focus = org + dir * (double(focal_distance_) / dir.z);
        org = org + lens;
        dir = focus - org;
    }
    Ray ray;
    ray.o = Vec3f(world_from_camera_.point(org));
    ray.d = Vec3f(normalize(world_from_camera_.vector(normalize(dir))));
    return ray;
}

float ProjectiveCamera::camera_depth(const Vec3f& p) const {
    return float(camera_from_world_.point(Vec3d(p)).z);
}

}  // namespace tessera
