// Unbiasedness against analytic solutions: the mean over independent seeds (16 unless a test
// says otherwise) of each scene's image-mean luminance must match the closed-form value. The
// standard error is estimated from the seeds themselves, so (mean − expected)/SE follows Student's
// t with seeds − 1 degrees of freedom, not a normal: the bound is the t quantile with the
// two-sided false-alarm rate of a 3σ normal bound (p = 0.0027; 3.59 for 16 seeds, 3.03 for 256).
// The z-score and the bound are reported. Scenes and derivations: tests/golden/scenes/*.pbrt.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numeric>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "app/image_compare.h"
#include "golden_util.h"
#include "lights/image_infinite_light.h"

using namespace tessera;
using namespace tessera::testing;

namespace {

struct Estimate {
    double mean = 0, standard_error = 0;
    int seeds = 0;
};

/// Two-sided critical value of Student's t with `dof` degrees of freedom at false-alarm rate p:
/// Simpson integration of the density from 0 and bisection (|error| < 1e-6, plenty for a bound).
double student_t_critical(int dof, double p) {
    const double nu = dof;
    const double c = std::exp(std::lgamma((nu + 1) / 2) - std::lgamma(nu / 2)) / std::sqrt(nu * kPi);
    auto density = [&](double x) { return c * std::pow(1 + x * x / nu, -(nu + 1) / 2); };
    auto tail = [&](double t) {  // P(|T| > t)
        const int n = 4000;
        const double h = t / n;
        double s = density(0) + density(t);
        for (int i = 1; i < n; ++i) s += density(i * h) * (i % 2 ? 4 : 2);
        return 1 - 2 * s * h / 3;
    };
    double lo = 0, hi = 60;
    for (int i = 0; i < 60; ++i) {
        const double mid = (lo + hi) / 2;
        (tail(mid) > p ? lo : hi) = mid;
    }
    return (lo + hi) / 2;
}

/// Mean and standard error of the mean of independent replicates.
Estimate estimate(const std::vector<double>& v) {
    Estimate e;
    e.seeds = int(v.size());
    e.mean = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
    double var = 0;
    for (double x : v) var += (x - e.mean) * (x - e.mean);
    e.standard_error = std::sqrt(var / double(v.size() - 1) / double(v.size()));
    return e;
}

/// Mean and standard error (over seeds) of the film-wide mean of value channel `channel`.
Estimate over_seeds(RenderCommandOptions o, int seeds, int channel_from_xyz = 1) {
    std::vector<double> m;
    for (int s = 0; s < seeds; ++s) {
        o.seed = 1000 + uint64_t(s);
        const RenderRun r = render(o);
        m.push_back(channel_mean(*r.film, r.film->layout().xyz_channel() + channel_from_xyz));
    }
    return estimate(m);
}

/// |mean − expected| / SE below the t bound equivalent to 3σ (see the top of the file).
void expect_within_3_sigma(const Estimate& e, double expected, const char* what) {
    const double z = (e.mean - expected) / e.standard_error;
    const double bound = student_t_critical(e.seeds - 1, 0.0027);
    std::cout << what << ": mean " << e.mean << " expected " << expected << " SE "
              << e.standard_error << " z " << z << " (bound " << bound << ", " << e.seeds
              << " seeds)\n";
    EXPECT_LT(std::abs(z), bound) << what;
    EXPECT_GT(e.standard_error, 0.0) << what << ": no variance means the test measures nothing";
}

/// The stat tests' render settings for the scene file at `path`.
RenderCommandOptions stat_options(const std::string& path, uint64_t spp) {
    RenderCommandOptions o;
    o.scene = path;
    o.spp = spp;
    o.threads = 2;
    o.spectrum = "s8v";
    return o;
}

RenderCommandOptions scene(const char* name, uint64_t spp) {
    return stat_options(source_path(std::string("tests/golden/scenes/") + name), spp);
}

}  // namespace

TEST(StatBound, StudentTCriticalValuesMatchPublishedTables) {
    // Two-sided quantiles from standard t tables.
    EXPECT_NEAR(student_t_critical(15, 0.001), 4.073, 2e-3);
    EXPECT_NEAR(student_t_critical(10, 0.01), 3.169, 2e-3);
    EXPECT_NEAR(student_t_critical(63, 0.05), 1.998, 2e-3);
    EXPECT_NEAR(student_t_critical(100000, 0.0027), 3.000, 2e-3);  // → the normal's 3σ
}

