// Alpha cut-outs through the Embree bridge and the scene: α = 0 is invisible to intersect and
// occluded, α = 1 changes no hit, a constant 0.3 is hit by 30 % of distinct rays (binomial
// bound) with each ray's decision reproducible, successive crossings decide independently,
// textured masks cut exactly the zero checks (meshes with and without uv, analytic shapes,
// bilinear patches, instances), the scene builder's "alpha" parameter and its errors, and
// masked area lights (pbrt-v4's DiffuseAreaLight).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "geometry/alpha_mask.h"
#include "geometry/bilinear_patch.h"
#include "geometry/embree_scene.h"
#include "geometry/quadrics.h"
#include "geometry/sphere.h"
#include "geometry/triangle_mesh.h"
#include "integrators/scene.h"
#include "lights/light.h"
#include "scene/parser.h"
#include "scene/scene_builder.h"
#include "scene_test_util.h"

using namespace tessera;

namespace {

/// The square [-1, 1]² at height z, facing +z, as two triangles; uv = ((x+1)/2, (y+1)/2) unless
/// `with_uv` is false (then pbrt-v4's default per-triangle uv applies).
TriangleMesh square(float z, bool with_uv = true) {
    const std::vector<Vec3f> p = {{-1, -1, z}, {1, -1, z}, {1, 1, z}, {-1, 1, z}};
    std::vector<Vec2f> uv;
    if (with_uv) uv = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    return make_triangle_mesh(Transform(), false, p, {0, 1, 2, 0, 2, 3}, {}, uv);
}

/// The same square as one bilinear patch (its own uv: u along x, v along y).
std::unique_ptr<BilinearPatchShape> square_patch(float z) {
    BilinearPatchCorners c;
    c.p = {Vec3f{-1, -1, z}, Vec3f{1, -1, z}, Vec3f{-1, 1, z}, Vec3f{1, 1, z}};
    return std::make_unique<BilinearPatchShape>(c, false);
}

/// 4×4 checks on uv: 1 where ⌊4u⌋ + ⌊4v⌋ is even, 0 where odd (pbrt's checkerboard parity).
float checker(const Vec2f& uv) {
    return (int(std::floor(4 * uv.x)) + int(std::floor(4 * uv.y))) % 2 == 0 ? 1.0f : 0.0f;
}
AlphaMask checker_mask() {
    return AlphaMask([](const SurfacePoint& sp) { return checker(sp.uv); });
}

Ray down_at(float x, float y, float z = 2) {
    Ray r;
    r.o = {x, y, z};
    r.d = {0, 0, -1};
    return r;
}

/// Rays from distinct origins at z = 3 above [−extent, extent]², slightly tilted (at most 0.15
/// sideways per axis by z = 0): a fresh hash input per ray. The default crosses z = 0 inside
/// the unit square.
std::vector<Ray> distinct_rays(int n, uint32_t seed, float extent = 0.8f) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> pos(-extent, extent), tilt(-0.05f, 0.05f);
    std::vector<Ray> rays;
    for (int i = 0; i < n; ++i) {
        Ray r = down_at(pos(rng), pos(rng), 3);
        r.d = normalize(Vec3f{tilt(rng), tilt(rng), -1});
        rays.push_back(r);
    }
    return rays;
}

/// |k/n − p| within 4 binomial standard deviations (two-sided false alarm 6e-5).
void expect_binomial(int k, int n, double p, const char* what) {
    const double sigma = std::sqrt(p * (1 - p) / n);
    EXPECT_NEAR(double(k) / n, p, 4 * sigma) << what << ": " << k << " of " << n;
}

}  // namespace

