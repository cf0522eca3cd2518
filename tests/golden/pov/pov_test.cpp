// POV-Ray as an independent reference for camera, geometry and direct lighting: each scene of
// tests/golden/pov/ is exported with export_pov, rendered by `povray` 8× larger without
// anti-aliasing (an 8×8 grid per pixel, box-averaged here) and compared with Tessera's
// `direct` integrator (box filter). Thresholds and their reasons: references/README.md.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "../golden_util.h"
#include "film/exr_io.h"
#include "scene/parser.h"
#include "scene/pov_export.h"

using namespace tessera;
using namespace tessera::testing;

namespace {

constexpr int kSuper = 8;       // POV-Ray sub-pixels per pixel and axis
constexpr uint64_t kSpp = 256;  // Tessera samples per pixel

struct PovStats {
    double mean_ratio = 0;  ///< Σ Tessera / Σ POV-Ray over R, G, B of every pixel
    int interior = 0, edge = 0;
    double interior_max_rel = 0, interior_mean_rel = 0;
    double edge_max = 0;  ///< largest |Δ| / (largest sub-pixel value near the pixel)
    int worst_x = 0, worst_y = 0;
};

/// Compares Tessera's R,G,B (image t) with the box-downsampled POV-Ray image p (kSuper× larger).
/// A pixel is an edge when the POV-Ray sub-pixels of it and its 8 neighbours vary by more than
/// 10 % of their maximum: silhouettes and shadow boundaries, where Tessera's N random positions
/// and POV-Ray's 64 grid points see different coverage.
PovStats pov_stats(const ImageData& t, const ImageData& p, float pov_scale = 1) {
    const int ct[3] = {t.channel_index("R"), t.channel_index("G"), t.channel_index("B")};
    const int cp[3] = {p.channel_index("R"), p.channel_index("G"), p.channel_index("B")};
    PovStats s;
    double st = 0, sp = 0;
    for (int y = 0; y < t.height; ++y)
        for (int x = 0; x < t.width; ++x)
            for (int c = 0; c < 3; ++c) {
                double sum = 0, lo = 1e300, hi = -1e300;
                for (int j = -kSuper; j < 2 * kSuper; ++j)
                    for (int i = -kSuper; i < 2 * kSuper; ++i) {
                        const int X = std::clamp(x * kSuper + i, 0, p.width - 1);
                        const int Y = std::clamp(y * kSuper + j, 0, p.height - 1);
                        const double v = pov_scale * p.value(p.x0 + X, p.y0 + Y, cp[c]);
                        lo = std::min(lo, v);
                        hi = std::max(hi, v);
                        if (i >= 0 && j >= 0 && i < kSuper && j < kSuper) sum += v;
                    }
                const double pv = sum / (kSuper * kSuper);
                const double tv = t.value(t.x0 + x, t.y0 + y, ct[c]);
                st += tv;
                sp += pv;
                if (hi - lo > 0.1 * hi + 1e-4) {
                    ++s.edge;
                    s.edge_max = std::max(s.edge_max, std::abs(tv - pv) / hi);
                } else {
                    ++s.interior;
                    const double rel = std::abs(tv - pv) / std::max(pv, 1e-3);
                    s.interior_mean_rel += rel;
                    if (rel > s.interior_max_rel) {
                        s.interior_max_rel = rel;
                        s.worst_x = x;
                        s.worst_y = y;
                    }
                }
            }
    s.mean_ratio = st / sp;
    s.interior_mean_rel /= std::max(1, s.interior);
    return s;
}

/// Why `tessera` cannot render the scene today (a shape or material still missing), or "".
std::string unsupported_reason(const std::string& scene) {
    try {
        RenderCommandOptions o;
        o.scene = scene;
        make_render_job(o);
        return "";
    } catch (const std::exception& e) {
        return e.what();
    }
}

void check_scene(const std::string& name) {
    if (run_command("command -v povray >/dev/null") != 0) GTEST_SKIP() << "povray is not installed";
    const std::string scene = source_path("tests/golden/pov/" + name + ".pbrt");
    const std::string why = unsupported_reason(scene);
    if (!why.empty()) GTEST_SKIP() << "the renderer does not accept " << name << " yet: " << why;

    RenderCommandOptions o;
    o.scene = scene;
    o.spp = kSpp;
    o.seed = 11;
    o.threads = 2;
    o.integrator = "direct";
    o.filter = "box";
    o.spectrum = "s8v";
    const RenderRun r = render(o);
    const ImageData t = [&] {
        const std::string path = ::testing::TempDir() + "/tessera_pov_" + name + ".exr";
        write_exr(path, *r.film);
        return read_image(path);
    }();

    // POV-Ray only writes under /tmp and the working directory by default.
    const std::string dir = ::testing::TempDir();
    const std::string pov = dir + "/tessera_pov_" + name + ".pov";
    const std::string out = dir + "/tessera_pov_" + name + "_povray.exr";
    PovExportOptions po;
    po.width = r.job->width;
    po.height = r.job->height;
    {
        std::ofstream f(pov);
        f << export_pov(parse_scene_file(scene), po);
    }
    std::remove(out.c_str());
    std::string log;
    const int rc = run_command("cd " + dir + " && povray +I" + pov + " +O" + out + " +FE +W" +
                           std::to_string(kSuper * po.width) + " +H" +
                           std::to_string(kSuper * po.height) + " -D -A -J -V -GA",
                       &log);
    ASSERT_EQ(rc, 0) << log;
    const ImageData p = read_image(out);
    ASSERT_EQ(p.width, kSuper * t.width);
    ASSERT_EQ(p.height, kSuper * t.height);

    const PovStats s = pov_stats(t, p);
    std::cout << name << ": mean ratio " << s.mean_ratio << ", " << s.interior
              << " interior values "
              << "(mean |rel| " << s.interior_mean_rel << ", max " << s.interior_max_rel << " at ("
              << s.worst_x << ", " << s.worst_y << ")), " << s.edge << " edge values (max |Δ|/max "
              << s.edge_max << ")\n";
    EXPECT_NEAR(s.mean_ratio, 1.0, 0.005) << name << ": the image means differ";
    EXPECT_LT(s.interior_mean_rel, 0.015) << name;
    EXPECT_LT(s.interior_max_rel, 0.25) << name << " at (" << s.worst_x << ", " << s.worst_y << ")";
    EXPECT_LT(s.edge_max, 0.3) << name << ": an edge is misplaced";
    EXPECT_GT(s.interior, s.edge / 2) << name << ": too few interior pixels to judge";
    // The comparison must be able to fail: 2 % more light in POV-Ray is caught.
    EXPECT_GT(std::abs(pov_stats(t, p, 1.02f).mean_ratio - 1.0), 0.005);
}

}  // namespace

TEST(PovRay, SpheresPointLightsShadows) { check_scene("spheres"); }
TEST(PovRay, Quadrics) { check_scene("quadrics"); }
TEST(PovRay, TriangleMesh) { check_scene("mesh"); }
TEST(PovRay, Mirror) { check_scene("mirror"); }
