// Bilinear patches: hits against a double-precision Newton reference (planar and twisted),
// misses beyond the edges, normal orientation (ReverseOrientation, mirrors, shading normals),
// no self-hits on reintersection, uv and dpdu, area against fine quadrature, area and
// solid-angle sampling densities, degenerate patches, the factory's validation and the scene
// builder (instancing keeps dpdu).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/bilinear_patch.h"
#include "scene/shape_factory.h"
#include "scene_test_util.h"

using namespace tessera;

namespace {

BilinearPatchCorners corners(Vec3f p00, Vec3f p10, Vec3f p01, Vec3f p11) {
    BilinearPatchCorners c;
    c.p = {p00, p10, p01, p11};
    return c;
}

/// The unit square in z = 0: ∂p/∂u × ∂p/∂v = +z.
BilinearPatchCorners square() { return corners({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}); }
/// A strongly twisted (non-planar) patch, not a parallelogram in any projection.
BilinearPatchCorners twisted() {
    return corners({0, 0, 0}, {1.2f, 0.1f, 0.3f}, {-0.1f, 1, 0.2f}, {1, 1.3f, -0.8f});
}
/// A planar trapezoid (a bilinear patch that is flat but not a parallelogram).
BilinearPatchCorners trapezoid() {
    return corners({0, 0, 0}, {2, 0, 0}, {0.5f, 1, 0}, {1.5f, 1, 0});
}

Vec3d pos(const BilinearPatchCorners& c, double u, double v) {
    const Vec3d p00(c.p[0]), p10(c.p[1]), p01(c.p[2]), p11(c.p[3]);
    return (p00 * (1 - v) + p01 * v) * (1 - u) + (p10 * (1 - v) + p11 * v) * u;
}
Vec3d dpdu_of(const BilinearPatchCorners& c, double v) {
    return (Vec3d(c.p[1]) * (1 - v) + Vec3d(c.p[3]) * v) -
           (Vec3d(c.p[0]) * (1 - v) + Vec3d(c.p[2]) * v);
}
Vec3d dpdv_of(const BilinearPatchCorners& c, double u) {
    return (Vec3d(c.p[2]) * (1 - u) + Vec3d(c.p[3]) * u) -
           (Vec3d(c.p[0]) * (1 - u) + Vec3d(c.p[1]) * u);
}

/// Newton in double on p(u, v) − o − t·d = 0 from (u, v, t); false if it does not converge.
bool newton(const BilinearPatchCorners& c, const Vec3d& o, const Vec3d& d, double& u, double& v,
            double& t) {
    for (int it = 0; it < 50; ++it) {
        const Vec3d f = pos(c, u, v) - o - d * t;
        const Vec3d a = dpdu_of(c, v), b = dpdv_of(c, u), m = -d;
        const double det = dot(a, cross(b, m));
        if (det == 0) return false;
        // Cramer: J·(du, dv, dt) = −f.
        const double du = -dot(f, cross(b, m)) / det;
        const double dv = -dot(a, cross(f, m)) / det;
        const double dt = -dot(a, cross(b, f)) / det;
        u += du;
        v += dv;
        t += dt;
        if (std::abs(du) + std::abs(dv) < 1e-15 && std::abs(dt) < 1e-14 * std::abs(t)) return true;
    }
    return length(pos(c, u, v) - o - d * t) < 1e-12;
}

/// Monte Carlo of the area by a fine midpoint rule, in double.
double quadrature_area(const BilinearPatchCorners& c, double u1 = 1, int n = 1500) {
    double sum = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const double u = (i + 0.5) / n * u1, v = (j + 0.5) / n;
            sum += length(cross(dpdu_of(c, v), dpdv_of(c, u)));
        }
    return sum * u1 / (double(n) * n);
}

Vec3f unit_dir(std::mt19937& rng) {
    std::normal_distribution<float> g;
    return normalize(Vec3f{g(rng), g(rng), g(rng)});
}

}  // namespace