TEST(GeometryAlpha, RuleAndHashes) {
    EXPECT_TRUE(alpha_accepts(1.0f, 0.999f));
    EXPECT_TRUE(alpha_accepts(2.0f, 0.5f));
    EXPECT_TRUE(alpha_accepts(std::nanf(""), 0.5f));  // pbrt-v4 tests a < 1
    EXPECT_FALSE(alpha_accepts(0.0f, 0.0f));
    EXPECT_FALSE(alpha_accepts(-1.0f, 0.0f));
    EXPECT_TRUE(alpha_accepts(0.3f, 0.29f));
    EXPECT_FALSE(alpha_accepts(0.3f, 0.31f));
    const Vec3f o{0.1f, 0.2f, 0.3f}, d{0, 0, -1};
    EXPECT_EQ(alpha_ray_hash(o, d, 1.5f), alpha_ray_hash(o, d, 1.5f));
    EXPECT_NE(alpha_ray_hash(o, d, 1.5f), alpha_ray_hash(o, d, 1.25f));
    EXPECT_NE(alpha_ray_hash(o, d, 1.5f), alpha_ray_hash(o + Vec3f{1e-6f, 0, 0}, d, 1.5f));
    // Uniform: the mean of many hashes is ½ within a 4σ bound (σ² = 1/12n).
    double sum = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) sum += alpha_ray_hash({float(i), 0, 0}, d, 1.0f);
    EXPECT_NEAR(sum / n, 0.5, 4 * std::sqrt(1.0 / 12 / n));
    EXPECT_GE(alpha_point_hash(o), 0.0f);
    EXPECT_LT(alpha_point_hash(o), 1.0f);
}

TEST(GeometryAlpha, ZeroIsInvisibleToIntersectAndOccluded) {
    // Cut-out shapes of every kind at z = 0 in front of an opaque square at z = −1.
    const TriangleMesh back = square(-1), front = square(0);
    SphereShape sphere(Transform::scale({0.5, 0.5, 0.5}), 1, false);
    DiskShape disk(Transform(), 0, 1, 0, 360, false);
    const auto patch = square_patch(0);
    const AnalyticShape* analytic[] = {&sphere, &disk, patch.get()};
    const AlphaMask zero(0.0f);
    for (int kind = 0; kind < 4; ++kind) {
        EmbreeScene s;
        s.add_mesh(back);
        const uint32_t cut = kind == 0 ? s.add_mesh(front, -1, &zero)
                                       : s.add_analytic(analytic[kind - 1], -1, &zero);
        s.commit();
        RayHit h;
        ASSERT_TRUE(s.intersect(down_at(0.1f, 0.2f), h)) << kind;
        EXPECT_NE(h.geom_id, cut) << kind;
        EXPECT_FLOAT_EQ(h.t, 3.0f) << kind;
        Ray shadow = down_at(0.1f, 0.2f);
        shadow.tmax = 2.5f;  // ends between the cut-out and the back square
        EXPECT_FALSE(s.occluded(shadow)) << kind;
        shadow.tmax = 3.5f;
        EXPECT_TRUE(s.occluded(shadow)) << kind;
    }
}

TEST(GeometryAlpha, OneChangesNoHit) {
    // A textured mask that evaluates to 1 runs the filter on every hit and must accept each one
    // unchanged (t, ids, barycentrics bit for bit).
    const TriangleMesh mesh = square(0);
    const auto patch = square_patch(0.5f);
    SphereShape sphere(Transform::translate({0.3, 0.2, 1.2}), 0.4f, false);
    const AlphaMask one([](const SurfacePoint&) { return 1.0f; });
    EmbreeScene plain, masked;
    plain.add_mesh(mesh);
    plain.add_analytic(patch.get());
    plain.add_analytic(&sphere);
    masked.add_mesh(mesh, -1, &one);
    masked.add_analytic(patch.get(), -1, &one);
    masked.add_analytic(&sphere, -1, &one);
    plain.commit();
    masked.commit();
    int hits = 0;
    for (const Ray& r : distinct_rays(2000, 5)) {
        RayHit a, b;
        const bool ha = plain.intersect(r, a), hb = masked.intersect(r, b);
        ASSERT_EQ(ha, hb);
        hits += ha;
        EXPECT_EQ(a.t, b.t);
        EXPECT_EQ(a.geom_id, b.geom_id);
        EXPECT_EQ(a.prim_id, b.prim_id);
        EXPECT_EQ(a.u, b.u);
        EXPECT_EQ(a.v, b.v);
        EXPECT_EQ(plain.occluded(r), masked.occluded(r));
    }
    EXPECT_EQ(hits, 2000);
}

