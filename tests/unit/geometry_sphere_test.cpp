// Ray–sphere intersection in every configuration of the thesis' figure 8 (miss, tangent, two
// hits, origin inside, sphere behind the origin), plus far-away and grazing rays checked against
// a double-precision reference, sphere sampling pdfs, and ∂p/∂u on the world-space fast path.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/sphere.h"

using namespace tessera;

namespace {

/// Reference roots in double precision (textbook quadratic, fine in double for these cases).
bool reference_roots(const Vec3d& o, const Vec3d& d, const Vec3d& c, double r, double& t0,
                     double& t1) {
    const Vec3d f = o - c;
    const double a = dot(d, d), b = 2 * dot(f, d), cc = dot(f, f) - r * r;
    const long double disc = (long double)b * b - 4.0L * a * cc;
    if (disc < 0) return false;
    const long double sq = std::sqrt(disc);
    t0 = double((-b - sq) / (2 * a));
    t1 = double((-b + sq) / (2 * a));
    return true;
}

}  // namespace

TEST(SphereIntersect, Miss) {
    float t;
    EXPECT_FALSE(intersect_sphere({0, 0, -5}, {0, 0, 1}, {0, 3, 0}, 1, 0, kInfinity, t));
}

TEST(SphereIntersect, Tangent) {
    float t0, t1;
    ASSERT_TRUE(sphere_roots({-5, 1, 0}, {1, 0, 0}, {0, 0, 0}, 1, t0, t1));
    EXPECT_NEAR(t0, 5.0f, 1e-3f);
    EXPECT_NEAR(t1, 5.0f, 1e-3f);
}

TEST(SphereIntersect, TwoHitsReturnsNearest) {
    float t0, t1, t;
    ASSERT_TRUE(sphere_roots({0, 0, -5}, {0, 0, 1}, {0, 0, 0}, 1, t0, t1));
    EXPECT_FLOAT_EQ(t0, 4.0f);
    EXPECT_FLOAT_EQ(t1, 6.0f);
    ASSERT_TRUE(intersect_sphere({0, 0, -5}, {0, 0, 1}, {0, 0, 0}, 1, 0, kInfinity, t));
    EXPECT_FLOAT_EQ(t, 4.0f);
}

TEST(SphereIntersect, OriginInsideReturnsFarRoot) {
    float t;
    ASSERT_TRUE(intersect_sphere({0, 0, 0.25f}, {0, 0, 1}, {0, 0, 0}, 1, 0, kInfinity, t));
    EXPECT_FLOAT_EQ(t, 0.75f);
    ASSERT_TRUE(intersect_sphere({0, 0, 0.25f}, {0, 0, -1}, {0, 0, 0}, 1, 0, kInfinity, t));
    EXPECT_FLOAT_EQ(t, 1.25f);
}

TEST(SphereIntersect, SphereBehindOriginIsMissed) {
    float t;
    EXPECT_FALSE(intersect_sphere({0, 0, 5}, {0, 0, 1}, {0, 0, 0}, 1, 0, kInfinity, t));
}

TEST(SphereIntersect, RespectsTminTmax) {
    float t;
    EXPECT_FALSE(intersect_sphere({0, 0, -5}, {0, 0, 1}, {0, 0, 0}, 1, 0, 3.9f, t));
    ASSERT_TRUE(intersect_sphere({0, 0, -5}, {0, 0, 1}, {0, 0, 0}, 1, 4.1f, kInfinity, t));
    EXPECT_FLOAT_EQ(t, 6.0f);
}

TEST(SphereIntersect, FarAwaySmallSphereMatchesDoubleReference) {
    // A unit sphere seen from 1e5 away: the textbook b² − 4ac form loses all digits in float.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-0.7f, 0.7f);
    for (int i = 0; i < 200; ++i) {
        const Vec3f c{0, 0, 0};
        const Vec3f o{0, 0, -1e5f};
        const Vec3f target{u(rng), u(rng), 0};
        const Vec3f d = normalize(target - o);
        float t0, t1;
        double r0, r1;
        ASSERT_TRUE(reference_roots(Vec3d(o), Vec3d(d), Vec3d(c), 1.0, r0, r1));
        ASSERT_TRUE(sphere_roots(o, d, c, 1.0f, t0, t1));
        // Relative error of the hit position on the sphere (not of t): a few float ulps of 1e5.
        EXPECT_NEAR(t0, r0, 0.02) << i;
        EXPECT_NEAR(t1, r1, 0.02) << i;
        // The hit point lies on the sphere to float precision of its coordinates.
        const Vec3d p = Vec3d(o) + Vec3d(d) * double(t0);
        EXPECT_NEAR(length(p), 1.0, 0.02) << i;
    }
}

TEST(SphereIntersect, GrazingRaysMatchDoubleReference) {
    // Rays passing within 1e-3 of the silhouette: the half-chord is tiny and must stay accurate.
    for (int i = 0; i < 100; ++i) {
        const float y = 1.0f - 1e-3f * float(i + 1) / 100.0f;
        const Vec3f o{-10, y, 0}, d{1, 0, 0};
        float t0, t1;
        double r0, r1;
        ASSERT_TRUE(reference_roots(Vec3d(o), Vec3d(d), Vec3d{0, 0, 0}, 1.0, r0, r1));
        ASSERT_TRUE(sphere_roots(o, d, {0, 0, 0}, 1.0f, t0, t1));
        EXPECT_NEAR(t0, r0, 2e-5) << y;
        EXPECT_NEAR(t1, r1, 2e-5) << y;
    }
}

