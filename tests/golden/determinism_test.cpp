// The determinism claim on real scenes: the film is bitwise identical across thread counts, tile
// sizes, tile multipliers, both samplers, both render-queue kinds and repeated runs; crops and
// single pixels reproduce the full render's pixels; sample ranges merge exactly; constant scenes
// read back exactly constant; alpha cut-outs decide alike whatever the threads and tiles, and
// so do texture footprints (ray differentials).
#include <gtest/gtest.h>

#include "film/exr_io.h"
#include "golden_util.h"

using namespace tessera;
using namespace tessera::testing;

namespace {

RenderCommandOptions cornell(int threads, int tile, double mult, const std::string& sampler) {
    RenderCommandOptions o;
    o.scene = source_path("references/scenes/cornell-box/cornell-box.pbrt");
    o.resolution = "40x40";
    o.spp = 5;  // not a power of two: the last epoch is cut
    o.seed = 7;
    o.spectrum = "s8v";
    return with_sampler(o, {threads, tile, mult, sampler});
}

// Every value of threads {1,2,3,8} × tile {4,8,32} × multiplier {1,1.5,3} × sampler appears.
const std::vector<SamplerConfig> kMatrix = {
    {1, 32, 1.5, "tiled"},     {2, 4, 1.0, "tiled"},      {3, 8, 3.0, "tiled"},
    {8, 32, 1.5, "tiled"},     {8, 4, 3.0, "tiled"},      {3, 32, 1.0, "tiled"},
    {2, 8, 1.5, "stochastic"}, {3, 4, 1.0, "stochastic"}, {1, 32, 3.0, "stochastic"},
    {8, 8, 1.5, "stochastic"},
};

}  // namespace

TEST(Determinism, MatrixGaussianFilterOneHash) {
    const RenderRun ref = expect_one_film(cornell(1, 32, 1.5, "tiled"), {1, 32, 1.5, "tiled"},
                                          kMatrix);
    ASSERT_GT(ref.job->splatter->radius(), 0.5f);  // gaussian 1.5: splats cross windows
}

// --render-queues per-thread (thesis 5.2) hands tasks out differently, never the picture:
// threads {1,2,3,8} × tile {4,8,32}, multipliers {1,1.5,3} spread over them, one hash with the
// shared queue's.
TEST(Determinism, PerThreadQueuesMatrixGivesTheSharedHash) {
    RenderCommandOptions shared = cornell(2, 8, 1.5, "tiled");
    shared.render_queues = "shared";
    const RenderRun ref = render(shared);
    ASSERT_EQ(ref.stats.render_queues, "shared");
    const std::string ref_hash = film_hash_hex(*ref.film);
    const double mults[] = {1.0, 1.5, 3.0};
    int k = 0;
    for (int threads : {1, 2, 3, 8}) {
        for (int tile : {4, 8, 32}) {
            RenderCommandOptions o = cornell(threads, tile, mults[k++ % 3], "tiled");
            o.render_queues = "per-thread";
            const RenderRun r = render(o);
            EXPECT_EQ(r.stats.render_queues, "per-thread");
            EXPECT_EQ(film_hash_hex(*r.film), ref_hash)
                << threads << " threads, tile " << tile << ", multiplier " << o.tile_multiplier;
            EXPECT_EQ(r.film->accum().data(), ref.film->accum().data());
        }
    }
}

TEST(Determinism, MatrixMitchellNegativeLobes) {
    auto with_mitchell = [](RenderCommandOptions o) {
        o.filter = "mitchell";
        o.filter_radius = 2.0f;
        return o;
    };
    const RenderRun a = render(with_mitchell(cornell(1, 8, 1.0, "tiled")));
    const RenderRun b = render(with_mitchell(cornell(3, 4, 3.0, "tiled")));
    const RenderRun c = render(with_mitchell(cornell(2, 32, 1.5, "stochastic")));
    EXPECT_EQ(a.film->accum().data(), b.film->accum().data());
    EXPECT_EQ(a.film->accum().data(), c.film->accum().data());
}

TEST(Determinism, RepeatedRunsIdentical) {
    const RenderRun a = render(cornell(2, 8, 1.5, "tiled"));
    const RenderRun b = render(cornell(2, 8, 1.5, "tiled"));
    EXPECT_EQ(a.film->accum().data(), b.film->accum().data());
}

TEST(Determinism, SeedChangesTheImage) {
    RenderCommandOptions o = cornell(2, 8, 1.5, "tiled");
    const RenderRun a = render(o);
    o.seed = 8;
    const RenderRun b = render(o);
    EXPECT_NE(a.film->accum().data(), b.film->accum().data());
}

TEST(Determinism, CropReproducesFullRender) {
    const RenderRun full = render(cornell(2, 8, 1.5, "tiled"));
    RenderCommandOptions o = cornell(3, 4, 1.0, "tiled");
    o.crop = "5,7,23,31";
    const RenderRun crop = render(o);
    EXPECT_EQ(crop.film->region(), (IntRect{5, 7, 23, 31}));
    expect_region_matches(*crop.film, *full.film);
    o.crop = "0,0,3,40";  // touching the image border
    expect_region_matches(*render(o).film, *full.film);
}

