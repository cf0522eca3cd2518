// Quadrics and partial spheres: hits at known t, clipping (zmin/zmax/phimax/inner radius), rays
// from inside, normals and orientation, uv, areas against formulas or independent quadrature,
// uniform area sampling, solid-angle pdfs, transformed instances, the shape factory, and ∂p/∂u
// (pbrt's, u = φ/φmax) of every quadric and of triangle meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <random>

#include "geometry/quadrics.h"
#include "geometry/sphere.h"
#include "geometry/triangle_mesh.h"
#include "scene/shape_factory.h"

using namespace tessera;

namespace {

using Make = std::function<std::unique_ptr<QuadricShape>(const Transform&)>;
/// Distance of an object-space point from the clipped surface (0 on it).
using Residual = std::function<double(const Vec3d&)>;
using Region = std::function<bool(const Vec3d&)>;

double rho_of(const Vec3d& p) { return std::sqrt(p.x * p.x + p.y * p.y); }
double phi_of(const Vec3d& p) {
    const double a = std::atan2(p.y, p.x);
    return a < 0 ? a + 2 * M_PI : a;
}
/// How far v lies outside [lo, hi].
double outside(double v, double lo, double hi) { return std::max(0.0, std::max(lo - v, v - hi)); }
double rad(double deg) { return deg * M_PI / 180; }

/// Simpson's rule with n (even) intervals.
double simpson(const std::function<double(double)>& f, double a, double b, int n = 2000) {
    const double h = (b - a) / n;
    double s = f(a) + f(b);
    for (int i = 1; i < n; ++i) s += f(a + i * h) * (i % 2 ? 4 : 2);
    return s * h / 3;
}

struct Hit {
    bool hit = false;
    float t = 0;
    SurfacePoint sp;
};

Hit cast(const AnalyticShape& s, const Vec3f& o, const Vec3f& d, float tmin = 0,
         float tmax = kInfinity) {
    Hit h;
    h.hit = s.intersect(o, d, tmin, tmax, h.t);
    if (h.hit) h.sp = s.surface_at(o, d, h.t);
    return h;
}

void expect_vec_near(const Vec3f& a, const Vec3f& b, float tol) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

/// 1e5 area samples: all on the surface (object-space residual), unit normals, pdf equal to
/// pdf_area, E[1/pdf] = area within 1%, and E[1_region/pdf] = region_area within 4σ (this one
/// fails for a non-uniform sampler even when the transform is a similarity).
void check_area_sampling(const QuadricShape& s, const Transform& to_world, double area,
                         const Residual& residual, const Region& region, double region_area) {
    const Transform to_object = to_world.inverse();
    std::mt19937 rng(1234);
    std::uniform_real_distribution<float> u(0, 1);
    const int n = 100000;
    double sum = 0, sum_region = 0, sum_region2 = 0, worst = 0;
    for (int i = 0; i < n; ++i) {
        const ShapeSample ss = s.sample_area(u(rng), u(rng));
        ASSERT_GT(ss.pdf, 0);
        const Vec3d po = to_object.point(Vec3d(ss.sp.p));
        worst = std::max(worst, residual(po));
        EXPECT_NEAR(length(ss.sp.ng), 1.0f, 1e-5f);
        if (i % 97 == 0) {
            EXPECT_NEAR(s.pdf_area(ss.sp), ss.pdf, 1e-4 * ss.pdf);
        }
        sum += 1 / ss.pdf;
        if (region(po)) {
            sum_region += 1 / ss.pdf;
            sum_region2 += 1 / (double(ss.pdf) * ss.pdf);
        }
    }
    EXPECT_LT(worst, 1e-4);
    EXPECT_NEAR(sum / n, area, 0.01 * area);
    const double mean = sum_region / n;
    const double sigma = std::sqrt((sum_region2 / n - mean * mean) / n);
    EXPECT_NEAR(mean, region_area, 4 * sigma + 1e-9) << "region estimate";
}

/// sample_solid_angle's pdf equals pdf_solid_angle at the sampled point, from several points.
void check_solid_angle_pdf(const QuadricShape& s, const std::vector<Vec3f>& refs) {
    std::mt19937 rng(99);
    std::uniform_real_distribution<float> u(0, 1);
    for (const Vec3f& ref : refs) {
        int ok = 0;
        for (int i = 0; i < 500; ++i) {
            ShapeSample ss;
            if (!s.sample_solid_angle(ref, u(rng), u(rng), ss)) continue;
            ++ok;
            const float pdf = s.pdf_solid_angle(ref, ss.sp);
            EXPECT_NEAR(ss.pdf, pdf, 1e-3f * pdf);
        }
        EXPECT_GT(ok, 400);
    }
}

const Transform& instance_transform() {
    static const Transform t = Transform::translate({1, -2, 3}) *
                               Transform::rotate(37, normalize(Vec3d{1, 2, 3})) *
                               Transform::scale({1.5, 1.5, 1.5});
    return t;
}

/// The object-space ray (o, d), whose hit is t with outward normal n and uv, seen through a
/// translate·rotate·uniform-scale instance: same t and uv, normal and point transformed, area ·
/// 1.5², hit inside the bounds, and area sampling still uniform on the transformed surface.
void check_transformed(const Make& make, const Vec3f& o, const Vec3f& d, float t, const Vec3f& n,
                       Vec2f uv, const Residual& residual, const Region& region, double fraction) {
    const Transform& m = instance_transform();
    const auto object = make(Transform());
    const auto world = make(m);
    EXPECT_TRUE(world->is_similarity());
    EXPECT_NEAR(world->area(), 2.25 * object->area(), 1e-5 * world->area());
    const Hit h = cast(*world, m.point(o), m.vector(d));
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, t, 1e-4f);
    expect_vec_near(h.sp.p, m.point(o + d * t), 1e-4f);
    expect_vec_near(h.sp.ng, Vec3f(normalize(m.normal(Vec3d(n)))), 1e-5f);
    EXPECT_NEAR(h.sp.uv.x, uv.x, 1e-5f);
    EXPECT_NEAR(h.sp.uv.y, uv.y, 1e-5f);
    Vec3f lo, hi;
    world->bounds(lo, hi);
    for (int k = 0; k < 3; ++k) {
        EXPECT_GE(h.sp.p[k], lo[k]);
        EXPECT_LE(h.sp.p[k], hi[k]);
    }
    check_area_sampling(*world, m, world->area(), residual, region, fraction * world->area());
}

std::unique_ptr<QuadricShape> sphere(float r, float zmin, float zmax, float phimax,
                                     bool flip = false, const Transform& m = Transform()) {
    return std::make_unique<SphereShape>(m, r, zmin, zmax, phimax, flip);
}

}  // namespace

