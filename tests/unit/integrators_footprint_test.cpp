// Ray differentials and texture footprints (geometry/camera.h, integrators/footprint.h):
// camera differentials against finite differences of generated rays, pbrt-v4's differential
// scale, the camera approximation, uv derivatives on a known plane, and a far high-frequency
// image texture that renders to its mean grey (and aliases without the footprint).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "app/render_source.h"
#include "integrators/footprint.h"
#include "integrators/integrator.h"
#include "scene/parser.h"
#include "scene/scene_builder.h"
#include "image_test_util.h"

namespace tessera {
namespace {

void expect_near(const Vec3f& a, const Vec3f& b, float tol, const std::string& what) {
    EXPECT_NEAR(a.x, b.x, tol) << what;
    EXPECT_NEAR(a.y, b.y, tol) << what;
    EXPECT_NEAR(a.z, b.z, tol) << what;
}

CameraParams camera_params(uint64_t spp) {
    CameraParams p;
    // Looking from (1, 2, 3) towards (0, 0, 0), up y (a general orientation).
    const Vec3d eye{1, 2, 3}, at{0, 0, 0}, up{0, 1, 0};
    p.camera_from_world = Transform::look_at(eye, at, up);
    p.xres = 40;
    p.yres = 30;
    p.fov_degrees = 50;
    p.samples_per_pixel = spp;
    return p;
}

TEST(Footprint, DifferentialScaleIsPbrtV4s) {
    EXPECT_EQ(ray_differential_scale(1), 1.0f);
    EXPECT_EQ(ray_differential_scale(16), 0.25f);
    EXPECT_EQ(ray_differential_scale(64), 0.125f);
    EXPECT_EQ(ray_differential_scale(4096), 0.125f);  // never below 1/8
    EXPECT_EQ(ray_differential_scale(0), 0.125f);     // unlimited: the limit
}

TEST(Footprint, PinholeDifferentialsAreTheNeighbouringPixelsRays) {
    for (uint64_t spp : {1u, 4u, 256u}) {
        const ProjectiveCamera cam(camera_params(spp));
        const float s = ray_differential_scale(spp);
        for (float px : {0.3f, 17.5f, 39.2f})
            for (float py : {0.7f, 12.25f, 29.9f}) {
                const Ray r = cam.generate_ray(px, py);
                const RayDifferentials d = cam.differentials(r);
                const Ray rx = cam.generate_ray(px + 1, py), ry = cam.generate_ray(px, py + 1);
                // Same origin; direction d + (d_x − d)·s with d_x the next pixel's ray.
                expect_near(d.rx_o, r.o, 1e-5f, "rx origin");
                expect_near(d.ry_o, r.o, 1e-5f, "ry origin");
                expect_near(d.rx_d, r.d + (rx.d - r.d) * s, 2e-6f, "rx direction");
                expect_near(d.ry_d, r.d + (ry.d - r.d) * s, 2e-6f, "ry direction");
            }
    }
}

TEST(Footprint, ThinLensAndOrthographicDifferentials) {
    CameraParams p = camera_params(1);
    p.lens_radius = 0.2f;
    p.focal_distance = 3;
    const ProjectiveCamera lens(p);
    // The offset ray leaves the same lens point towards the next pixel's point of focus: the
    // ray generate_ray makes for that pixel and lens sample.
    const Ray r = lens.generate_ray(10.5f, 20.5f, 0.8f, 0.3f);
    const RayDifferentials d = lens.differentials(r);
    const Ray rx = lens.generate_ray(11.5f, 20.5f, 0.8f, 0.3f);
    expect_near(d.rx_o, rx.o, 1e-5f, "lens rx origin");
    expect_near(normalize(d.rx_d), rx.d, 2e-6f, "lens rx direction");
    p = camera_params(1);
    p.orthographic = true;
    const ProjectiveCamera ortho(p);
    const Ray o = ortho.generate_ray(10.5f, 20.5f), oy = ortho.generate_ray(10.5f, 21.5f);
    const RayDifferentials od = ortho.differentials(o);
    expect_near(od.ry_o, oy.o, 1e-5f, "ortho ry origin");
    expect_near(od.ry_d, o.d, 1e-6f, "ortho ry direction");
}

TEST(Footprint, PlaneIntersectionsGiveUvDerivatives) {
    // The plane z = 0 with u = x, v = y, seen straight down by an orthographic camera of
    // 2×2 screen units over 8×8 pixels: one pixel is ¼ unit, so ∂u/∂x = ±¼ and ∂v/∂y = ±¼.
    CameraParams p;
    p.camera_from_world = Transform::look_at({0, 0, 5}, {0, 0, 0}, {0, 1, 0});
    p.xres = p.yres = 8;
    p.orthographic = true;
    const ProjectiveCamera cam(p);
    const Ray r = cam.generate_ray(3.5f, 4.5f);
    const RayDifferentials d = cam.differentials(r);
    SurfacePoint sp;
    sp.p = r.o + r.d * 5.0f;
    sp.ng = {0, 0, 1};
    sp.dpdu = {1, 0, 0};
    sp.dpdv = {0, 1, 0};
    Vec3f dpdx, dpdy;
    ASSERT_TRUE(plane_dp_dxy(d, sp.p, sp.ng, dpdx, dpdy));
    set_uv_differentials(sp, dpdx, dpdy);
    EXPECT_NEAR(std::abs(sp.dudx), 0.25f, 1e-6f);
    EXPECT_NEAR(sp.dvdx, 0, 1e-6f);
    EXPECT_NEAR(sp.dudy, 0, 1e-6f);
    EXPECT_NEAR(std::abs(sp.dvdy), 0.25f, 1e-6f);
    // On the optical axis the camera's approximation is exact for this camera (every ray has
    // the same differentials); off it, pbrt-v4 turns them towards the point, as for a pinhole.
    Vec3f ax, ay;
    cam.approximate_dp_dxy({0, 0, 0}, sp.ng, ax, ay);
    expect_near(ax, dpdx, 1e-6f, "approximate dp/dx");
    expect_near(ay, dpdy, 1e-6f, "approximate dp/dy");
    // Doubled dpdu halves ∂u/∂x.
    sp.dpdu = {2, 0, 0};
    set_uv_differentials(sp, dpdx, dpdy);
    EXPECT_NEAR(std::abs(sp.dudx), 0.125f, 1e-6f);
    // A degenerate parameterisation gives no derivatives (pbrt-v4: invDet not finite → 0).
    sp.dpdu = {0, 0, 0};
    set_uv_differentials(sp, dpdx, dpdy);
    EXPECT_EQ(sp.dudx, 0.0f);
    EXPECT_EQ(sp.dvdy, 0.0f);
}

TEST(Footprint, PerspectiveApproximationUsesTheSmallestDifferential) {
    // pbrt-v4's Approximate_dp_dxy: the smallest direction differential over the film's
    // diagonal (for a pinhole, at the last corner, whose x neighbour lies beyond the film)
    // turned towards p; on a plane facing the camera at distance z its length is z·tan θ·scale,
    // θ the angle between that corner's ray and its differential.
    for (uint64_t spp : {1u, 16u}) {
        const ProjectiveCamera cam(camera_params(spp));
        const Ray c0 = cam.generate_ray(40, 30), c1 = cam.generate_ray(41, 30);
        const float theta = std::acos(std::clamp(dot(c0.d, c1.d), -1.0f, 1.0f));
        const Ray centre = cam.generate_ray(20, 15);
        const float z = 2.5f;
        const Vec3f p = centre.o + centre.d * z;
        Vec3f dpdx, dpdy;
        cam.approximate_dp_dxy(p, -centre.d, dpdx, dpdy);
        EXPECT_NEAR(length(dpdx), z * std::tan(theta) * ray_differential_scale(spp),
                    2e-3f * z * theta)
            << spp;
        EXPECT_NEAR(dot(dpdx, centre.d), 0, 1e-5f);  // in the plane
        // The true differential at the centre is larger (the pixel subtends more there).
        Vec3f tx, ty;
        ASSERT_TRUE(plane_dp_dxy(cam.differentials(centre), p, -centre.d, tx, ty));
        EXPECT_GT(length(tx), length(dpdx));
    }
}

TEST(Footprint, SpecularReflectionOfAFlatMirrorKeepsTheFootprint) {
    // A flat mirror (dndu = dndv = 0) reflects the differential rays as it reflects rays: the
    // reflected offset rays are the mirror images of the incident ones.
    RayDifferentials in;
    const Vec3f wi_in = normalize(Vec3f{0.3f, -1, 0.2f});
    in.rx_o = {0.01f, 1, 0};
    in.rx_d = normalize(Vec3f{0.31f, -1, 0.2f});
    in.ry_o = {0, 1, 0.01f};
    in.ry_d = normalize(Vec3f{0.3f, -1, 0.21f});
    SurfacePoint sp;
    sp.p = Vec3f{0, 1, 0} + wi_in * (1 / -wi_in.y);  // where the main ray meets y = 0
    sp.ng = sp.ns = {0, 1, 0};
    sp.dpdu = {1, 0, 0};
    sp.dpdv = {0, 0, 1};
    Vec3f dpdx, dpdy;
    ASSERT_TRUE(plane_dp_dxy(in, sp.p, sp.ng, dpdx, dpdy));
    set_uv_differentials(sp, dpdx, dpdy);
    const Vec3f wo = -wi_in;
    const Vec3f wr{wi_in.x, -wi_in.y, wi_in.z};
    RayDifferentials out;
    ASSERT_TRUE(specular_differentials(in, sp, wo, wr, false, 1, dpdx, dpdy, out));
    const auto mirror = [](const Vec3f& v) { return Vec3f{v.x, -v.y, v.z}; };
    expect_near(out.rx_o, sp.p + dpdx, 1e-6f, "reflected rx origin");
    expect_near(out.rx_d, mirror(in.rx_d), 1e-5f, "reflected rx direction");
    expect_near(out.ry_d, mirror(in.ry_d), 1e-5f, "reflected ry direction");
}

// --- rendering: a far high-frequency texture --------------------------------------------------

std::filesystem::path checker_image() {
    // 64×64 texels in 4×4 blocks of 0 and 1 (a checkerboard of 16×16 checks), linear EXR.
    const auto path = testing::image_scratch_dir("footprint") / "checks.exr";
    std::vector<float> px(64 * 64 * 3);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 3; ++c) px[size_t(3 * (y * 64 + x) + c)] = float(((x / 4) + (y / 4)) & 1);
    testing::write_test_image(path, 64, 64, 3, testing::PixelType::kFloat, px.data());
    return path;
}

/// Albedo AOV (the texture seen through the first hit's footprint) of a ground plane with the
/// checker repeated 50× per unit, from 1 unit above looking at the horizon; per-pixel means
/// over spp samples of rows [y0, y1).
std::vector<float> far_plane_albedo(bool footprints, int spp, int y0, int y1) {
    const std::string scene =
        "LookAt 0 1 0  0 0.8 10  0 1 0\nCamera \"perspective\" \"float fov\" 40\nWorldBegin\n"
        "Texture \"checks\" \"spectrum\" \"imagemap\" \"string filename\" \"" +
        checker_image().string() +
        "\" \"float uscale\" 50 \"float vscale\" 50\n"
        "Material \"diffuse\" \"texture reflectance\" \"checks\"\n"
        "Shape \"trianglemesh\" \"point3 P\" [-200 0 -1 200 0 -1 200 0 400 -200 0 400] "
        "\"integer indices\" [0 1 2 0 2 3] \"point2 uv\" [0 0 8 0 8 8 0 8]\n";
    SceneDesc desc = parse_scene_string(scene, "far.pbrt", {[](const std::string&) {}});
    BuildOptions o;
    o.warnings = [](const std::string&) {};
    BuiltScene b = build_scene(desc, o);
    EXPECT_TRUE(b.settings.camera.texture_footprints);
    b.settings.camera.texture_footprints = footprints;
    finish_scene(b, 32, 32, uint64_t(spp));
    IntegratorOptions io;
    io.name = "albedo";
    const auto integrator = make_integrator(io);
    const RenderSource src(*b.scene, *integrator, 1);
    std::vector<float> means;
    for (int y = y0; y < y1; ++y)
        for (int x = 0; x < 32; ++x) {
            double sum = 0;
            for (int s = 0; s < spp; ++s) {
                FilmSample fs;
                src.evaluate(x, y, uint64_t(s), fs);
                sum += fs.aov.y;
            }
            means.push_back(float(sum / spp));
        }
    return means;
}

TEST(Footprint, FarHighFrequencyTextureRendersToItsMeanGrey) {
    // Rows just below the horizon (it crosses row 14, 1.15° above the image centre): each
    // pixel spans 10 to 100 checks.
    const int y0 = 16, y1 = 20, spp = 4;
    float worst = 0, worst_off = 0;
    double mean = 0, mean_off = 0;
    const std::vector<float> on = far_plane_albedo(true, spp, y0, y1);
    const std::vector<float> off = far_plane_albedo(false, spp, y0, y1);
    for (size_t i = 0; i < on.size(); ++i) {
        worst = std::max(worst, std::abs(on[i] - 0.5f));
        worst_off = std::max(worst_off, std::abs(off[i] - 0.5f));
        mean += on[i] / double(on.size());
        mean_off += off[i] / double(off.size());
    }
    // With the footprint every pixel is the checks' mean, ½ (the sRGB→spectrum round trip of
    // grey costs < 1 %); without it 4 point samples of 0/1 texels alias to 0, ¼, … 1.
    EXPECT_LT(worst, 0.03f);
    EXPECT_NEAR(mean, 0.5, 0.01);
    EXPECT_GT(worst_off, 0.2f);
    EXPECT_NEAR(mean_off, 0.5, 0.1);  // the same mean, with aliasing noise
}

}  // namespace
}  // namespace tessera