TEST(GeometryAlpha, ConstantFractionAndReproducibleDecisions) {
    const TriangleMesh mesh = square(0);
    const auto patch = square_patch(0);
    const AlphaMask a03(0.3f);
    for (int kind = 0; kind < 2; ++kind) {
        EmbreeScene s;
        if (kind == 0)
            s.add_mesh(mesh, -1, &a03);
        else
            s.add_analytic(patch.get(), -1, &a03);
        s.commit();
        const auto rays = distinct_rays(20000, 11 + kind);
        int k = 0;
        for (const Ray& r : rays) {
            RayHit h1, h2;
            const bool hit = s.intersect(r, h1);
            k += hit;
            // The same ray decides the same way again, and occluded agrees with intersect.
            ASSERT_EQ(s.intersect(r, h2), hit);
            if (hit) {
                EXPECT_EQ(h1.t, h2.t);
            }
            ASSERT_EQ(s.occluded(r), hit);
        }
        expect_binomial(k, int(rays.size()), 0.3,
                        kind == 0 ? "mesh, alpha 0.3" : "patch, alpha 0.3");
    }
}

TEST(GeometryAlpha, SuccessiveCrossingsDecideIndependently) {
    // A sphere with α = 0.3: near side hit with probability 0.3, far side 0.7·0.3, miss 0.49.
    SphereShape sphere(Transform(), 1.5f, false);
    const AlphaMask a03(0.3f);
    EmbreeScene s;
    s.add_analytic(&sphere, -1, &a03);
    s.commit();
    int near = 0, far = 0, n = 0;
    for (const Ray& r : distinct_rays(20000, 21)) {
        RayHit h;
        ++n;
        if (!s.intersect(r, h)) continue;
        (h.t < 3 ? near : far) += 1;
    }
    expect_binomial(near, n, 0.3, "sphere near side");
    expect_binomial(far, n, 0.21, "sphere far side");
    // Two stacked α = 0.5 squares: a ray passes both with probability 0.25.
    const TriangleMesh a = square(0), b = square(-0.5f);
    const AlphaMask half(0.5f);
    EmbreeScene two;
    two.add_mesh(a, -1, &half);
    two.add_mesh(b, -1, &half);
    two.commit();
    int through = 0;
    const auto rays = distinct_rays(20000, 22);
    for (const Ray& r : rays) through += !two.occluded(r);
    expect_binomial(through, int(rays.size()), 0.25, "two alpha 0.5 layers");
}

TEST(GeometryAlpha, TexturedChecksCutExactlyTheZeroChecks) {
    // Expected visibility from the opaque hit's own surface point (its uv), so the mesh without
    // uv is checked against pbrt-v4's default uv as TriangleMesh defines it.
    const AlphaMask checks = checker_mask();
    const TriangleMesh with_uv = square(0), without_uv = square(0, false);
    const auto patch = square_patch(0);
    DiskShape disk(Transform(), 0, 1, 0, 360, false);
    for (int kind = 0; kind < 4; ++kind) {
        EmbreeScene plain, masked;
        const TriangleMesh* mesh = kind == 0 ? &with_uv : kind == 1 ? &without_uv : nullptr;
        const AnalyticShape* shape =
            kind == 2 ? static_cast<const AnalyticShape*>(patch.get()) : &disk;
        if (mesh) {
            plain.add_mesh(*mesh);
            masked.add_mesh(*mesh, -1, &checks);
        } else {
            plain.add_analytic(shape);
            masked.add_analytic(shape, -1, &checks);
        }
        plain.commit();
        masked.commit();
        int shown = 0, cut = 0;
        for (int i = 0; i < 40; ++i)
            for (int j = 0; j < 40; ++j) {
                const Ray r = down_at(-0.9875f + 0.05f * i, -0.9875f + 0.05f * j);
                RayHit h;
                if (!plain.intersect(r, h)) continue;
                const SurfacePoint sp =
                    mesh ? mesh->surface_at(h.prim_id, h.u, h.v) : shape->surface_at(r.o, r.d, h.t);
                const bool want = checker(sp.uv) == 1;
                RayHit hm;
                EXPECT_EQ(masked.intersect(r, hm), want) << kind << " at " << i << "," << j;
                EXPECT_EQ(masked.occluded(r), want) << kind << " at " << i << "," << j;
                (want ? shown : cut) += 1;
            }
        EXPECT_GT(shown, 100) << kind;
        EXPECT_GT(cut, 100) << kind;
    }
}