// --- Partial sphere -----------------------------------------------------------------------

TEST(PartialSphere, ZmaxClipsNearHitSoTheFarHitIsUsed) {
    const auto s = sphere(1, -1, 0.5f, 360);
    const Hit h = cast(*s, {0, 0, 5}, {0, 0, -1});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 6.0f, 1e-5f);
    expect_vec_near(h.sp.ng, {0, 0, -1}, 1e-6f);  // outward, seen from inside
}

TEST(PartialSphere, ZminClipsNearHit) {
    const auto s = sphere(1, -0.5f, 1, 360);
    const Hit h = cast(*s, {0, 0, -5}, {0, 0, 1});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 6.0f, 1e-5f);
}

TEST(PartialSphere, PhimaxClipsNearHit) {
    const auto s = sphere(1, -1, 1, 180);
    const Hit h = cast(*s, {0, -5, 0}, {0, 1, 0});  // near hit at φ = 270°
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 6.0f, 1e-5f);
    EXPECT_FALSE(cast(*s, {-5, -0.5f, 0}, {1, 0, 0}).hit);  // both hits in φ ∈ (180°, 360°)
}

TEST(PartialSphere, OriginInsideSeesOnlyTheKeptPart) {
    const auto s = sphere(1, -1, 0.5f, 360);
    EXPECT_FALSE(cast(*s, {0, 0, 0}, {0, 0, 1}).hit);
    const Hit h = cast(*s, {0, 0, 0}, {0, 0, -1});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 1.0f, 1e-6f);
}

TEST(PartialSphere, UvAtKnownPoints) {
    const auto s = sphere(1, -0.5f, 0.5f, 180);
    Hit h = cast(*s, {0, 5, 0}, {0, -1, 0});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.sp.uv.x, 0.5f, 1e-6f);  // φ = 90° of 180°
    EXPECT_NEAR(h.sp.uv.y, 0.5f, 1e-6f);  // θ = 90° between θ(zmin) = 120° and θ(zmax) = 60°
    h = cast(*s, {0, 5, 0.25f}, {0, -1, 0});
    ASSERT_TRUE(h.hit);
    const double theta = std::acos(0.25);
    EXPECT_NEAR(h.sp.uv.y, (theta - 2 * M_PI / 3) / (M_PI / 3 - 2 * M_PI / 3), 1e-5);
}

TEST(PartialSphere, FullSphereUvMatchesPbrt) {
    const SphereShape s(Transform(), 2.0f, false);
    const Hit h = cast(s, {5, 0, 0}, {-1, 0, 0});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.sp.uv.x, 0.0f, 1e-6f);
    EXPECT_NEAR(h.sp.uv.y, 0.5f, 1e-6f);  // v = 1 − θ/π
    EXPECT_TRUE(s.is_full());
}

TEST(PartialSphere, ReverseOrientationFlipsNormal) {
    const auto s = sphere(1, -0.5f, 0.5f, 270, true);
    const Hit h = cast(*s, {-5, 0, 0}, {1, 0, 0});
    ASSERT_TRUE(h.hit);
    expect_vec_near(h.sp.ng, {1, 0, 0}, 1e-6f);
}

TEST(PartialSphere, AreaMatchesFormula) {
    EXPECT_NEAR(sphere(2, -0.5f, 1.5f, 90)->area(), 2 * M_PI * 2 * 2.0 / 4, 1e-5);
    EXPECT_NEAR(sphere(1, -3, 3, 360)->area(), 4 * M_PI, 1e-5);  // z range clamped to ±r
}

TEST(PartialSphere, AreaSamplingIsUniformOnTheClippedSurface) {
    const auto s = sphere(1.5f, -0.5f, 1.0f, 250);
    const double area = rad(250) * 1.5 * 1.5;
    check_area_sampling(
        *s, Transform(), area,
        [](const Vec3d& p) {
            return std::max({std::abs(length(p) - 1.5), outside(p.z, -0.5, 1.0),
                             outside(phi_of(p), 0, rad(250))});
        },
        [](const Vec3d& p) { return p.z < 0.2 && phi_of(p) < rad(100); }, rad(100) * 1.5 * 0.7);
}

TEST(PartialSphere, SolidAnglePdfConsistent) {
    const auto s = sphere(1, -0.3f, 0.8f, 200);
    check_solid_angle_pdf(*s, {{0, 0, 0}, {3, 1, 2}, {0.2f, -4, 0}});
}

TEST(PartialSphere, TransformedInstance) {
    check_transformed([](const Transform& m) { return sphere(1, -0.5f, 0.5f, 180, false, m); },
                      {0, 5, 0}, {0, -1, 0}, 4, {0, 1, 0}, {0.5f, 0.5f},
                      [](const Vec3d& p) {
                          return std::max({std::abs(length(p) - 1), outside(p.z, -0.5, 0.5),
                                           outside(phi_of(p), 0, M_PI)});
                      },
                      [](const Vec3d& p) { return p.z > 0.25; }, 0.25);
}

TEST(PartialSphere, EllipsoidAreaAndSamplingDensity) {
    // Prolate spheroid a = 1, c = 2: A = 2πa²(1 + c/(a e) asin e), e² = 1 − a²/c².
    const Transform m = Transform::scale({1, 1, 2});
    const SphereShape s(m, 1.0f, false);
    EXPECT_FALSE(s.is_similarity());
    const double e = std::sqrt(0.75);
    const double exact = 2 * M_PI * (1 + 2 / e * std::asin(e));
    EXPECT_NEAR(s.area(), exact, 1e-3 * exact);
    check_area_sampling(
        s, m, exact, [](const Vec3d& p) { return std::abs(length(p) - 1); },
        [](const Vec3d& p) { return p.z < 0; }, exact / 2);
    check_solid_angle_pdf(s, {{0, 0, 0}, {3, 1, 2}});
}

// --- Disk ---------------------------------------------------------------------------------

TEST(Disk, HitAtHeightWithNormalUp) {
    const DiskShape d(Transform(), 1, 2, 0.5f, 360, false);
    const Hit h = cast(d, {1, 0, 5}, {0, 0, -1});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 4.0f, 1e-6f);
    expect_vec_near(h.sp.ng, {0, 0, 1}, 1e-7f);
    EXPECT_NEAR(h.sp.uv.x, 0.0f, 1e-7f);
    EXPECT_NEAR(h.sp.uv.y, 2.0f / 3, 1e-6f);  // (r − ρ)/(r − ri)
    // From below (origin "behind" the disk): same outward normal.
    const Hit b = cast(d, {1, 0, -1}, {0, 0, 2});
    ASSERT_TRUE(b.hit);
    EXPECT_NEAR(b.t, 1.0f, 1e-6f);
    expect_vec_near(b.sp.ng, {0, 0, 1}, 1e-7f);
}