TEST(BilinearPatch, HitsMatchDoubleNewtonReference) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> U(0.02f, 0.98f);
    for (const auto& c : {square(), twisted(), trapezoid()}) {
        const BilinearPatchShape s(c, false);
        int checked = 0, earlier = 0;
        for (int i = 0; i < 2000; ++i) {
            const double u0 = U(rng), v0 = U(rng);
            const Vec3d target = pos(c, u0, v0);
            const Vec3f d = unit_dir(rng);
            const Vec3d n = normalize(cross(dpdu_of(c, v0), dpdv_of(c, u0)));
            if (std::abs(dot(Vec3d(d), n)) < 0.05) continue;  // near-grazing: ill-conditioned
            const Vec3f o = Vec3f(target - Vec3d(d) * 3.0);
            double u = u0, v = v0, tr = 3;
            ASSERT_TRUE(newton(c, Vec3d(o), Vec3d(d), u, v, tr));
            float t;
            ASSERT_TRUE(s.intersect(o, d, 0, kInfinity, t)) << i;
            if (std::abs(t - tr) > 1e-5 * tr) {
                // A legitimate nearer hit on a curved patch: it must lie on the surface.
                ASSERT_LT(t, tr);
                const SurfacePoint sp = s.surface_at(o, d, t);
                double uu = sp.uv.x, vv = sp.uv.y, tt = t;
                ASSERT_TRUE(newton(c, Vec3d(o), Vec3d(d), uu, vv, tt));
                EXPECT_NEAR(tt, t, 1e-5 * tt);
                ++earlier;
                continue;
            }
            ++checked;
            const SurfacePoint sp = s.surface_at(o, d, t);
            EXPECT_NEAR(sp.uv.x, u, 2e-6);
            EXPECT_NEAR(sp.uv.y, v, 2e-6);
            EXPECT_NEAR(length(Vec3d(sp.p) - pos(c, u, v)), 0, 2e-6);
            EXPECT_NEAR(dot(Vec3d(sp.ng), n), 1, 1e-5);
        }
        EXPECT_GT(checked, 1000);
        if (c.p[3].z == 0) {
            EXPECT_EQ(earlier, 0);  // planar: a single hit
        }
    }
}

TEST(BilinearPatch, MissesBeyondTheEdges) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> in(0.05f, 0.95f), out(1.02f, 1.4f);
    for (const auto& c : {square(), twisted(), trapezoid()}) {
        const BilinearPatchShape s(c, false);
        for (int i = 0; i < 400; ++i) {
            double u = in(rng), v = out(rng);
            if (i % 4 == 1) std::swap(u, v);
            if (i % 4 == 2) u = 1 - u;
            if (i % 4 == 3) v = 1 - v;  // the four sides
            // Aim at the extended surface along its normal there.
            const Vec3d p = pos(c, u, v);
            const Vec3d n = normalize(cross(dpdu_of(c, v), dpdv_of(c, u)));
            float t;
            EXPECT_FALSE(s.intersect(Vec3f(p + n * 0.5), Vec3f(-n), 0, kInfinity, t))
                << "u=" << u << " v=" << v;
        }
        // Inside points along the same construction are hit.
        float t;
        const Vec3d p = pos(c, 0.5, 0.5);
        const Vec3d n = normalize(cross(dpdu_of(c, 0.5), dpdv_of(c, 0.5)));
        EXPECT_TRUE(s.intersect(Vec3f(p + n * 0.5), Vec3f(-n), 0, kInfinity, t));
        EXPECT_NEAR(t, 0.5f, 1e-5f);
        EXPECT_FALSE(s.intersect(Vec3f(p + n * 0.5), Vec3f(-n), 0, 0.4f, t));      // tmax
        EXPECT_FALSE(s.intersect(Vec3f(p + n * 0.5), Vec3f(n), 0, kInfinity, t));  // behind
    }
}

TEST(BilinearPatch, NormalOrientation) {
    const Vec3f o{0.3f, 0.6f, 2}, d{0, 0, -1};
    float t;
    const BilinearPatchShape s(square(), false), r(square(), true);
    ASSERT_TRUE(s.intersect(o, d, 0, kInfinity, t));
    EXPECT_NEAR(t, 2, 1e-6);
    EXPECT_EQ(s.surface_at(o, d, t).ng.z, 1);  // ∂p/∂u × ∂p/∂v
    EXPECT_EQ(r.surface_at(o, d, t).ng.z, -1);
    // From below the same normal (one-sided orientation, not facing the ray).
    ASSERT_TRUE(s.intersect({0.3f, 0.6f, -2}, {0, 0, 1}, 0, kInfinity, t));
    EXPECT_EQ(s.surface_at({0.3f, 0.6f, -2}, {0, 0, 1}, t).ng.z, 1);
    // Shading normals: interpolated, and the geometric normal turned to their side.
    BilinearPatchCorners c = square();
    c.n = std::array<Vec3f, 4>{Vec3f{0, 0, -1}, Vec3f{0, 0, -1}, Vec3f{1, 0, -1}, Vec3f{1, 0, -1}};
    const SurfacePoint sp = BilinearPatchShape(c, false).point_at(0.5, 0.5);
    EXPECT_NEAR(sp.ns.x, std::sqrt(0.2f), 1e-6);  // (0.5, 0, −1) normalised
    EXPECT_NEAR(sp.ns.z, -std::sqrt(0.8f), 1e-6);
    EXPECT_EQ(sp.ng.z, -1);
}