TEST(Analytic, SphereInteriorRadianceIsOne) {
    // ρ = ½ sphere, point light of intensity π at the centre: L = 1 (luminance), all depths.
    expect_within_3_sigma(over_seeds(scene("sphere-interior.pbrt", 8), 16), 1.0, "sphere interior");
}

TEST(Analytic, SphereInteriorTruncatedDepth) {
    // With maxdepth N only N bounces are summed: Y = 1 − 2^−N.
    RenderCommandOptions o = scene("sphere-interior.pbrt", 8);
    o.max_depth = 3;
    expect_within_3_sigma(over_seeds(o, 16), 1.0 - 1.0 / 8, "sphere interior, maxdepth 3");
}

TEST(Analytic, WhiteFurnaceAreaEmitter) {
    expect_within_3_sigma(over_seeds(scene("white-furnace-area.pbrt", 8), 16), 1.0,
                          "white furnace (area emitter)");
}

TEST(Analytic, WhiteFurnaceInfiniteLight) {
    expect_within_3_sigma(over_seeds(scene("white-furnace.pbrt", 8), 16), 1.0,
                          "white furnace (infinite light)");
}

TEST(Analytic, DirectIntegratorPointLightOnPlane) {
    // Centre pixel of direct-plane.pbrt: Y = 0.0397876172 (derivation in the scene file).
    RenderCommandOptions o = scene("direct-plane.pbrt", 16);
    o.pixel = "16,16";
    expect_within_3_sigma(over_seeds(o, 16), 0.0397876172, "direct, point light over plane");
}

TEST(Analytic, SpectralBandsMatchFlatRadiance) {
    // The white furnace's radiance is flat: 1/Σȳ = 0.0093583085 W·m⁻²·sr⁻¹·nm⁻¹ in every band.
    RenderCommandOptions o = scene("white-furnace-area.pbrt", 8);
    std::vector<double> m;
    for (int band : {0, 3, 7}) {
        std::vector<double> v;
        for (int s = 0; s < 16; ++s) {
            o.seed = 2000 + uint64_t(s);
            v.push_back(channel_mean(*render(o).film, band));
        }
        expect_within_3_sigma(estimate(v), 0.0093583085, "flat band radiance");
    }
}

namespace {
/// Per-channel mean and standard error over seeds of the film-wide mean linear sRGB.
std::array<Estimate, 3> rgb_over_seeds(RenderCommandOptions o, int seeds) {
    std::array<std::vector<double>, 3> m;
    for (int s = 0; s < seeds; ++s) {
        o.seed = 3000 + uint64_t(s);
        const RenderRun r = render(o);
        const IntRect& reg = r.film->region();
        Vec3d sum{0, 0, 0};
        for (int y = reg.y0; y < reg.y1; ++y)
            for (int x = reg.x0; x < reg.x1; ++x) sum += r.film->pixel_rgb(x, y);
        sum = sum * (1.0 / (double(reg.width()) * reg.height()));
        for (int c = 0; c < 3; ++c) m[size_t(c)].push_back(sum[c]);
    }
    return {estimate(m[0]), estimate(m[1]), estimate(m[2])};
}
}  // namespace

TEST(PbrtProbe, DistantLightIlluminanceAndBlackbody) {
    // pbrt-v4 semantics: blackbody normalised to unit luminance, illuminance scales it.
    const auto e = rgb_over_seeds(scene("pbrt-probe-distant.pbrt", 16), 16);
    const double want[3] = {0.54634, 0.46361, 0.41180};
    for (int c = 0; c < 3; ++c) expect_within_3_sigma(e[size_t(c)], want[c], "distant probe rgb");
}

TEST(PbrtProbe, PointLightPowerAndBlackbody) {
    const auto e = rgb_over_seeds(scene("pbrt-probe-point.pbrt", 16), 16);
    const double want[3] = {0.041508, 0.039136, 0.041190};
    for (int c = 0; c < 3; ++c) expect_within_3_sigma(e[size_t(c)], want[c], "point probe rgb");
}

TEST(Furnace, SmoothDielectricSphereNeitherGainsNorLoses) {
    expect_within_3_sigma(over_seeds(scene("furnace-dielectric.pbrt", 8), 16), 1.0,
                          "white furnace (smooth dielectric)");
}