TEST(Disk, MissesInsideInnerRadiusAndOutsideRadius) {
    const DiskShape d(Transform(), 1, 2, 0.5f, 360, false);
    EXPECT_FALSE(cast(d, {0.25f, 0, 5}, {0, 0, -1}).hit);
    EXPECT_FALSE(cast(d, {2.1f, 0, 5}, {0, 0, -1}).hit);
    EXPECT_FALSE(cast(d, {1, 0, 5}, {1, 0, 0}).hit);            // parallel to the plane
    EXPECT_FALSE(cast(d, {1, 0, 5}, {0, 0, 1}).hit);            // plane behind the ray
    EXPECT_FALSE(cast(d, {1, 0, 5}, {0, 0, -1}, 0, 3.9f).hit);  // beyond tmax
}

TEST(Disk, PhimaxClipsAndUv) {
    const DiskShape d(Transform(), 0, 2, 0, 90, false);
    EXPECT_FALSE(cast(d, {-1, 0, 1}, {0, 0, -1}).hit);
    EXPECT_FALSE(cast(d, {1, -0.1f, 1}, {0, 0, -1}).hit);
    const Hit h = cast(d, {1, 1, 1}, {0, 0, -1});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.sp.uv.x, 0.5f, 1e-6f);
    EXPECT_NEAR(h.sp.uv.y, (2 - std::sqrt(2.0)) / 2, 1e-6);
}

TEST(Disk, ReverseOrientationFlipsNormal) {
    const DiskShape d(Transform(), 0, 1, 0, 360, true);
    const Hit h = cast(d, {0.3f, 0.2f, 1}, {0, 0, -1});
    ASSERT_TRUE(h.hit);
    expect_vec_near(h.sp.ng, {0, 0, -1}, 1e-7f);
}

TEST(Disk, AreaMatchesFormula) {
    EXPECT_NEAR(DiskShape(Transform(), 3, 2, 0.5f, 360, false).area(), M_PI * (4 - 0.25), 1e-5);
    EXPECT_NEAR(DiskShape(Transform(), 0, 1, 0, 45, false).area(), M_PI / 8, 1e-6);
    // Anisotropic scale: an ellipse of semi-axes 2r, 3r (constant Jacobian, so exact).
    EXPECT_NEAR(DiskShape(Transform::scale({2, 3, 1}), 0, 1, 0, 360, false).area(), 6 * M_PI, 1e-5);
}

TEST(Disk, AreaSamplingIsUniformOnTheAnnulus) {
    const DiskShape d(Transform(), 0.5f, 2, 0.5f, 300, false);
    const double area = 0.5 * rad(300) * (4 - 0.25);
    check_area_sampling(
        d, Transform(), area,
        [](const Vec3d& p) {
            return std::max(
                {std::abs(p.z - 0.5), outside(rho_of(p), 0.5, 2), outside(phi_of(p), 0, rad(300))});
        },
        [](const Vec3d& p) { return rho_of(p) < 1; }, 0.5 * rad(300) * (1 - 0.25));
}

TEST(Disk, SolidAngleSamplingEstimatesSubtendedAngle) {
    // From (0, 0, h) on the axis a disk of radius R subtends 2π(1 − h/√(h² + R²)).
    const DiskShape d(Transform(), 0, 2, 0, 360, false);
    const Vec3f ref{0, 0, 1};
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0, 1);
    double sum = 0;
    const int n = 100000;
    for (int i = 0; i < n; ++i) {
        ShapeSample ss;
        if (d.sample_solid_angle(ref, u(rng), u(rng), ss)) sum += 1 / ss.pdf;
    }
    const double expected = 2 * M_PI * (1 - 1 / std::sqrt(5.0));
    EXPECT_NEAR(sum / n, expected, 0.01 * expected);
    check_solid_angle_pdf(d, {{0, 0, 1}, {3, -1, -2}});
}

TEST(Disk, TransformedInstance) {
    check_transformed(
        [](const Transform& m) { return std::make_unique<DiskShape>(m, 1, 2, 0.5f, 360, false); },
        {1, 1, 5}, {0, 0, -1}, 4, {0, 0, 1}, {0.125f, float((2 - std::sqrt(2.0)) / 1.5)},
        [](const Vec3d& p) { return std::max(std::abs(p.z - 1), outside(rho_of(p), 0.5, 2)); },
        [](const Vec3d& p) { return p.x > 0; }, 0.5);
}

// --- Cylinder -----------------------------------------------------------------------------

TEST(Cylinder, HitFromOutside) {
    const CylinderShape c(Transform(), 1, -1, 1, 360, false);
    const Hit h = cast(c, {-5, 0, 0}, {1, 0, 0});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 4.0f, 1e-6f);
    expect_vec_near(h.sp.ng, {-1, 0, 0}, 1e-6f);
    EXPECT_NEAR(h.sp.uv.x, 0.5f, 1e-6f);
    EXPECT_NEAR(h.sp.uv.y, 0.5f, 1e-6f);
}

TEST(Cylinder, OriginInsideHitsWallWithOutwardNormal) {
    const CylinderShape c(Transform(), 1, -1, 1, 360, false);
    const Hit h = cast(c, {0, 0, 0}, {1, 0, 0});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 1.0f, 1e-6f);
    expect_vec_near(h.sp.ng, {1, 0, 0}, 1e-6f);
}

TEST(Cylinder, NearHitAboveZmaxSoTheFarWallIsSeen) {
    const CylinderShape c(Transform(), 1, -1, 1, 360, false);
    const Hit h = cast(c, {-2, 0, 2}, {1, 0, -0.5f});  // x = −1 at z = 1.5, x = 1 at z = 0.5
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 3.0f, 1e-5f);
    EXPECT_NEAR(h.sp.uv.y, 0.75f, 1e-5f);
}

TEST(Cylinder, MissesOutsideZRangeAndAlongTheAxis) {
    const CylinderShape c(Transform(), 1, -1, 1, 360, false);
    EXPECT_FALSE(cast(c, {-5, 0, 1.5f}, {1, 0, 0}).hit);
    EXPECT_FALSE(cast(c, {0.5f, 0, -5}, {0, 0, 1}).hit);  // no caps
    EXPECT_FALSE(cast(c, {-5, 1.01f, 0}, {1, 0, 0}).hit);
}

TEST(Cylinder, PhimaxClipsNearHit) {
    const CylinderShape c(Transform(), 1, -1, 1, 180, false);
    const Hit h = cast(c, {0, -5, 0}, {0, 1, 0});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 6.0f, 1e-5f);
    EXPECT_NEAR(h.sp.uv.x, 0.5f, 1e-6f);  // φ = 90° of 180°
}