TEST(Determinism, PixelReproducesFullRender) {
    const RenderRun full = render(cornell(2, 8, 1.5, "tiled"));
    for (const char* px : {"0,0", "17,22", "39,39"}) {
        RenderCommandOptions o = cornell(1, 32, 1.5, "tiled");
        o.pixel = px;
        const RenderRun one = render(o);
        EXPECT_EQ(one.film->region().width(), 1);
        expect_region_matches(*one.film, *full.film);
    }
}

TEST(Determinism, SampleRangesMergeExactly) {
    RenderCommandOptions o = cornell(2, 8, 1.5, "tiled");
    o.spp = 7;
    const RenderRun whole = render(o);
    o.sample_range = "0:3";
    const RenderRun a = render(o);
    o.sample_range = "3:7";
    o.threads = 3;
    o.tile_size = 4;
    const RenderRun b = render(o);
    Film merged = *a.film;
    b.film->accum().merge_into(merged.accum());
    EXPECT_EQ(merged.accum().data(), whole.film->accum().data());
    EXPECT_NE(a.film->accum().data(), whole.film->accum().data());
}

TEST(Splatting, ConstantSceneReadsBackExactlyConstantForEveryFilter) {
    for (const char* f : {"box", "tent", "gaussian", "mitchell"}) {
        RenderCommandOptions o;
        o.scene = source_path("tests/golden/scenes/constant-albedo.pbrt");
        o.integrator = "albedo";
        o.filter = f;
        o.threads = 2;
        o.tile_size = 8;
        const RenderRun r = render(o);
        const FilmReadout ro = film_readout(*r.film);
        ASSERT_EQ(ro.channels[0], "R");
        const float v0 = ro.pixels[0];
        EXPECT_NEAR(v0, 0.5f, 1e-6f) << f;
        const size_t nc = ro.channels.size();
        for (size_t i = 0; i < ro.pixels.size(); i += nc)
            for (size_t c = 0; c < 3; ++c)
                ASSERT_EQ(ro.pixels[i + c], v0) << f << " pixel " << i / nc << " channel " << c;
    }
}

TEST(CornellBox, RedWallLeftGreenWallRight) {
    RenderCommandOptions o = cornell(2, 8, 1.5, "tiled");
    o.spp = 4;
    const RenderRun r = render(o);
    const Film& f = *r.film;
    double left_r = 0, left_g = 0, right_r = 0, right_g = 0;
    for (int y = 10; y < 30; ++y)
        for (int x = 0; x < 5; ++x) {
            const Vec3d a = f.pixel_rgb(x + 1, y), b = f.pixel_rgb(38 - x, y);
            left_r += a.x;
            left_g += a.y;
            right_r += b.x;
            right_g += b.y;
        }
    EXPECT_GT(left_r, 2 * left_g);
    EXPECT_GT(right_g, 1.3 * right_r);  // the reddish lamp lifts R on the green wall
}

TEST(Determinism, AlphaCutoutsIndependentOfThreadsAndTiles) {
    // Every cut-out decision (textured, constant, instanced, on an emitter) hashes the ray or the
    // point, never a per-thread state: one hash for 1 and 2 threads and tile sizes 32 and 8.
    auto alpha = [](int threads, int tile) {
        RenderCommandOptions o;
        o.scene = source_path("tests/golden/scenes/alpha-cutouts.pbrt");
        o.spp = 3;
        o.seed = 5;
        o.spectrum = "s8v";
        o.threads = threads;
        o.tile_size = tile;
        return o;
    };
    const RenderRun ref = render(alpha(1, 32));
    const std::string ref_hash = film_hash_hex(*ref.film);
    const std::pair<int, int> configs[] = {{2, 32}, {1, 8}, {2, 8}};
    for (const auto& [threads, tile] : configs) {
        const RenderRun r = render(alpha(threads, tile));
        EXPECT_EQ(film_hash_hex(*r.film), ref_hash) << threads << " threads, tile " << tile;
        EXPECT_EQ(r.film->accum().data(), ref.film->accum().data());
    }
}

TEST(Determinism, TextureFootprintsIndependentOfThreadsTilesAndCrops) {
    // MIP-mapped image textures seen directly, in a mirror and through glass (ray differentials
    // bent by specular bounces, the camera's approximation after diffuse ones), a filtered
    // checkerboard and a footprint-stepped bump map: one film whatever the threads, tiles,
    // multiplier and sampler, and a crop that holds the full render's sums.
    RenderCommandOptions o;
    o.scene = source_path("tests/golden/scenes/mip-textures.pbrt");
    o.spp = 3;
    o.seed = 9;
    o.spectrum = "s8v";
    const RenderRun ref = expect_one_film(
        o, {1, 32, 1.5, "tiled"}, {{2, 32, 1.5, "tiled"}, {2, 8, 1.0, "tiled"}, {2, 4, 3.0, "stochastic"}});
    o.crop = "5,7,29,23";
    expect_region_matches(*render(with_sampler(o, {2, 8, 1.5, "tiled"})).film, *ref.film);
}
