// pbrt-v4 perspective camera conventions: fov on the shorter axis, pixel centres at +0.5,
// raster y down, world +x on the image right for LookAt along +z with +y up.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "geometry/camera.h"

using namespace tessera;

namespace {
CameraParams look_along_z(int w, int h, float fov) {
    CameraParams p;
    p.camera_from_world = Transform::look_at({0, 0, 0}, {0, 0, 1}, {0, 1, 0});
    p.xres = w;
    p.yres = h;
    p.fov_degrees = fov;
    return p;
}
void expect_dir(const Vec3f& got, Vec3d want) {
    want = normalize(want);
    EXPECT_NEAR(got.x, want.x, 1e-6);
    EXPECT_NEAR(got.y, want.y, 1e-6);
    EXPECT_NEAR(got.z, want.z, 1e-6);
}
}  // namespace

TEST(PerspectiveCamera, CentreRayLooksForward) {
    const ProjectiveCamera cam(look_along_z(200, 100, 90));
    expect_dir(cam.generate_ray(100, 50).d, {0, 0, 1});
}

TEST(PerspectiveCamera, CornersLandscapeFovOnShorterAxis) {
    // 200×100, fov 90: screen x ∈ [−2, 2], y ∈ [−1, 1], tan(45°) = 1.
    const ProjectiveCamera cam(look_along_z(200, 100, 90));
    expect_dir(cam.generate_ray(0, 0).d, {-2, 1, 1});     // top left
    expect_dir(cam.generate_ray(200, 0).d, {2, 1, 1});    // top right
    expect_dir(cam.generate_ray(0, 100).d, {-2, -1, 1});  // bottom left
    expect_dir(cam.generate_ray(200, 100).d, {2, -1, 1}); // bottom right
}

TEST(PerspectiveCamera, CornersPortraitFovOnShorterAxis) {
    const ProjectiveCamera cam(look_along_z(100, 200, 60));
    const double t = std::tan(M_PI / 6);
    expect_dir(cam.generate_ray(0, 0).d, {-t, 2 * t, 1});
    expect_dir(cam.generate_ray(100, 200).d, {t, -2 * t, 1});
}

TEST(PerspectiveCamera, PixelCentreAtHalf) {
    // Pixel (0, 0)'s centre (0.5, 0.5) of a 2×2 image with fov 90 looks at screen (−0.5, 0.5).
    const ProjectiveCamera cam(look_along_z(2, 2, 90));
    expect_dir(cam.generate_ray(0.5f, 0.5f).d, {-0.5, 0.5, 1});
}

TEST(PerspectiveCamera, ScreenWindowOverridesDefault) {
    CameraParams p = look_along_z(100, 100, 90);
    p.has_screen_window = true;
    const float sw[4] = {0, 1, 0, 1};
    std::copy(sw, sw + 4, p.screen_window);
    const ProjectiveCamera cam(p);
    expect_dir(cam.generate_ray(0, 0).d, {0, 1, 1});
    expect_dir(cam.generate_ray(100, 100).d, {1, 0, 1});
}

TEST(PerspectiveCamera, MirroredLookAtSwapsImageSides) {
    // Scale -1 1 1 before LookAt (how the right-handed Cornell data is transcribed): world +x
    // now appears on the image LEFT.
    CameraParams p = look_along_z(100, 100, 90);
    p.camera_from_world = Transform::scale({-1, 1, 1}) * p.camera_from_world;
    const ProjectiveCamera cam(p);
    const Vec3f right_edge = cam.generate_ray(100, 50).d;
    EXPECT_LT(right_edge.x, 0.0f);
}

TEST(PerspectiveCamera, RayOriginIsEye) {
    CameraParams p;
    p.camera_from_world = Transform::look_at({1, 2, 3}, {1, 2, 4}, {0, 1, 0});
    p.xres = p.yres = 10;
    const ProjectiveCamera cam(p);
    const Ray r = cam.generate_ray(5, 5);
    EXPECT_NEAR(r.o.x, 1, 1e-6);
    EXPECT_NEAR(r.o.y, 2, 1e-6);
    EXPECT_NEAR(r.o.z, 3, 1e-6);
}

TEST(OrthographicCamera, ParallelRaysFromTheScreenWindow) {
    // pbrt-v4: 200×100 → screen x ∈ [−2, 2], y ∈ [−1, 1] in camera units on z = 0, rays +z.
    CameraParams p = look_along_z(200, 100, 90);
    p.orthographic = true;
    const ProjectiveCamera cam(p);
    for (const auto& [px, py, x, y] : {std::array<float, 4>{0, 0, -2, 1}, {200, 0, 2, 1},
                                      {0, 100, -2, -1}, {100, 50, 0, 0}, {150, 25, 1, 0.5f}}) {
        const Ray r = cam.generate_ray(px, py);
        expect_dir(r.d, {0, 0, 1});
        EXPECT_NEAR(r.o.x, x, 1e-6) << px << "," << py;
        EXPECT_NEAR(r.o.y, y, 1e-6) << px << "," << py;
        EXPECT_NEAR(r.o.z, 0, 1e-6);
    }
}

TEST(OrthographicCamera, ThinLensFocusesOnThePlane) {
    // Every lens sample of one pixel meets the same point on the plane z = focaldistance.
    CameraParams p = look_along_z(64, 64, 90);
    p.orthographic = true;
    p.lens_radius = 0.3f;
    p.focal_distance = 5;
    const ProjectiveCamera cam(p);
    const Ray c = cam.generate_ray(40, 20, 0.5f, 0.5f);  // lens centre: the pinhole ray
    const Vec3f focus = c.o + c.d * ((5 - c.o.z) / c.d.z);
    for (float u : {0.1f, 0.7f, 0.95f}) {
        const Ray r = cam.generate_ray(40, 20, u, 1 - u);
        const Vec3f hit = r.o + r.d * ((5 - r.o.z) / r.d.z);
        EXPECT_NEAR(hit.x, focus.x, 1e-4);
        EXPECT_NEAR(hit.y, focus.y, 1e-4);
        EXPECT_GT(std::abs(r.o.x - c.o.x) + std::abs(r.o.y - c.o.y), 1e-3);  // left the centre
    }
}