TEST(Cylinder, SwappedZRangeAndReverse) {
    const CylinderShape c(Transform(), 2, 3, 1, 360, true);
    EXPECT_NEAR(c.area(), 2 * M_PI * 2 * 2, 1e-5);
    const Hit h = cast(c, {-5, 0, 2}, {1, 0, 0});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 3.0f, 1e-6f);
    expect_vec_near(h.sp.ng, {1, 0, 0}, 1e-6f);  // reversed: towards the axis
    EXPECT_NEAR(h.sp.uv.y, 0.5f, 1e-6f);
}

TEST(Cylinder, FarAwayRayStaysAccurate) {
    // A ray from 10⁴ radii away: the hit point is found to the float resolution of t.
    const CylinderShape c(Transform(), 1, -1, 1, 360, false);
    const Hit h = cast(c, {-1e4f, 0.5f, 0.3f}, {1, 0, 0});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 1e4f - std::sqrt(0.75f), 1e-3f);
    // t's float spacing at 10⁴ (~1e-3) bounds the position error; the point is then
    // reprojected exactly onto the surface.
    EXPECT_NEAR(h.sp.p.x, -std::sqrt(0.75f), 1e-3f);
    EXPECT_NEAR(h.sp.p.y, 0.5f, 1e-3f);
    EXPECT_NEAR(std::sqrt(sqr(h.sp.p.x) + sqr(h.sp.p.y)), 1.0f, 1e-6f);
}

TEST(Cylinder, AreaSamplingIsUniform) {
    const CylinderShape c(Transform(), 0.7f, -0.5f, 2, 120, false);
    check_area_sampling(
        c, Transform(), 2.5 * 0.7 * rad(120),
        [](const Vec3d& p) {
            return std::max({std::abs(rho_of(p) - 0.7), outside(p.z, -0.5, 2),
                             outside(phi_of(p), 0, rad(120))});
        },
        [](const Vec3d& p) { return p.z < 0.5 && phi_of(p) < rad(30); }, 0.7 * rad(30));
}

TEST(Cylinder, SolidAnglePdfConsistent) {
    const CylinderShape c(Transform(), 1, -1, 1, 270, false);
    check_solid_angle_pdf(c, {{0, 0, 0}, {4, 1, 0.5f}, {0, 0, 3}});
}

TEST(Cylinder, TransformedInstance) {
    check_transformed(
        [](const Transform& m) { return std::make_unique<CylinderShape>(m, 1, -1, 1, 360, false); },
        {-5, 0, 0}, {1, 0, 0}, 4, {-1, 0, 0}, {0.5f, 0.5f},
        [](const Vec3d& p) { return std::max(std::abs(rho_of(p) - 1), outside(p.z, -1, 1)); },
        [](const Vec3d& p) { return p.z > 0.5; }, 0.25);
}

// --- Cone ---------------------------------------------------------------------------------

TEST(Cone, HitWithOutwardNormalAndUv) {
    const ConeShape c(Transform(), 1, 2, 360, false);
    const Hit h = cast(c, {-5, 0, 1}, {1, 0, 0});  // radius at z = 1 is 0.5
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 4.5f, 1e-5f);
    expect_vec_near(h.sp.ng, Vec3f{-2, 0, 1} * float(1 / std::sqrt(5.0)), 1e-5f);
    EXPECT_NEAR(h.sp.uv.x, 0.5f, 1e-6f);
    EXPECT_NEAR(h.sp.uv.y, 0.5f, 1e-6f);
}

TEST(Cone, OriginInside) {
    const ConeShape c(Transform(), 1, 2, 360, false);
    const Hit h = cast(c, {0, 0, 0.5f}, {1, 0, 0});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 0.75f, 1e-6f);
    expect_vec_near(h.sp.ng, Vec3f{2, 0, 1} * float(1 / std::sqrt(5.0)), 1e-5f);
}

TEST(Cone, UpperNappeAndPhimaxAreClipped) {
    const ConeShape c(Transform(), 1, 2, 360, false);
    EXPECT_FALSE(cast(c, {-5, 0, 2.5f}, {1, 0, 0}).hit);   // the mirror cone above the apex
    EXPECT_FALSE(cast(c, {-5, 0, -0.5f}, {1, 0, 0}).hit);  // the lower nappe continued below 0
    const ConeShape half(Transform(), 1, 2, 180, false);
    const Hit h = cast(half, {0, -5, 1}, {0, 1, 0});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 5.5f, 1e-5f);
}

TEST(Cone, AreaMatchesFormula) {
    EXPECT_NEAR(ConeShape(Transform(), 1, 2, 360, false).area(), M_PI * std::sqrt(5.0), 1e-5);
    EXPECT_NEAR(ConeShape(Transform(), 3, 4, 90, false).area(), M_PI * 3 * 5 / 4, 1e-5);
}

TEST(Cone, AreaSamplingIsUniform) {
    const ConeShape c(Transform(), 1, 2, 300, false);
    const double area = 0.5 * rad(300) * std::sqrt(5.0);
    check_area_sampling(
        c, Transform(), area,
        [](const Vec3d& p) {
            return std::max({std::abs(rho_of(p) - (1 - p.z / 2)), outside(p.z, 0, 2),
                             outside(phi_of(p), 0, rad(300))});
        },
        [](const Vec3d& p) { return p.z > 1; }, area / 4);  // the top half-height cone: ¼
}

TEST(Cone, SolidAnglePdfConsistent) {
    const ConeShape c(Transform(), 1, 2, 360, false);
    check_solid_angle_pdf(c, {{0, 0, 0.5f}, {3, 0, 1}, {0, 0, 4}});
}

TEST(Cone, TransformedInstance) {
    check_transformed(
        [](const Transform& m) { return std::make_unique<ConeShape>(m, 1, 2, 360, false); },
        {-5, 0, 1}, {1, 0, 0}, 4.5f, {-2, 0, 1}, {0.5f, 0.5f},
        [](const Vec3d& p) { return std::abs(rho_of(p) - (1 - p.z / 2)) + outside(p.z, 0, 2); },
        [](const Vec3d& p) { return p.y > 0; }, 0.5);
}

// --- Paraboloid ---------------------------------------------------------------------------

TEST(Paraboloid, HitWithOutwardNormalAndUv) {
    const ParaboloidShape p(Transform(), 1, 0, 1, 360, false);  // z = ρ²
    const Hit h = cast(p, {-5, 0, 0.25f}, {1, 0, 0});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 4.5f, 1e-5f);
    expect_vec_near(h.sp.ng, Vec3f{-1, 0, -1} * float(1 / std::sqrt(2.0)), 1e-5f);
    EXPECT_NEAR(h.sp.uv.x, 0.5f, 1e-6f);
    EXPECT_NEAR(h.sp.uv.y, 0.25f, 1e-6f);
}