TEST(BilinearPatch, ReintersectionFromTheHitPointDoesNotSelfHit) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> U(0.01f, 0.99f);
    for (const auto& c : {twisted(), trapezoid()}) {
        // Place the patch far from the origin too (larger float error).
        for (const float shift : {0.0f, 100.0f}) {
            BilinearPatchCorners cs = c;
            for (auto& p : cs.p) p = p + Vec3f{shift, -shift, shift};
            const BilinearPatchShape s(cs, false);
            for (int i = 0; i < 2000; ++i) {
                const Vec3f o = Vec3f(pos(cs, 0.5, 0.5)) + unit_dir(rng) * 4;
                const Vec3f target = Vec3f(pos(cs, U(rng), U(rng)));
                const Vec3f d = normalize(target - o);
                float t;
                if (!s.intersect(o, d, 0, kInfinity, t)) continue;
                const SurfacePoint sp = s.surface_at(o, d, t);
                for (int k = 0; k < 4; ++k) {
                    Vec3f w = unit_dir(rng);
                    if (std::abs(dot(w, sp.ng)) < 0.1f) continue;
                    const Vec3f ro = offset_ray_origin(sp.p, sp.ng, w);
                    float t2;
                    if (s.intersect(ro, w, 0, kInfinity, t2)) {
                        // Only genuine second crossings of the curved surface, never at ~0.
                        EXPECT_GT(t2, 1e-2f) << "shift " << shift;
                    }
                }
            }
        }
    }
}

TEST(BilinearPatch, UvAndDpdu) {
    const BilinearPatchCorners tw = twisted();
    const BilinearPatchShape s(tw, false);
    for (const double u : {0.1, 0.5, 0.83})
        for (const double v : {0.2, 0.7}) {
            const SurfacePoint sp = s.point_at(u, v);
            EXPECT_NEAR(sp.uv.x, u, 1e-7);
            EXPECT_NEAR(sp.uv.y, v, 1e-7);
            // ∂p/∂u by central differences at fixed v, and ⟂ ng.
            const double h = 1e-4;
            const Vec3d fd = (pos(tw, u + h, v) - pos(tw, u - h, v)) / (2 * h);
            EXPECT_NEAR(length(Vec3d(sp.dpdu) - fd), 0, 1e-5 * length(fd));
            EXPECT_NEAR(dot(normalize(sp.dpdu), sp.ng), 0, 1e-6);
        }
    // Given uv: bilinear interpolation (pbrt-v4), and dpdu becomes ∂p/∂s.
    BilinearPatchCorners c = square();
    c.uv = std::array<Vec2f, 4>{Vec2f{0, 0}, Vec2f{2, 0}, Vec2f{0, 3}, Vec2f{2, 5}};
    const SurfacePoint sp = BilinearPatchShape(c, false).point_at(0.25, 0.5);
    EXPECT_NEAR(sp.uv.x, 0.5f, 1e-6);                         // lerp(0.25, 0, 2)
    EXPECT_NEAR(sp.uv.y, 0.75f * 1.5f + 0.25f * 2.5f, 1e-6);  // lerp(0.25, 1.5, 2.5)
    EXPECT_NEAR(sp.dpdu.x, 0.5f, 1e-6);  // s = 2u on this patch: ∂p/∂s = ∂p/∂u / 2
    EXPECT_NEAR(sp.dpdu.y, 0, 1e-6);
}

TEST(BilinearPatch, AreaMatchesQuadrature) {
    for (const auto& c : {twisted(), trapezoid()}) {
        const double ref = quadrature_area(c);
        EXPECT_NEAR(BilinearPatchShape(c, false).area(), ref, 1e-6 * ref);
    }
    EXPECT_NEAR(BilinearPatchShape(trapezoid(), false).area(), 1.5, 1e-6);  // (2 + 1)/2 · 1
    // A parallelogram: exact.
    const BilinearPatchShape par(corners({1, 2, 3}, {3, 2, 3}, {1.5f, 2, 4}, {3.5f, 2, 4}), false);
    EXPECT_FLOAT_EQ(par.area(), 2);
}

