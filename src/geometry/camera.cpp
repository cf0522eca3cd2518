// Perspective and orthographic camera rays with pbrt-v4's screen-window and raster conventions.
#include "geometry/camera.h"

#include <algorithm>
#include <cmath>

namespace tessera {

ProjectiveCamera::ProjectiveCamera(const CameraParams& p)
    : world_from_camera_(p.camera_from_world.inverse()), camera_from_world_(p.camera_from_world),
      xres_(p.xres), yres_(p.yres), lens_radius_(p.lens_radius), focal_distance_(p.focal_distance),
      orthographic_(p.orthographic), diff_scale_(ray_differential_scale(p.samples_per_pixel)),
      footprints_(p.texture_footprints) {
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
    find_minimum_differentials();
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

namespace tessera {

float ray_differential_scale(uint64_t samples_per_pixel) {
    if (samples_per_pixel == 0) return 0.125f;
    return std::max(0.125f, 1 / std::sqrt(float(samples_per_pixel)));
}

void ProjectiveCamera::camera_space_differentials(const Vec3d& o, const Vec3d& d, Vec3d& rxo,
                                                  Vec3d& rxd, Vec3d& ryo, Vec3d& ryd) const {
    // One pixel in raster x and y, in screen units (raster y runs down, screen y up).
    const double sx = (double(x1_) - x0_) / xres_, sy = -(double(y1_) - y0_) / yres_;
    rxo = ryo = o;
    if (orthographic_) {
        const Vec3d dx{sx, 0, 0}, dy{0, sy, 0};
        if (lens_radius_ > 0) {
            // The same lens point towards the moved film point's point of focus.
            const Vec3d focus = o + d * (double(focal_distance_) / d.z);
            rxd = normalize(focus + dx - o);
            ryd = normalize(focus + dy - o);
        } else {
            rxo = o + dx;
            ryo = o + dy;
            rxd = ryd = d;
        }
        return;
    }
    // The pinhole's point on the plane z = 1 (perspective: screen · tan(fov/2)).
    const double t = tan_half_;
    const Vec3d dx{sx * t, 0, 0}, dy{0, sy * t, 0};
    if (lens_radius_ > 0) {
        const Vec3d focus = o + d * (double(focal_distance_) / d.z);
        const Vec3d q = focus / focus.z;
        rxd = normalize((q + dx) * double(focal_distance_) - o);
        ryd = normalize((q + dy) * double(focal_distance_) - o);
    } else {
        const Vec3d q = d / d.z;
        rxd = normalize(q + dx);
        ryd = normalize(q + dy);
    }
}

RayDifferentials ProjectiveCamera::differentials(const Ray& ray) const {
    const Vec3d o = camera_from_world_.point(Vec3d(ray.o));
    const Vec3d d = normalize(camera_from_world_.vector(Vec3d(ray.d)));
    Vec3d rxo, rxd, ryo, ryd;
    camera_space_differentials(o, d, rxo, rxd, ryo, ryd);
    // pbrt-v4's ScaleDifferentials: o + (o_x − o)·s, d + (d_x − d)·s.
    const double s = diff_scale_;
    RayDifferentials r;
    r.rx_o = Vec3f(world_from_camera_.point(o + (rxo - o) * s));
    r.ry_o = Vec3f(world_from_camera_.point(o + (ryo - o) * s));
    r.rx_d = Vec3f(world_from_camera_.vector(d + (rxd - d) * s));
    r.ry_d = Vec3f(world_from_camera_.vector(d + (ryd - d) * s));
    return r;
}

void ProjectiveCamera::find_minimum_differentials() {
    const Vec3f inf{kInfinity, kInfinity, kInfinity};
    min_pos_dx_ = min_pos_dy_ = min_dir_dx_ = min_dir_dy_ = inf;
    const int n = 512;
    for (int i = 0; i < n; ++i) {
        // pbrt-v4 samples the film diagonal with the lens point at the lens centre.
        const float f = float(i) / float(n - 1);
        const Ray ray = generate_ray(f * float(xres_), f * float(yres_), 0.5f, 0.5f);
        const Vec3d o = camera_from_world_.point(Vec3d(ray.o));
        const Vec3d d = normalize(camera_from_world_.vector(Vec3d(ray.d)));
        Vec3d rxo, rxd, ryo, ryd;
        camera_space_differentials(o, d, rxo, rxd, ryo, ryd);
        const Vec3f dox(rxo - o), doy(ryo - o);
        if (length(dox) < length(min_pos_dx_)) min_pos_dx_ = dox;
        if (length(doy) < length(min_pos_dy_)) min_pos_dy_ = doy;
        // Directions in the ray's own frame (pbrt-v4's Frame::FromZ, which from_normal is).
        const Vec3f df32(d);
        const Frame fr = Frame::from_normal(df32);
        const Vec3f df = fr.to_local(df32);
        const Vec3f dxf = normalize(fr.to_local(Vec3f(rxd)));
        const Vec3f dyf = normalize(fr.to_local(Vec3f(ryd)));
        if (length(dxf - df) < length(min_dir_dx_)) min_dir_dx_ = dxf - df;
        if (length(dyf - df) < length(min_dir_dy_)) min_dir_dy_ = dyf - df;
    }
}

void ProjectiveCamera::approximate_dp_dxy(const Vec3f& p, const Vec3f& n, Vec3f& dpdx,
                                          Vec3f& dpdy) const {
    // pbrt-v4 turns camera space so that p lies on +z ("down z"), with RotateFromTo.
    const Vec3d pc = camera_from_world_.point(Vec3d(p));
    const Vec3d from = normalize(pc), z{0, 0, 1};
    const auto down_z = [&](const Vec3d& v) { return rotate_from_to(from, z, v); };
    const auto up_from_z = [&](const Vec3d& v) { return rotate_from_to(z, from, v); };
    const Vec3d pz = down_z(pc);
    const Vec3d nz = down_z(camera_from_world_.normal(Vec3d(n)));
    const double d = nz.z * pz.z;
    const auto hit = [&](const Vec3f& pos, const Vec3f& dir) {
        const Vec3d o(pos), w = Vec3d{0, 0, 1} + Vec3d(dir);
        const double t = -(dot(nz, o) - d) / dot(nz, w);
        return o + w * t;
    };
    const Vec3d px = hit(min_pos_dx_, min_dir_dx_), py = hit(min_pos_dy_, min_dir_dy_);
    const double s = diff_scale_;
    dpdx = Vec3f(world_from_camera_.vector(up_from_z(px - pz) * s));
    dpdy = Vec3f(world_from_camera_.vector(up_from_z(py - pz) * s));
}

}  // namespace tessera