TEST(Paraboloid, OriginInsideTheBowl) {
    const ParaboloidShape p(Transform(), 1, 0, 1, 360, false);
    const Hit h = cast(p, {0, 0, 0.5f}, {1, 0, 0});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, std::sqrt(0.5f), 1e-6f);
    expect_vec_near(h.sp.ng, Vec3f{std::sqrt(2.0f), 0, -1} * float(1 / std::sqrt(3.0)), 1e-5f);
}

TEST(Paraboloid, AxisRayHitsVertexUnlessZminClipsIt) {
    const Hit h = cast(ParaboloidShape(Transform(), 1, 0, 1, 360, false), {0, 0, 5}, {0, 0, -1});
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.t, 5.0f, 1e-6f);
    EXPECT_FALSE(
        cast(ParaboloidShape(Transform(), 1, 0.25f, 1, 360, false), {0, 0, 5}, {0, 0, -1}).hit);
    EXPECT_FALSE(
        cast(ParaboloidShape(Transform(), 1, 0, 1, 360, false), {-5, 0, 1.5f}, {1, 0, 0}).hit);
}

TEST(Paraboloid, AreaMatchesFormulaAndQuadrature) {
    // z = ρ², 0 ≤ z ≤ 1: the textbook π(5√5 − 1)/6.
    EXPECT_NEAR(ParaboloidShape(Transform(), 1, 0, 1, 360, false).area(),
                M_PI * (5 * std::sqrt(5.0) - 1) / 6, 1e-5);
    // radius 2, z from 0.5 to 3 (k = 3/4), half turn: φmax ∫ ρ √(1 + (2kρ)²) dρ.
    const double k = 0.75;
    const double quad = M_PI * simpson([&](double r) { return r * std::sqrt(1 + sqr(2 * k * r)); },
                                       std::sqrt(0.5 / k), 2);
    EXPECT_NEAR(ParaboloidShape(Transform(), 2, 3, 0.5f, 180, false).area(), quad, 1e-5 * quad);
}

TEST(Paraboloid, AreaSamplingIsUniform) {
    const ParaboloidShape p(Transform(), 2, 0.5f, 3, 360, false);
    const double k = 0.75;
    auto ring = [&](double r0, double r1) {
        return 2 * M_PI *
               simpson([&](double r) { return r * std::sqrt(1 + sqr(2 * k * r)); }, r0, r1);
    };
    const double r_lo = std::sqrt(0.5 / k), r_mid = std::sqrt(1.5 / k);
    check_area_sampling(
        p, Transform(), ring(r_lo, 2),
        [&](const Vec3d& q) { return std::abs(q.z - k * sqr(rho_of(q))) + outside(q.z, 0.5, 3); },
        [](const Vec3d& q) { return q.z < 1.5; }, ring(r_lo, r_mid));
}

TEST(Paraboloid, SolidAnglePdfConsistent) {
    const ParaboloidShape p(Transform(), 1, 0, 1, 200, false);
    check_solid_angle_pdf(p, {{0, 0, 0.5f}, {2, 2, -1}});
}

TEST(Paraboloid, TransformedInstance) {
    check_transformed(
        [](const Transform& m) {
            return std::make_unique<ParaboloidShape>(m, 1, 0, 1, 360, false);
        },
        {-5, 0, 0.25f}, {1, 0, 0}, 4.5f, {-1, 0, -1}, {0.5f, 0.25f},
        [](const Vec3d& q) { return std::abs(q.z - sqr(rho_of(q))) + outside(q.z, 0, 1); },
        [](const Vec3d& q) { return q.x < 0; }, 0.5);
}

// --- Hyperboloid --------------------------------------------------------------------------

// p1 = (1, 0, −1), p2 = (0, 1, 1) sweeps 2ρ² − z² = 1: waist ρ = √½ at z = 0, ρ = 1 at z = ±1.
const Vec3f kP1{1, 0, -1}, kP2{0, 1, 1};

TEST(Hyperboloid, HitAtTheWaist) {
    const HyperboloidShape h(Transform(), kP1, kP2, 360, false);
    const Hit r = cast(h, {-5, 0, 0}, {1, 0, 0});
    ASSERT_TRUE(r.hit);
    EXPECT_NEAR(r.t, 5 - std::sqrt(0.5f), 1e-5f);
    expect_vec_near(r.sp.ng, {-1, 0, 0}, 1e-5f);
    // The segment's point at z = 0 is (½, ½): φ from it to (−√½, 0) is 135°.
    EXPECT_NEAR(r.sp.uv.x, 135.0f / 360, 1e-5f);
    EXPECT_NEAR(r.sp.uv.y, 0.5f, 1e-6f);
}

TEST(Hyperboloid, HitAwayFromTheWaist) {
    const HyperboloidShape h(Transform(), kP1, kP2, 360, false);
    const Hit r = cast(h, {0, -5, 0.5f}, {0, 1, 0});  // ρ² = (1 + z²)/2 = 0.625
    ASSERT_TRUE(r.hit);
    EXPECT_NEAR(r.t, 5 - std::sqrt(0.625f), 1e-5f);
    // ∇(2ρ² − z²) ∝ (0, 4y, −2z) at y = −√0.625.
    const Vec3f g{0, -4 * std::sqrt(0.625f), -1};
    expect_vec_near(r.sp.ng, g * (1 / length(g)), 1e-5f);
    EXPECT_NEAR(r.sp.uv.y, 0.75f, 1e-6f);
}

TEST(Hyperboloid, OriginInsideAndBeyondZRange) {
    const HyperboloidShape h(Transform(), kP1, kP2, 360, false);
    const Hit r = cast(h, {0, 0, 0}, {1, 0, 0});
    ASSERT_TRUE(r.hit);
    EXPECT_NEAR(r.t, std::sqrt(0.5f), 1e-6f);
    expect_vec_near(r.sp.ng, {1, 0, 0}, 1e-5f);
    EXPECT_FALSE(cast(h, {-5, 0, 1.2f}, {1, 0, 0}).hit);
    EXPECT_FALSE(cast(h, {0, 0, -5}, {0, 0, 1}).hit);  // along the axis, through the hole
}

TEST(Hyperboloid, SwappedEndpointsTurnTheNormalInwardAsPbrt) {
    const HyperboloidShape h(Transform(), kP2, kP1, 360, false);
    const Hit r = cast(h, {-5, 0, 0}, {1, 0, 0});
    ASSERT_TRUE(r.hit);
    EXPECT_NEAR(r.t, 5 - std::sqrt(0.5f), 1e-5f);
    expect_vec_near(r.sp.ng, {1, 0, 0}, 1e-5f);
}