TEST(GeometryAlpha, InstancesUseTheirPrototypesMasks) {
    // A checkered square and an α = 0 sphere in a prototype, placed twice; the checks move
    // with each instance (instance-space uv), and the sphere is invisible in both.
    const AlphaMask checks = checker_mask(), zero(0.0f);
    const TriangleMesh mesh = square(0);
    SphereShape sphere(Transform::translate({0, 0, 0.5}), 0.25f, false);
    EmbreeScene s;
    const int proto = s.create_prototype();
    s.add_mesh(mesh, proto, &checks);
    s.add_analytic(&sphere, proto, &zero);
    s.commit_prototype(proto);
    s.add_instance(proto, Transform::translate({-2, 0, 0}));
    s.add_instance(proto, Transform::translate({2, 0, 0}) * Transform::scale({1, 1, 2}));
    s.commit();
    for (float cx : {-2.0f, 2.0f})
        for (int i = 0; i < 16; ++i)
            for (int j = 0; j < 16; ++j) {
                const float x = -0.9375f + 0.125f * i, y = -0.9375f + 0.125f * j;
                const bool want = checker({(x + 1) / 2, (y + 1) / 2}) == 1;
                RayHit h;
                const Ray r = down_at(cx + x, y, 3);
                EXPECT_EQ(s.intersect(r, h), want) << cx << " " << x << "," << y;
                if (want) {
                    EXPECT_FLOAT_EQ(h.t, 3.0f);  // the square, never the sphere
                }
                EXPECT_EQ(s.occluded(r), want);
            }
}

namespace {
/// Builds a scene fragment (camera and film defaults) and commits it.
BuiltScene build(const std::string& world) {
    SceneDesc d =
        parse_scene_string("WorldBegin\n" + world + "\n", "t.pbrt", {[](const std::string&) {}});
    BuildOptions o;
    o.warnings = [](const std::string&) {};
    BuiltScene b = build_scene(d, o);
    finish_scene(b, 8, 8);
    return b;
}
}  // namespace

TEST(GeometryAlpha, SceneBuilderReadsFloatAndTextureAlpha) {
    // "float alpha" 0.5 on a sphere: about half of the rays through it hit something at all.
    BuiltScene half = build(R"(Shape "sphere" "float radius" [1] "float alpha" [0.5])");
    int hits = 0;
    const auto rays = distinct_rays(4000, 31, 0.5f);  // all cross the unit sphere
    for (const Ray& r : rays) {
        SurfaceHit h;
        hits += half.scene->intersect(r, h);
    }
    expect_binomial(hits, int(rays.size()), 0.75, "sphere alpha 0.5 (near or far side)");

    // A float checkerboard texture (4×4 on uv, 1 and 0) on a square with uv, in an instance.
    BuiltScene checks =
        build(R"(Texture "checks" "float" "checkerboard" "float uscale" [4] "float vscale" [4]
  "float tex1" [1] "float tex2" [0]
ObjectBegin "sq"
Shape "trianglemesh" "point3 P" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] "integer indices" [0 1 2 0 2 3]
  "point2 uv" [0 0 1 0 1 1 0 1] "texture alpha" "checks"
ObjectEnd
ObjectInstance "sq"
Shape "sphere" "float radius" [0.2] "texture alpha" "checks")");
    int shown = 0, cut = 0;
    for (int i = 0; i < 16; ++i)
        for (int j = 0; j < 16; ++j) {
            const float x = -0.9375f + 0.125f * i, y = -0.9375f + 0.125f * j;
            if (x * x + y * y < 0.09f) continue;  // leave the sphere's shadow out
            const bool want = checker({(x + 1) / 2, (y + 1) / 2}) == 1;
            SurfaceHit h;
            EXPECT_EQ(checks.scene->intersect(down_at(x, y), h), want) << x << "," << y;
            EXPECT_EQ(checks.scene->unoccluded({x, y, 2}, {0, 0, 1}, Vec3f{x, y, -1}), !want);
            (want ? shown : cut) += 1;
        }
    EXPECT_GT(shown, 50);
    EXPECT_GT(cut, 50);

    // A constant float texture of 0 hides the shape; "float alpha" [1] is opaque.
    BuiltScene hidden = build(R"(Texture "none" "float" "constant" "float value" [0]
Shape "sphere" "texture alpha" "none")");
    SurfaceHit h;
    EXPECT_FALSE(hidden.scene->intersect(down_at(0, 0), h));
    BuiltScene opaque = build(R"(Shape "sphere" "float alpha" [1])");
    EXPECT_TRUE(opaque.scene->intersect(down_at(0, 0), h));
}