TEST(Furnace, RoughWhiteConductorNeverGains) {
    const Estimate e = over_seeds(scene("furnace-conductor.pbrt", 8), 16);
    const double z = (e.mean - 1.0) / e.standard_error;
    std::cout << "white furnace (rough white conductor): mean " << e.mean << " SE "
              << e.standard_error << " z vs 1: " << z << "\n";
    EXPECT_LT(z, 3.0) << "energy gain";
    // Single-scattering albedo 0.933 at normal incidence (less at grazing angles), and a quarter
    // of the image sees the environment (1): the image mean must lie well above 0.85.
    EXPECT_GT(e.mean, 0.85) << "more loss than single-scattering GGX at alpha 0.224 explains";
}

namespace {
/// Writes an n×n equal-area octahedral environment map whose texel value is f(direction) and a
/// scene that uses it; returns the scene path.
std::string environment_scene(const std::string& name, int n,
                              const std::function<float(const Vec3f&)>& f,
                              const std::string& world) {
    const std::string dir = ::testing::TempDir() + "/tessera_env_" + name + "_" +
                            std::to_string(getpid());
    std::filesystem::create_directories(dir);
    ImageData img;
    img.width = img.height = n;
    img.channels = {"R", "G", "B"};
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const float v = f(equal_area_square_to_sphere((x + 0.5f) / n, (y + 0.5f) / n));
            for (int c = 0; c < 3; ++c) img.pixels.push_back(v);
        }
    write_image_exr(dir + "/env.exr", img);
    std::ofstream(dir + "/scene.pbrt") << world;
    return dir + "/scene.pbrt";
}

/// A ρ = ½ plane facing +z, seen from above at maxdepth 1 (direct light only), under the n×n
/// map f; `light_params` are appended to its LightSource directive.
RenderCommandOptions plane_under_map(const std::string& name, int n,
                                     const std::function<float(const Vec3f&)>& f,
                                     const std::string& light_params = "") {
    return stat_options(environment_scene(name, n, f, R"(
LookAt 0 0 1  0 0 0  0 1 0
Camera "perspective" "float fov" [20]
Film "rgb" "integer xresolution" [16] "integer yresolution" [16]
PixelFilter "box"
Integrator "path" "integer maxdepth" [1]
WorldBegin
LightSource "infinite" "string filename" "env.exr" )" + light_params + R"(
Material "diffuse" "spectrum reflectance" [360 0.5 830 0.5]
Shape "trianglemesh" "point3 P" [-10 -10 0  10 -10 0  10 10 0  -10 10 0] "integer indices" [0 1 2  0 2 3]
)"), 8);
}
}  // namespace