TEST(Hyperboloid, PhimaxClips) {
    // φ is measured from the segment's point at the hit height (pbrt-v3's inverse mapping).
    const HyperboloidShape h(Transform(), kP1, kP2, 90, false);
    EXPECT_FALSE(cast(h, {-5, 0, 0}, {1, 0, 0}).hit);  // 135° and 315°
    const Hit r = cast(h, {0, -5, 0}, {0, 1, 0});      // (0, −√½): 225°; (0, √½): 45°
    ASSERT_TRUE(r.hit);
    EXPECT_NEAR(r.t, 5 + std::sqrt(0.5f), 1e-5f);
    EXPECT_NEAR(r.sp.uv.x, 0.5f, 1e-5f);
}

TEST(Hyperboloid, AreaMatchesQuadrature) {
    // 2π ∫ ρ √(1 + ρ'²) dz with ρ² = (1 + z²)/2: the integrand is √(½ + ¾z²).
    const double quad =
        2 * M_PI * simpson([](double z) { return std::sqrt(0.5 + 0.75 * z * z); }, -1, 1);
    EXPECT_NEAR(HyperboloidShape(Transform(), kP1, kP2, 360, false).area(), quad, 1e-6 * quad);
    // Degenerate sweeps: a cylinder and pbrt's default (a cone of radius √2, slant √3).
    EXPECT_NEAR(HyperboloidShape(Transform(), {1, 0, 0}, {1, 0, 2}, 360, false).area(), 4 * M_PI,
                1e-5);
    EXPECT_NEAR(HyperboloidShape(Transform(), {0, 0, 0}, {1, 1, 1}, 360, false).area(),
                M_PI * std::sqrt(6.0), 1e-5);
}

TEST(Hyperboloid, AreaSamplingIsUniform) {
    // Asymmetric segment (waist off z = 0): exercises the numerically inverted CDF.
    const Vec3f p1{2, 0, -1}, p2{0, 0.5f, 2};
    const HyperboloidShape h(Transform(), p1, p2, 360, false);
    auto rho2 = [&](double z) {
        const double s = (z - p1.z) / (p2.z - p1.z);
        return sqr(p1.x + s * (p2.x - p1.x)) + sqr(p1.y + s * (p2.y - p1.y));
    };
    auto band = [&](double z0, double z1) {  // 2π ∫ √(ρ² + (ρ²)'²/4) dz
        return 2 * M_PI *
               simpson(
                   [&](double z) {
                       const double s = (z - p1.z) / (p2.z - p1.z);
                       const double d = 2 *
                                        ((p1.x + s * (p2.x - p1.x)) * (p2.x - p1.x) +
                                         (p1.y + s * (p2.y - p1.y)) * (p2.y - p1.y)) /
                                        (p2.z - p1.z);  // d(ρ²)/dz
                       return std::sqrt(rho2(z) + d * d / 4);
                   },
                   z0, z1);
    };
    EXPECT_NEAR(h.area(), band(-1, 2), 1e-6 * h.area());
    check_area_sampling(
        h, Transform(), band(-1, 2),
        [&](const Vec3d& p) {
            return std::abs(rho_of(p) - std::sqrt(rho2(p.z))) + outside(p.z, -1, 2);
        },
        [](const Vec3d& p) { return p.z < 0.5; }, band(-1, 0.5));
}

TEST(Hyperboloid, FarAwayGrazingRayStaysAccurate) {
    const HyperboloidShape h(Transform(), kP1, kP2, 360, false);
    // Tangent-ish line close to the waist circle, from far away: y = 0.7 < √½ ≈ 0.70711.
    const Hit r = cast(h, {-1e4f, 0.7f, 0}, {1, 0, 0});
    ASSERT_TRUE(r.hit);
    const float x = -std::sqrt(0.5f - 0.49f);
    EXPECT_NEAR(r.t, 1e4f + x, 2e-3f);
    EXPECT_NEAR(2 * (sqr(r.sp.p.x) + sqr(r.sp.p.y)) - sqr(r.sp.p.z), 1.0f, 1e-5f);
    EXPECT_FALSE(cast(h, {-1e4f, 0.7072f, 0}, {1, 0, 0}).hit);  // passes just outside the waist
}

TEST(Hyperboloid, SolidAnglePdfConsistent) {
    const HyperboloidShape h(Transform(), kP1, kP2, 300, false);
    check_solid_angle_pdf(h, {{0, 0, 0}, {3, 2, 0.5f}});
}

TEST(Hyperboloid, TransformedInstance) {
    check_transformed(
        [](const Transform& m) {
            return std::make_unique<HyperboloidShape>(m, kP1, kP2, 360, false);
        },
        {-5, 0, 0}, {1, 0, 0}, 5 - std::sqrt(0.5f), {-1, 0, 0}, {0.375f, 0.5f},
        [](const Vec3d& p) {
            return std::abs(2 * sqr(rho_of(p)) - p.z * p.z - 1) + outside(p.z, -1, 1);
        },
        [](const Vec3d& p) { return p.z > 0; }, 0.5);
}

// --- Factory ------------------------------------------------------------------------------