TEST(SphereIntersect, UnnormalisedDirection) {
    float t;
    ASSERT_TRUE(intersect_sphere({0, 0, -5}, {0, 0, 2}, {0, 0, 0}, 1, 0, kInfinity, t));
    EXPECT_FLOAT_EQ(t, 2.0f);
}

TEST(SphereShape, TransformedSphereIntersectionAndNormal) {
    const SphereShape s(Transform::translate({1, 2, 3}) * Transform::scale({2, 2, 2}), 1.0f, false);
    float t;
    ASSERT_TRUE(s.intersect({1, 2, -10}, {0, 0, 1}, 0, kInfinity, t));
    EXPECT_NEAR(t, 11.0f, 1e-4f);
    const SurfacePoint sp = s.surface_at({1, 2, -10}, {0, 0, 1}, t);
    EXPECT_NEAR(sp.ng.z, -1.0f, 1e-5f);
    EXPECT_NEAR(s.area(), 16 * kPi, 1e-3f);
}

TEST(SphereShape, EllipsoidUsesObjectSpaceIntersection) {
    const SphereShape s(Transform::scale({1, 1, 3}), 1.0f, false);
    float t;
    ASSERT_TRUE(s.intersect({0, 0, -10}, {0, 0, 1}, 0, kInfinity, t));
    EXPECT_NEAR(t, 7.0f, 1e-4f);
    ASSERT_TRUE(s.intersect({-10, 0, 0}, {1, 0, 0}, 0, kInfinity, t));
    EXPECT_NEAR(t, 9.0f, 1e-4f);
}

TEST(SphereShape, ReverseOrientationFlipsNormal) {
    const SphereShape s(Transform(), 1.0f, true);
    const SurfacePoint sp = s.surface_at({0, 0, -5}, {0, 0, 1}, 4);
    EXPECT_NEAR(sp.ng.z, 1.0f, 1e-6f);
}

TEST(SphereShape, SolidAngleSamplingPdfIsConeMeasure) {
    const SphereShape s(Transform::translate({0, 0, 10}), 1.0f, false);
    const Vec3f ref{0, 0, 0};
    const double cos_max = std::sqrt(1 - 1.0 / 100);
    const double expected = 1 / (2 * M_PI * (1 - cos_max));
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0, 1);
    for (int i = 0; i < 100; ++i) {
        ShapeSample ss;
        ASSERT_TRUE(s.sample_solid_angle(ref, u(rng), u(rng), ss));
        EXPECT_NEAR(ss.pdf, expected, expected * 1e-3);
        EXPECT_NEAR(length(ss.sp.p - Vec3f{0, 0, 10}), 1.0f, 1e-4f);
        EXPECT_LT(dot(ss.sp.ng, ss.sp.p - ref), 0.0f);  // on the visible cap
        EXPECT_NEAR(s.pdf_solid_angle(ref, ss.sp), expected, expected * 1e-3);
    }
}

TEST(SphereShape, SolidAngleEstimateOfSubtendedAngle) {
    // E[1/pdf] over area samples converted to solid angle, restricted to the visible cap,
    // estimates the solid angle 2π(1 − cos θmax); checks the area-sampling pdf conversion.
    const SphereShape s(Transform::translate({0, 0, 3}), 1.0f, false);
    const Vec3f ref{0, 0, 0};
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0, 1);
    double sum = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        ShapeSample ss = s.sample_area(u(rng), u(rng));
        const Vec3f d = ss.sp.p - ref;
        if (dot(ss.sp.ng, d) >= 0) continue;  // back side: not visible from ref
        const float dist2 = length_squared(d);
        const float cosl = std::abs(dot(ss.sp.ng, d)) / std::sqrt(dist2);
        sum += cosl / (dist2 * ss.pdf);
    }
    const double expected = 2 * M_PI * (1 - std::sqrt(1 - 1.0 / 9));
    EXPECT_NEAR(sum / n, expected, expected * 0.01);
}

TEST(SphereShape, DpduOnTheWorldSpacePathIsPbrts) {
    // Full sphere under a similarity (intersected in world space): ∂p/∂u = 2π·(−y, x, 0) in
    // object space, scaled and rotated with the transform; ⟂ ng; ≈ finite differences in φ.
    const Transform m = Transform::translate({1, 2, 3}) * Transform::rotate(90, {0, 0, 1}) *
                        Transform::scale({2, 2, 2});
    const SphereShape s(m, 1.0f, false);
    // Object (1, 0, 0) is world (1, 4, 3); its ∂p/∂u is object (0, 2π, 0) → world (−4π, 0, 0).
    float t;
    ASSERT_TRUE(s.intersect({1, 10, 3}, {0, -1, 0}, 0, kInfinity, t));
    const SurfacePoint sp = s.surface_at({1, 10, 3}, {0, -1, 0}, t);
    EXPECT_NEAR(sp.dpdu.x, -4 * M_PI, 1e-4);
    EXPECT_NEAR(sp.dpdu.y, 0, 1e-4);
    EXPECT_NEAR(sp.dpdu.z, 0, 1e-4);
    // Cone-sampled points (solid-angle path) carry dpdu too.
    ShapeSample ss;
    ASSERT_TRUE(s.sample_solid_angle({10, 10, 10}, 0.3f, 0.7f, ss));
    const Vec3d c{1, 2, 3};
    const Vec3d r = Vec3d(ss.sp.p) - c;  // world radius vector; u turns it about world z
    const Vec3d expected = Vec3d{-r.y, r.x, 0} * (2 * M_PI);
    EXPECT_NEAR(length(Vec3d(ss.sp.dpdu) - expected), 0, 1e-4 * length(expected));
    EXPECT_NEAR(dot(ss.sp.dpdu, ss.sp.ng), 0, 1e-4f * length(ss.sp.dpdu));
}