// 256 seeds: with 16 seeds this test once read 0.9963 ± 0.0010 (t = −3.9, a 1-in-700 draw of
// seeds 1000–1015); 4096 seeds give 1.00000 ± 0.00008 (MIS) and the light-sampling-only estimator
// agrees, so the estimator is unbiased and only the replicate count was too small. 256 seeds
// resolve a bias of 0.1 %.
TEST(Environment, ConstantMapFurnaceIsOne) {
    // An albedo-1 sphere inside a constant environment map of rgb (1,1,1): luminance 1 everywhere,
    // with the map both importance-sampled by NEE and hit by BSDF rays (MIS).
    const RenderCommandOptions o = stat_options(environment_scene("const", 32, [](const Vec3f&) { return 1.0f; }, R"(
LookAt 0 0 -4  0 0 0  0 1 0
Camera "perspective" "float fov" [30]
Film "rgb" "integer xresolution" [16] "integer yresolution" [16]
PixelFilter "box"
Integrator "path" "integer maxdepth" [100]
WorldBegin
LightSource "infinite" "string filename" "env.exr"
Material "diffuse" "spectrum reflectance" [360 1 830 1]
Shape "sphere" "float radius" [1]
)"), 8);
    expect_within_3_sigma(over_seeds(o, 256), 1.0, "environment map furnace");
}

TEST(Environment, HalfBrightMapLightsAPlaneByItsUpperHemisphere) {
    // Map = 2 on the upper hemisphere (z > 0), 0 below; a ρ = ½ plane facing +z reflects
    // L = ρ/π ∫ L cos dω = ½ · 2 = 1 in luminance. Half the map is black, so importance sampling
    // and its pdf must be right for the estimate to be unbiased.
    const auto o = plane_under_map("half", 128, [](const Vec3f& d) { return d.z > 0 ? 2.0f : 0.0f; });
    expect_within_3_sigma(over_seeds(o, 16), 1.0, "half-bright environment on a plane");
}

TEST(Environment, IlluminanceScalesTheMapToTheGivenValue) {
    // "float illuminance" [3] on a map that is bright near the zenith and dim elsewhere: an
    // upward ρ = ½ plane then reflects L = ρ·E/π = 1.5/π in luminance whatever the map's shape.
    const auto o = plane_under_map("illum", 64, [](const Vec3f& d) { return d.z > 0.8f ? 7.0f : 0.3f; },
                                   R"("float illuminance" [3])");
    expect_within_3_sigma(over_seeds(o, 16), 1.5 / kPi, "environment map with illuminance 3");
}

TEST(Furnace, WhiteCoatedDiffuseNeverGains) {
    // One-sided: only a gain beyond the t bound fails; the loss has its own floor below.
    const Estimate e = over_seeds(scene("furnace-coateddiffuse.pbrt", 8), 16);
    const double gain_bound = 1.0 + student_t_critical(e.seeds - 1, 0.0027) * e.standard_error;
    std::cout << "white furnace (coateddiffuse, white base): mean " << e.mean << " SE "
              << e.standard_error << ", no-gain bound " << gain_bound << "\n";
    EXPECT_GT(e.standard_error, 0.0) << "no variance means the test measures nothing";
    EXPECT_LT(e.mean, gain_bound) << "energy gain";
    // The walk's truncation and the slab's absorption lose ~10 % on the ~78 % of the image the
    // sphere covers (0.906 measured; the scene file explains the budget).
    EXPECT_GT(e.mean, 0.87) << "more loss than truncation at maxdepth 10 and the slab explain";
}

TEST(Analytic, FilmBorderEdgePixelsSeeBeyondTheFrame) {
    // tests/golden/scenes/film-border.pbrt: an emitter of luminance 1 covers everything just left
    // of the frame. The left column is the filter integral over the part of its support outside
    // the image; the rest is exactly 0. Midpoint rule for the truncated Gaussian (r 1.5, σ 0.5).
    const double sigma = 0.5, radius = 1.5;
    auto g = [&](double d) { return std::exp(-d * d / (2 * sigma * sigma)); };
    auto integral = [&](double a, double b) {
        const int n = 100000;
        double s = 0;
        for (int i = 0; i < n; ++i) s += std::max(0.0, g(a + (i + 0.5) * (b - a) / n) - g(radius));
        return s * (b - a) / n;
    };
    const double expected = integral(-radius, -0.5) / integral(-radius, radius);
    EXPECT_NEAR(expected, 0.152921, 1e-6);
    RenderCommandOptions o = scene("film-border.pbrt", 64);
    o.crop = "0,0,1,16";
    expect_within_3_sigma(over_seeds(o, 16), expected, "film border, left column");
    o.crop = "1,0,16,16";
    const RenderRun rest = render(o);
    EXPECT_EQ(channel_mean(*rest.film, rest.film->layout().xyz_channel() + 1), 0.0);
}

// Sub-pixel geometry (issue #10's 128x128 direct-lighting comparison against pbrt-v4 saw block
// differences at a plane's far edge and at sphere outlines): edges at known pixel fractions, a
// sphere's outline, and a plane seen and lit at grazing angles, each against its closed form.
TEST(Analytic, EmitterEdgesCoverTheirExactPixelFractions) {
    // tests/golden/scenes/subpixel-edges.pbrt: the edges sit at raster x 8.3 and 23.75, y 5.6
    // and 20.2, so those columns/rows read their covered fractions and the interior 1.
    struct Region {
        const char* crop;
        double expected;
        const char* what;
    };
    const Region regions[] = {{"8,6,9,20", 0.7, "left edge, column 8 (covered 0.70)"},
                              {"23,6,24,20", 0.75, "right edge, column 23 (covered 0.75)"},
                              {"9,5,23,6", 0.4, "top edge, row 5 (covered 0.40)"},
                              {"9,20,23,21", 0.2, "bottom edge, row 20 (covered 0.20)"},
                              {"9,6,23,20", 1.0, "interior"}};
    for (const Region& r : regions) {
        RenderCommandOptions o = scene("subpixel-edges.pbrt", 64);
        o.crop = r.crop;
        expect_within_3_sigma(over_seeds(o, 16), r.expected, r.what);
    }
    RenderCommandOptions o = scene("subpixel-edges.pbrt", 64);
    o.crop = "0,0,8,32";  // left of the edge's pixel: nothing
    const RenderRun outside = render(o);
    EXPECT_EQ(channel_mean(*outside.film, outside.film->layout().xyz_channel() + 1), 0.0);
}

TEST(Analytic, SphereOutlineCoversItsDiskArea) {
    // tests/golden/scenes/sphere-silhouette.pbrt: an emitting sphere seen orthographically is a
    // disk of radius 9.6 pixels; with the box filter the image sums to its area. The outline
    // ring alone (pixels the circle crosses) carries ~60 px of the 289.5, so a loss of grazing
    // hits shows here at the 0.1 % level.
    const double expected = kPi * 9.6 * 9.6 / (32.0 * 32.0);
    EXPECT_NEAR(expected, 0.282743, 1e-6);
    expect_within_3_sigma(over_seeds(scene("sphere-silhouette.pbrt", 64), 16), expected,
                          "sphere outline, image mean");
}

TEST(Analytic, GrazingPlaneKeepsItsRadianceAndItsFarEdge) {
    // tests/golden/scenes/grazing-plane.pbrt: the plane's radiance is 0.25 everywhere it is seen
    // (rows 17-31; the camera rays of row 17 meet it at well under a degree), its far edge covers
    // row 16 by 1 - 0.2198 = 0.7802, and nothing is above it.
    const double edge = 16.0 * (1.0 + (0.1 / 20.0) / std::tan(20.0 * kPi / 180.0));
    EXPECT_NEAR(edge, 16.2198, 1e-4);
    RenderCommandOptions o = scene("grazing-plane.pbrt", 64);
    o.crop = "0,17,32,20";
    o.spp = 256;  // 3 rows: more samples than the other regions for the same standard error
    expect_within_3_sigma(over_seeds(o, 32), 0.25, "grazing rows 17-19");
    o.spp = 64;
    o.crop = "0,20,32,32";
    expect_within_3_sigma(over_seeds(o, 16), 0.25, "rows 20-31");
    o.crop = "0,16,32,17";
    expect_within_3_sigma(over_seeds(o, 16), 0.25 * (17.0 - edge), "far edge, row 16");
    o.crop = "0,0,32,16";
    const RenderRun sky = render(o);
    EXPECT_EQ(channel_mean(*sky.film, sky.film->layout().xyz_channel() + 1), 0.0);
}

// Alpha cut-outs (pbrt-v4 "alpha"; derivations in tests/golden/scenes/alpha-*.pbrt).
TEST(Alpha, BlackPlaneWithAlpha03TransmitsSeventyPercentOfAnEmitter) {
    expect_within_3_sigma(over_seeds(scene("alpha-transmission.pbrt", 16), 16), 0.7,
                          "alpha 0.3 black plane before an emitter");
}

TEST(Alpha, LitPlaneWithAlpha03AddsThirtyPercentOfItsReflection) {
    // 0.7 of the sky through the holes plus 0.3 of the plane's own ρ·1 = 0.5.
    expect_within_3_sigma(over_seeds(scene("alpha-sky.pbrt", 16), 16), 0.7 + 0.3 * 0.5,
                          "alpha 0.3 diffuse plane under a sky");
}

TEST(Alpha, InvisibleEmitterStillLightsThePlane) {
    // An α = 0 disk light (R 2, h 1) over a ρ = ½ plane, seen through: ρ·E/π at the centre
    // pixel, 0.5 · R²/(h² + R²) = 0.4 less 3.7e-6 for the pixel's footprint.
    RenderCommandOptions o = scene("alpha-invisible-emitter.pbrt", 2048);
    o.pixel = "16,16";
    expect_within_3_sigma(over_seeds(o, 16), 0.3999963, "invisible (alpha 0) disk emitter");
}

TEST(Alpha, HalfTransparentEmitterAppearsAlphaSquaredBright) {
    // pbrt-v4 masks the hit (hash of the ray) and the emission (hash of the point): 0.5².
    expect_within_3_sigma(over_seeds(scene("alpha-emitter.pbrt", 16), 16), 0.25,
                          "alpha 0.5 emitter seen directly");
}