namespace {

Param num(const std::string& type, const std::string& name, std::vector<double> v, int line = 2) {
    Param p;
    p.type = p.declared_type = type;
    p.name = name;
    p.numbers = std::move(v);
    p.loc = {"scene.pbrt", line, 5};
    return p;
}

ParamDict dict(const std::string& type, std::vector<Param> ps) {
    return ParamDict(std::move(ps), "Shape \"" + type + "\"");
}

/// The message of the SceneError make_analytic_shape throws ("" if none).
std::string factory_error(const std::string& type, std::vector<Param> ps) {
    try {
        make_analytic_shape(type, dict(type, std::move(ps)), Transform(), false);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(ShapeFactory, DefaultsArePbrts) {
    auto area = [](const std::string& type) {
        const auto s = make_analytic_shape(type, dict(type, {}), Transform(), false);
        return s ? double(s->area()) : -1.0;
    };
    EXPECT_NEAR(area("sphere"), 4 * M_PI, 1e-5);
    EXPECT_NEAR(area("disk"), M_PI, 1e-6);
    EXPECT_NEAR(area("cylinder"), 4 * M_PI, 1e-5);
    EXPECT_NEAR(area("cone"), M_PI * std::sqrt(2.0), 1e-5);
    EXPECT_NEAR(area("paraboloid"), M_PI * (5 * std::sqrt(5.0) - 1) / 6, 1e-5);
    EXPECT_NEAR(area("hyperboloid"), M_PI * std::sqrt(6.0), 1e-5);
    EXPECT_EQ(make_analytic_shape("trianglemesh", dict("trianglemesh", {}), Transform(), false),
              nullptr);
    EXPECT_TRUE(is_analytic_shape_type("hyperboloid"));
    EXPECT_FALSE(is_analytic_shape_type("plymesh"));
}

TEST(ShapeFactory, ReadsParametersAndMarksThemUsed) {
    ParamDict p = dict("sphere", {num("float", "radius", {2}), num("float", "zmin", {1}),
                                  num("float", "zmax", {-0.5}), num("float", "phimax", {90})});
    const auto s = make_analytic_shape("sphere", p, Transform(), false);
    ASSERT_NE(s, nullptr);
    EXPECT_NEAR(s->area(), 2 * M_PI * 2 * 1.5 / 4, 1e-5);  // zmin/zmax swapped
    EXPECT_TRUE(p.unused().empty());
    ParamDict h =
        dict("hyperboloid", {num("point3", "p1", {1, 0, -1}), num("point3", "p2", {0, 1, 1})});
    const auto hy = make_analytic_shape("hyperboloid", h, Transform(), false);
    ASSERT_NE(hy, nullptr);
    EXPECT_NEAR(hy->area(), HyperboloidShape(Transform(), kP1, kP2, 360, false).area(), 1e-6);
}

TEST(ShapeFactory, InvalidValuesNameTheParameter) {
    std::string e = factory_error("sphere", {num("float", "radius", {-1}, 7)});
    EXPECT_NE(e.find("scene.pbrt:7:5"), std::string::npos) << e;
    EXPECT_NE(e.find("\"float radius\""), std::string::npos) << e;
    e = factory_error("cylinder", {num("float", "phimax", {400})});
    EXPECT_NE(e.find("\"float phimax\""), std::string::npos) << e;
    e = factory_error("disk", {num("float", "phimax", {0})});
    EXPECT_NE(e.find("\"float phimax\""), std::string::npos) << e;
    e = factory_error("disk", {num("float", "innerradius", {1})});
    EXPECT_NE(e.find("\"float innerradius\""), std::string::npos) << e;
    e = factory_error("sphere", {num("float", "zmin", {2})});  // clamps to r: nothing left
    EXPECT_NE(e.find("\"float zmin\""), std::string::npos) << e;
    e = factory_error("cylinder", {num("float", "zmin", {1})});
    EXPECT_NE(e.find("\"float zmin\""), std::string::npos) << e;
    e = factory_error("paraboloid", {num("float", "zmin", {-1})});
    EXPECT_NE(e.find("\"float zmin\""), std::string::npos) << e;
    e = factory_error("cone", {num("float", "height", {-2})});
    EXPECT_NE(e.find("\"float height\""), std::string::npos) << e;
    e = factory_error("hyperboloid", {num("point3", "p2", {1, 1, 0})});
    EXPECT_NE(e.find("\"point3 p2\""), std::string::npos) << e;
    e = factory_error("sphere", {num("integer", "radius", {1})});  // type mismatch (ParamDict)
    EXPECT_NE(e.find("radius"), std::string::npos) << e;
    EXPECT_EQ(factory_error("disk", {num("float", "innerradius", {0.5})}), "");
}

TEST(ShapeFactory, MirrorTransformXorReverseOrientationFlipsNormals) {
    const Transform mirror = Transform::scale({-1, 1, 1});
    auto normal_x = [&](const std::string& type, const Transform& m, bool rev) {
        const auto s = make_analytic_shape(type, dict(type, {}), m, rev);
        float t;
        EXPECT_TRUE(s->intersect({-5, 0, 0.5f}, {1, 0, 0}, 0, kInfinity, t));
        return s->surface_at({-5, 0, 0.5f}, {1, 0, 0}, t).ng.x;
    };
    for (const char* type : {"sphere", "cylinder"}) {
        EXPECT_LT(normal_x(type, Transform(), false), 0) << type;  // outward, facing the ray
        EXPECT_GT(normal_x(type, Transform(), true), 0) << type;
        EXPECT_GT(normal_x(type, mirror, false), 0) << type;  // pbrt: handedness swap flips
        EXPECT_LT(normal_x(type, mirror, true), 0) << type;
    }
}

// --- ∂p/∂u ----------------------------------------------------------------------------------

namespace {

/// dpdu against the shape's own parameterisation: turning a surface point by ±h·φmax about the
/// object z axis changes its uv (the shape's surface_at says) by (±h, 0), and the central
/// difference of those two points is dpdu; dpdu is a tangent (⟂ ng).
void check_dpdu(const QuadricShape& s, double phimax_deg) {
    const Transform& m = s.object_to_world();
    const Transform inv = m.inverse();
    const double phimax = rad(phimax_deg), h = 1e-3;
    std::mt19937 rng(17);
    std::uniform_real_distribution<float> U(0, 1);
    int tested = 0;
    for (int i = 0; i < 300; ++i) {
        const SurfacePoint sp = s.sample_area(U(rng), U(rng)).sp;
        if (sp.uv.x < 0.01f || sp.uv.x > 0.99f) continue;  // keep u ± h inside [0, 1]
        const Vec3d po = inv.point(Vec3d(sp.p));
        if (rho_of(po) < 1e-2) continue;  // on the axis there is no u direction
        Vec3d turned[2];
        for (int k = 0; k < 2; ++k) {
            const double a = (k == 0 ? h : -h) * phimax;
            turned[k] = m.point(Vec3d{po.x * std::cos(a) - po.y * std::sin(a),
                                      po.x * std::sin(a) + po.y * std::cos(a), po.z});
            const SurfacePoint q = s.surface_at(Vec3f(turned[k]), {0, 0, 1}, 0);
            EXPECT_NEAR(q.uv.x, sp.uv.x + (k == 0 ? h : -h), 2e-5);
            EXPECT_NEAR(q.uv.y, sp.uv.y, 2e-5);
        }
        const Vec3d fd = (turned[0] - turned[1]) / (2 * h);
        EXPECT_NEAR(length(Vec3d(sp.dpdu) - fd), 0, 1e-3 * length(fd));
        EXPECT_NEAR(dot(normalize(sp.dpdu), sp.ng), 0, 1e-4);
        ++tested;
    }
    EXPECT_GT(tested, 200);
}

/// Rotation, translation and a non-uniform scale: dpdu must transform as a vector.
Transform sheared() { return instance_transform() * Transform::scale({1, 2, 0.5}); }

}  // namespace

TEST(QuadricDpdu, EveryShapeMatchesFiniteDifferencesInU) {
    for (const Transform& m : {Transform(), sheared()}) {
        check_dpdu(SphereShape(m, 1.5f, -1, 1.2f, 270, false), 270);
        check_dpdu(SphereShape(m, 1, false), 360);
        check_dpdu(DiskShape(m, 0.5f, 2, 0.5f, 300, false), 300);
        check_dpdu(CylinderShape(m, 1, -1, 2, 200, true), 200);
        check_dpdu(ConeShape(m, 1, 2, 360, false), 360);
        check_dpdu(ParaboloidShape(m, 1, 0.2f, 1, 330, false), 330);
        check_dpdu(HyperboloidShape(m, kP1, kP2, 250, false), 250);
    }
}

TEST(QuadricDpdu, PbrtConventionAtKnownPoints) {
    // pbrt: ∂p/∂u = φmax·(−y, x, 0) in object space.
    const DiskShape disk(Transform(), 0, 2, 0, 180, false);
    const SurfacePoint d = disk.surface_at({1, 0, 1}, {0, 0, -1}, 1);
    expect_vec_near(d.dpdu, {0, float(M_PI), 0}, 1e-5f);
    const CylinderShape cyl(Transform::rotate(90, {1, 0, 0}), 2, -1, 1, 360, false);
    const Hit c = cast(cyl, {0, 0, 5}, {0, 0, -1});  // object (0, 2, 0) seen along world −z
    ASSERT_TRUE(c.hit);
    expect_vec_near(c.sp.dpdu,
                    Vec3f(Transform::rotate(90, {1, 0, 0}).vector(Vec3d{-4 * M_PI, 0, 0})), 1e-4f);
}

TEST(TriangleMeshSemantics, DefaultUvIsPbrts) {
    // pbrt-v4's default per-vertex uv (0,0), (1,0), (1,1): uv = b1·(1,0) + b2·(1,1).
    const std::vector<Vec3f> P = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
    const TriangleMesh mesh = make_triangle_mesh(Transform(), false, P, {0, 1, 2}, {}, {});
    const SurfacePoint sp = mesh.surface_at(0, 0.25f, 0.5f);
    EXPECT_FLOAT_EQ(sp.uv.x, 0.75f);
    EXPECT_FLOAT_EQ(sp.uv.y, 0.5f);
}

TEST(TriangleMeshSemantics, ShadingNormalsFollowReverseOrientationNotHandedness) {
    // pbrt-v4: N is transformed as a normal and negated by ReverseOrientation only; the
    // geometric normal is turned to its side. A mirroring transform alone keeps N's direction
    // (as transformed), ReverseOrientation flips it.
    const std::vector<Vec3f> P = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    const std::vector<Vec3f> N = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    const Transform mirror_x = Transform::scale({-1, 1, 1});
    ASSERT_TRUE(mirror_x.swaps_handedness());
    for (bool reverse : {false, true}) {
        for (const Transform* t : {static_cast<const Transform*>(nullptr), &mirror_x}) {
            const Transform xf = t ? *t : Transform();
            const TriangleMesh mesh = make_triangle_mesh(xf, reverse, P, {0, 1, 2}, N, {});
            const SurfacePoint sp = mesh.surface_at(0, 0.3f, 0.3f);
            const float want = reverse ? -1.0f : 1.0f;  // the transformed N is still +z
            EXPECT_FLOAT_EQ(sp.ns.z, want) << "reverse " << reverse << " mirror " << (t != nullptr);
            EXPECT_GT(dot(sp.ng, sp.ns), 0.0f);
        }
    }
    // Without N the geometric normal flips with ReverseOrientation xor handedness.
    const TriangleMesh plain = make_triangle_mesh(mirror_x, false, P, {0, 1, 2}, {}, {});
    const Vec3f wound = cross(plain.p[1] - plain.p[0], plain.p[2] - plain.p[0]);
    EXPECT_LT(dot(plain.surface_at(0, 0.3f, 0.3f).ng, wound), 0.0f);
}

TEST(TriangleDpdu, FromUvDefaultUvAndDegenerateUv) {
    const std::vector<Vec3f> P = {{0, 0, 0}, {2, 0, 0}, {0, 1, 1}};
    const Transform m = sheared();
    // With uv: p is affine in uv; ∂p/∂u at fixed v by differences of the uv → p map.
    const std::vector<Vec2f> uv = {{0.1f, 0.2f}, {0.7f, 0.3f}, {0.2f, 0.9f}};
    const TriangleMesh mesh = make_triangle_mesh(m, false, P, {0, 1, 2}, {}, uv);
    auto point_of_uv = [&](double u, double v) {
        // Solve uv = uv0 + b1 (uv1 − uv0) + b2 (uv2 − uv0) for the barycentrics.
        const double a = uv[1].x - uv[0].x, b = uv[2].x - uv[0].x, c = uv[1].y - uv[0].y,
                     d = uv[2].y - uv[0].y, x = u - uv[0].x, y = v - uv[0].y, det = a * d - b * c;
        const double b1 = (x * d - b * y) / det, b2 = (a * y - c * x) / det;
        return Vec3d(mesh.p[0]) * (1 - b1 - b2) + Vec3d(mesh.p[1]) * b1 + Vec3d(mesh.p[2]) * b2;
    };
    const SurfacePoint sp = mesh.surface_at(0, 0.3f, 0.3f);
    const double h = 1e-3;
    const Vec3d fd =
        (point_of_uv(sp.uv.x + h, sp.uv.y) - point_of_uv(sp.uv.x - h, sp.uv.y)) / (2 * h);
    EXPECT_NEAR(length(Vec3d(sp.dpdu) - fd), 0, 1e-4 * length(fd));
    EXPECT_NEAR(dot(normalize(sp.dpdu), sp.ng), 0, 1e-5);
    // No uv: pbrt's default (0,0), (1,0), (1,1) gives ∂p/∂u = p1 − p0.
    const TriangleMesh plain = make_triangle_mesh(m, false, P, {0, 1, 2}, {}, {});
    expect_vec_near(plain.surface_at(0, 0.2f, 0.5f).dpdu, plain.p[1] - plain.p[0], 1e-5f);
    // Degenerate uv (all equal): some unit-scale tangent of the triangle.
    const TriangleMesh flat =
        make_triangle_mesh(m, false, P, {0, 1, 2}, {}, {{0.5f, 0.5f}, {0.5f, 0.5f}, {0.5f, 0.5f}});
    const SurfacePoint q = flat.surface_at(0, 0.2f, 0.5f);
    EXPECT_GT(length(q.dpdu), 0.5f);
    EXPECT_NEAR(dot(normalize(q.dpdu), q.ng), 0, 1e-5);
}