TEST(GeometryAlpha, BadAlphaTexturesAreLocatedErrors) {
    const std::string missing = scene_build_error(R"(Shape "sphere" "texture alpha" "nope")");
    EXPECT_NE(missing.find("t.pbrt:2:16"), std::string::npos) << missing;
    EXPECT_NE(missing.find("\"texture alpha\""), std::string::npos) << missing;
    EXPECT_NE(missing.find("no float texture named \"nope\""), std::string::npos) << missing;
    const std::string spectrum = scene_build_error(R"(Texture "c" "spectrum" "checkerboard"
Shape "sphere" "texture alpha" "c")");
    EXPECT_NE(spectrum.find("t.pbrt:3:16"), std::string::npos) << spectrum;
    EXPECT_NE(spectrum.find("is a spectrum texture"), std::string::npos) << spectrum;
    const std::string wrong_type = scene_build_error(R"(Shape "sphere" "rgb alpha" [0.5 0.5 0.5])");
    EXPECT_NE(wrong_type.find("t.pbrt:2:16"), std::string::npos) << wrong_type;
    EXPECT_EQ(scene_build_error(R"(Shape "sphere" "float alpha" [0.5])"), "");
}

TEST(GeometryAlpha, MaskedAreaLightsEmitOnlyWhereTheMaskKeeps) {
    // pbrt-v4: no emission where α is 0; with probability 1 − α (hash of the point) where
    // 0 < α < 1; a constant 0 makes an invisible emitter that emits everywhere and is sampled
    // as delta (no MIS). Power ignores the mask.
    const auto patch = square_patch(0);
    const SpectrumPtr le = std::make_shared<ConstantSpectrum>(2.0f);
    SampledWavelengths wl;
    wl.lambda.fill(550.0f);
    wl.pdf.fill(1.0f);
    const Vec3f ref{0.1f, 0.2f, 3};
    const auto checks = std::make_shared<AlphaMask>(checker_mask());
    DiffuseAreaLight checkered(patch.get(), le, false, checks), opaque(patch.get(), le, false);
    EXPECT_EQ(checkered.power(), opaque.power());
    int samples = 0, kept = 0;
    for (int i = 0; i < 64; ++i)
        for (int j = 0; j < 64; ++j) {
            const float u0 = (i + 0.5f) / 64, u1 = (j + 0.5f) / 64;
            LightSample ls;
            ASSERT_TRUE(opaque.sample_li(ref, u0, u1, wl, ls));
            ++samples;
            const bool want = checker({(ls.p_light.x + 1) / 2, (ls.p_light.y + 1) / 2}) == 1;
            const SurfacePoint sp = patch->point_at(u0, u1);
            LightSample lc;
            EXPECT_EQ(checkered.sample_li(ref, u0, u1, wl, lc), want);
            EXPECT_EQ(checkered.L(sp, {0, 0, 1}, wl)[0], checker(sp.uv) * 2.0f);
            EXPECT_FALSE(lc.delta);
            kept += want;
        }
    EXPECT_EQ(kept * 2, samples);

    const auto a03 = std::make_shared<AlphaMask>(0.3f);
    DiffuseAreaLight partial(patch.get(), le, false, a03);
    int emitting = 0;
    const int n = 20000;
    std::mt19937 rng(41);
    std::uniform_real_distribution<float> u(0, 1);
    for (int i = 0; i < n; ++i) {
        LightSample ls;
        emitting += partial.sample_li(ref, u(rng), u(rng), wl, ls);
    }
    expect_binomial(emitting, n, 0.3, "alpha 0.3 emitter samples");

    DiffuseAreaLight invisible(patch.get(), le, false, std::make_shared<AlphaMask>(0.0f));
    EXPECT_TRUE(invisible.is_delta());
    LightSample ls;
    ASSERT_TRUE(invisible.sample_li(ref, 0.3f, 0.6f, wl, ls));
    EXPECT_TRUE(ls.delta);
    EXPECT_EQ(ls.L[0], 2.0f);
}