TEST(BilinearPatch, AreaSamplingDensityIsExact) {
    for (const auto& c : {twisted(), trapezoid(), square()}) {
        const BilinearPatchShape s(c, false);
        const double area = quadrature_area(c), left = quadrature_area(c, 0.3);
        std::mt19937 rng(5);
        std::uniform_real_distribution<float> U(0, 1);
        const int n = 200000;
        double sum = 0, sum_left = 0, sq_left = 0;
        for (int i = 0; i < n; ++i) {
            const ShapeSample ss = s.sample_area(U(rng), U(rng));
            ASSERT_GT(ss.pdf, 0);
            const double u = ss.sp.uv.x, v = ss.sp.uv.y;
            EXPECT_LT(length(Vec3d(ss.sp.p) - pos(c, u, v)), 1e-5);
            sum += 1 / ss.pdf;
            const double f = u < 0.3 ? 1 / ss.pdf : 0;
            sum_left += f;
            sq_left += f * f;
        }
        EXPECT_NEAR(sum / n, area, 2e-3 * area);
        const double mean = sum_left / n, se = std::sqrt((sq_left / n - mean * mean) / n);
        EXPECT_NEAR(mean, left, 4 * se + 1e-9);
        if (c.p[3].z == 0 && c.p[3].x == 1) {
            EXPECT_FLOAT_EQ(s.sample_area(0.3f, 0.9f).pdf, 1);  // the unit square: uniform
        }
    }
}

TEST(BilinearPatch, SolidAnglePdfMatchesSampling) {
    // The unit square seen from (0, 0, h) above its corner subtends atan(1 / (h √(2 + h²))).
    const BilinearPatchShape sq(square(), false);
    const Vec3f ref{0, 0, 0.7f};
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> U(0, 1);
    const int n = 200000;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
        ShapeSample ss;
        ASSERT_TRUE(sq.sample_solid_angle(ref, U(rng), U(rng), ss));
        sum += 1 / ss.pdf;
    }
    const double h = 0.7, omega = std::atan(1 / (h * std::sqrt(2 + h * h)));
    EXPECT_NEAR(sum / n, omega, 5e-3 * omega);
    // Twisted: pdf_solid_angle at the sampled point equals the sampling pdf.
    const BilinearPatchShape tw(twisted(), false);
    for (const Vec3f r : {Vec3f{0.4f, 0.5f, 2}, Vec3f{-1, -1, -1}, Vec3f{3, 0.2f, 0.1f}}) {
        int tested = 0;
        for (int i = 0; i < 2000; ++i) {
            ShapeSample ss;
            if (!tw.sample_solid_angle(r, U(rng), U(rng), ss)) continue;
            const float pdf = tw.pdf_solid_angle(r, ss.sp);
            EXPECT_NEAR(pdf, ss.pdf, 2e-3f * ss.pdf);
            ++tested;
        }
        EXPECT_GT(tested, 1900);
    }
}

TEST(BilinearPatch, DegeneratePatchesDoNotCrash) {
    // All corners equal, and all on one line: zero area, never hit, samples with pdf 0.
    for (const auto& c : {corners({1, 1, 1}, {1, 1, 1}, {1, 1, 1}, {1, 1, 1}),
                          corners({0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0})}) {
        const BilinearPatchShape s(c, false);
        EXPECT_EQ(s.area(), 0);
        float t;
        EXPECT_FALSE(s.intersect({0.5f, 0, 1}, {0, 0, -1}, 0, kInfinity, t));
        EXPECT_FALSE(s.intersect({-1, 0, 0}, {1, 0, 0}, 0, kInfinity, t));
        const ShapeSample ss = s.sample_area(0.3f, 0.6f);
        EXPECT_EQ(ss.pdf, 0);
        EXPECT_TRUE(std::isfinite(ss.sp.ng.x) && std::isfinite(ss.sp.ng.z));
        EXPECT_EQ(s.pdf_solid_angle({0, 0, 5}, ss.sp), 0);
        Vec3f lo, hi;
        s.bounds(lo, hi);
        EXPECT_LE(lo.x, hi.x);
    }
    // A collapsed edge (p10 = p11): a triangle, hit and sampled normally; finite normals at the
    // collapsed corner.
    const BilinearPatchShape tri(corners({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}), false);
    EXPECT_NEAR(tri.area(), 0.5, 1e-6);
    float t;
    EXPECT_TRUE(tri.intersect({0.2f, 0.2f, 1}, {0, 0, -1}, 0, kInfinity, t));
    EXPECT_FALSE(tri.intersect({0.7f, 0.7f, 1}, {0, 0, -1}, 0, kInfinity, t));
    const SurfacePoint corner = tri.point_at(1, 1);
    EXPECT_EQ(corner.ng.z, 1);
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> U(0, 1);
    double sum = 0;
    for (int i = 0; i < 100000; ++i) {
        const ShapeSample ss = tri.sample_area(U(rng), U(rng));
        if (ss.pdf > 0) sum += 1 / ss.pdf;
    }
    EXPECT_NEAR(sum / 100000, 0.5, 2e-3);
}

// --- factory and scene builder ----------------------------------------------------------------

namespace {


}  // namespace

TEST(BilinearMesh, MalformedMeshesNameTheParameter) {
    const std::string P4 = "\"point3 P\" [0 0 0 1 0 0 0 1 0 1 1 0]";
    EXPECT_EQ(scene_build_error("Shape \"bilinearmesh\" " + P4), "");
    std::string e = scene_build_error("Shape \"bilinearmesh\" " + P4 + " \"integer indices\" [0 1 2]");
    EXPECT_NE(e.find("t.pbrt:2:"), std::string::npos) << e;
    EXPECT_NE(e.find("\"integer indices\""), std::string::npos) << e;
    EXPECT_NE(e.find("multiple of 4"), std::string::npos) << e;
    e = scene_build_error("Shape \"bilinearmesh\" " + P4 + " \"integer indices\" [0 1 2 4]");
    EXPECT_NE(e.find("t.pbrt:2:"), std::string::npos) << e;
    EXPECT_NE(e.find("out of range"), std::string::npos) << e;
    e = scene_build_error("Shape \"bilinearmesh\" " + P4 + " \"point2 uv\" [0 0 1 0 0 1]");
    EXPECT_NE(e.find("t.pbrt:2:"), std::string::npos) << e;
    EXPECT_NE(e.find("\"point2 uv\""), std::string::npos) << e;
    e = scene_build_error("Shape \"bilinearmesh\" " + P4 + " \"normal N\" [0 0 1]");
    EXPECT_NE(e.find("\"normal N\""), std::string::npos) << e;
    e = scene_build_error("Shape \"bilinearmesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0]");
    EXPECT_NE(e.find("t.pbrt:2:1"), std::string::npos) << e;
    EXPECT_NE(e.find("indices"), std::string::npos) << e;
    e = scene_build_error("Shape \"bilinearmesh\" " + P4 + " \"string emissionfilename\" \"e.exr\"");
    EXPECT_NE(e.find("\"string emissionfilename\""), std::string::npos) << e;
    EXPECT_NE(e.find("not supported"), std::string::npos) << e;
}

TEST(BilinearMesh, FactoryOrientationAndInstancedDpdu) {
    // Two patches sharing an edge; a mirror transform flips ng, ReverseOrientation flips back.
    const std::string mesh =
        "Shape \"bilinearmesh\" \"point3 P\" [0 0 0 1 0 0 2 0 0 0 1 0 1 1 0 2 1 0.5]"
        " \"integer indices\" [0 1 3 4 1 2 4 5]\n";
    auto hit = [&](const std::string& world, SurfaceHit& h) {
        SceneDesc desc = parse_scene_string("Camera \"perspective\"\nWorldBegin\n" + world,
                                            "t.pbrt", {[](const std::string&) {}});
        BuildOptions o;
        o.warnings = [](const std::string&) {};
        BuiltScene b = build_scene(desc, o);
        finish_scene(b, 8, 8);
        Ray r;
        r.o = {0.5f, 0.5f, 3};
        r.d = {0, 0, -1};
        return b.scene->intersect(r, h);
    };
    SurfaceHit h;
    ASSERT_TRUE(hit(mesh, h));
    EXPECT_EQ(h.sp.ng.z, 1);
    EXPECT_NEAR(h.sp.dpdu.x, 1, 1e-6);
    ASSERT_TRUE(hit("Scale 1 1 -1\n" + mesh, h));
    EXPECT_EQ(h.sp.ng.z, -1);
    ASSERT_TRUE(hit("Scale 1 1 -1\nReverseOrientation\n" + mesh, h));
    EXPECT_EQ(h.sp.ng.z, 1);
    // Instanced with a rotation about z by 90°: dpdu turns with it (a vector, not a normal).
    ASSERT_TRUE(hit("ObjectBegin \"q\"\n" + mesh +
                        "ObjectEnd\nTranslate 1 0 0\nRotate 90 0 0 1\nObjectInstance \"q\"\n",
                    h));
    EXPECT_NEAR(h.sp.dpdu.x, 0, 1e-6);
    EXPECT_NEAR(h.sp.dpdu.y, 1, 1e-6);
    EXPECT_NEAR(h.sp.ng.z, 1, 1e-6);
}
