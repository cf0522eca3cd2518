// Image samplers: tile geometry, and determinism — the film's fixed-point sums must equal a
// serial reference bit for bit across thread counts, tile sizes, multipliers, both samplers,
// sample-range splits, crops and early stops; non-finite samples are dropped deterministically.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <set>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "core/rng.h"
#include "film/film.h"
#include "film/filter.h"
#include "film/splatter.h"
#include "render/image_sampler.h"

namespace tessera {
namespace {

constexpr int kWidth = 37;
constexpr int kHeight = 29;
// Pixels up to kPad outside the image are sampled too (the filter border, at most 2 here); the
// per-pixel counters cover the image grown by kPad.
constexpr int kPad = 4;
constexpr size_t kPadded = size_t(kWidth + 2 * kPad) * (kHeight + 2 * kPad);
// Sampled pixels of a full render with TestScene's filter (mitchell, radius 2: border 2).
constexpr uint64_t kSampledPixels = uint64_t(kWidth + 4) * (kHeight + 4);
size_t padded_index(int x, int y) { return size_t(y + kPad) * (kWidth + 2 * kPad) + size_t(x + kPad); }

/// A pure, thread-safe stand-in for an integrator: a hash of (x, y, s) gives a jittered position
/// inside the pixel, four wavelengths and a pseudo-random spectrum. Optionally poisons chosen
/// samples with NaN, throws at one, or counts evaluations per pixel.
class HashSource : public SampleSource {
  public:
    explicit HashSource(uint64_t seed = 7) : seed_(seed) {}

    void evaluate(int x, int y, uint64_t s, FilmSample& out) const override {
        const SampleStream rs(seed_, uint32_t(x), uint32_t(y), s);
        out.px = float(x) + rs.get(0u);
        out.py = float(y) + rs.get(1u);
        for (int i = 0; i < kSpectrumSamples; ++i) {
            out.wl.lambda[i] = 380.0f + 320.0f * rs.get(uint32_t(2 + i));
            out.wl.pdf[i] = 1.0f / 320.0f;
            out.L[i] = 3.0f * rs.get(uint32_t(6 + i));
        }
        out.aov = {rs.get(10u), rs.get(11u), rs.get(12u)};
        if (nan_at.count({x, y, s})) out.L[1] = std::numeric_limits<float>::quiet_NaN();
        if (throw_at && *throw_at == std::make_tuple(x, y, s)) throw std::runtime_error("boom");
        if (counts) counts[padded_index(x, y)].fetch_add(1, std::memory_order_relaxed);
    }

    std::set<std::tuple<int, int, uint64_t>> nan_at;
    std::unique_ptr<std::tuple<int, int, uint64_t>> throw_at;
    std::unique_ptr<std::atomic<uint64_t>[]> counts;

  private:
    uint64_t seed_;
};

struct TestScene {
    FilmLayout layout;  // default: spectral s8v (8 bands + XYZ + weight)
    std::unique_ptr<Filter> filter = make_filter("mitchell");  // negative lobes, border 2
    Splatter splatter{layout, *filter, IntRect{0, 0, kWidth, kHeight}};
    Film film(const IntRect& region = {0, 0, kWidth, kHeight}) const {
        return Film(layout, kWidth, kHeight, region);
    }
};

/// Serial reference: every pixel of the image and of the filter border around it (pbrt-v4's
/// film plane) renders samples [begin(x,y), end(x,y)) into one buffer covering the image plus
/// the border, merged into a film of `region`. Shares no code with the samplers' windows,
/// tiles, schedules or sample-pixel computation.
Film reference(const TestScene& su, const SampleSource& src, const IntRect& region,
               const std::function<uint64_t(int, int)>& begin,
               const std::function<uint64_t(int, int)>& end) {
    Film film = su.film(region);
    const int b = su.splatter.border();
    AccumBuffer buf(IntRect{0, 0, kWidth, kHeight}.expanded(b), su.layout.channels());
    for (int y = -b; y < kHeight + b; ++y) {
        for (int x = -b; x < kWidth + b; ++x) {
            for (uint64_t s = begin(x, y); s < end(x, y); ++s) {
                FilmSample fs;
                src.evaluate(x, y, s, fs);
                if (fs.L.has_non_finite()) continue;
                su.splatter.splat(fs, buf);
            }
        }
    }
    buf.merge_into(film.accum());
    return film;
}

Film reference(const TestScene& su, const SampleSource& src, uint64_t b, uint64_t e,
               const IntRect& region = {0, 0, kWidth, kHeight}) {
    return reference(
        su, src, region, [b](int, int) { return b; }, [e](int, int) { return e; });
}

::testing::AssertionResult same_sums(const Film& a, const Film& b) {
    if (!(a.region() == b.region())) return ::testing::AssertionFailure() << "regions differ";
    const auto& da = a.accum().data();
    const auto& db = b.accum().data();
    if (da.size() != db.size()) return ::testing::AssertionFailure() << "sizes differ";
    for (size_t i = 0; i < da.size(); ++i) {
        if (da[i] != db[i]) {
            return ::testing::AssertionFailure()
                   << "first difference at index " << i << ": " << da[i] << " vs " << db[i];
        }
    }
    return ::testing::AssertionSuccess();
}

SamplerOptions tiled(int threads, int tile, double mult, uint64_t b, uint64_t e) {
    SamplerOptions o;
    o.kind = SamplerOptions::Kind::kTiled;
    o.threads = threads;
    o.tile_size = tile;
    o.tile_multiplier = mult;
    o.sample_begin = b;
    o.sample_end = e;
    return o;
}

SamplerOptions stochastic(int threads, uint64_t b, uint64_t e) {
    SamplerOptions o = tiled(threads, 32, 1.5, b, e);
    o.kind = SamplerOptions::Kind::kStochastic;
    return o;
}

TEST(SamplerGeometry, TileCountIsCeilOfThreadsTimesMultiplier) {
    EXPECT_EQ(tile_count(1, 1.0), 1);
    EXPECT_EQ(tile_count(1, 1.5), 2);
    EXPECT_EQ(tile_count(2, 1.5), 3);
    EXPECT_EQ(tile_count(3, 1.5), 5);
    EXPECT_EQ(tile_count(8, 1.5), 12);
    EXPECT_EQ(tile_count(3, 3.0), 9);
    EXPECT_EQ(tile_count(10, 1.1), 11);  // 11.000000000000002 in doubles
    EXPECT_EQ(tile_count(7, 0.1), 1);
}

TEST(SamplerGeometry, WindowsCoverTheAreaOnceInScanOrder) {
    const IntRect area{3, 2, 40, 30};
    const auto windows = make_windows(area, 8);
    ASSERT_EQ(windows.size(), 20u);  // ceil(37/8) × ceil(28/8)
    EXPECT_EQ(windows.front(), (IntRect{3, 2, 11, 10}));
    EXPECT_EQ(windows[1], (IntRect{11, 2, 19, 10}));
    EXPECT_EQ(windows[5], (IntRect{3, 10, 11, 18}));
    EXPECT_EQ(windows.back(), (IntRect{35, 26, 40, 30}));
    std::vector<int> cover(size_t(area.width() * area.height()), 0);
    for (const IntRect& w : windows) {
        for (int y = w.y0; y < w.y1; ++y)
            for (int x = w.x0; x < w.x1; ++x) ++cover[size_t((y - 2) * 37 + (x - 3))];
    }
    for (int c : cover) EXPECT_EQ(c, 1);
}

TEST(SamplerGeometry, SamplePixelsAreRegionPlusBorderClippedToImagePlusBorder) {
    const IntRect image{0, 0, kWidth, kHeight};
    EXPECT_EQ(sample_pixels_for({5, 4, 21, 17}, image, 2), (IntRect{3, 2, 23, 19}));
    // pbrt-v4's film plane: pixels within the filter border outside the image are sampled too.
    EXPECT_EQ(sample_pixels_for({1, 0, kWidth, kHeight}, image, 3),
              (IntRect{-2, -3, kWidth + 3, kHeight + 3}));
    EXPECT_EQ(sample_pixels_for(image, image, 2), image.expanded(2));
    EXPECT_EQ(sample_pixels_for({10, 10, 11, 11}, image, 0), (IntRect{10, 10, 11, 11}));
    EXPECT_TRUE(sample_pixels_for({}, image, 2).empty());
}

TEST(SamplerGeometry, StatsReportSplatterBorderTilesAndTileMemory) {
    TestScene su;
    HashSource src;
    for (auto [threads, mult] : {std::pair{3, 1.5}, std::pair{2, 3.0}, std::pair{4, 1.0}}) {
        Film film = su.film();
        ImageSampler sampler;
        const SamplerStats st = sampler.run(src, su.splatter, film, tiled(threads, 8, mult, 0, 1));
        const int b = su.splatter.border();
        EXPECT_EQ(b, filter_border(su.filter->radius()));
        EXPECT_EQ(st.border, b);
        EXPECT_EQ(st.tiles, tile_count(threads, mult));
        EXPECT_EQ(st.threads, threads);
        EXPECT_EQ(st.windows, 6 * 5);  // 37×29 + border 2 = 41×33 in 8-pixel windows
        const uint64_t one_tile = uint64_t(8 + 2 * b) * (8 + 2 * b) * su.layout.channels() * 8;
        EXPECT_GE(st.tile_bytes, uint64_t(st.tiles) * one_tile);
        EXPECT_LT(st.tile_bytes, 2 * uint64_t(st.tiles) * one_tile);
        EXPECT_EQ(st.samples, kSampledPixels);
    }
}

TEST(ImageSampler, TiledFilmIsIdenticalAcrossThreadsTileSizesAndMultipliers) {
    TestScene su;
    HashSource src;
    const Film ref = reference(su, src, 0, 6);
    for (int threads : {1, 2, 3, 8}) {
        for (int tile : {4, 8, 32}) {
            for (double mult : {1.0, 1.5, 3.0}) {
                Film film = su.film();
                ImageSampler sampler;
                const SamplerStats st =
                    sampler.run(src, su.splatter, film, tiled(threads, tile, mult, 0, 6));
                EXPECT_TRUE(same_sums(film, ref))
                    << "threads " << threads << " tile " << tile << " mult " << mult;
                EXPECT_EQ(st.samples, kSampledPixels * 6);
                EXPECT_EQ(st.dropped, 0u);
                EXPECT_FALSE(st.stopped_early);
            }
        }
    }
    EXPECT_NE(ref.pixel_weight(10, 10), 0.0);  // the comparison is not between empty films
}

TEST(ImageSampler, StochasticFilmEqualsTiledFilm) {
    TestScene su;
    HashSource src;
    const Film ref = reference(su, src, 0, 7);
    for (int threads : {1, 2, 3, 8}) {  // 7 samples over 8 threads: one thread gets none
        Film film = su.film();
        ImageSampler sampler;
        const SamplerStats st = sampler.run(src, su.splatter, film, stochastic(threads, 0, 7));
        EXPECT_TRUE(same_sums(film, ref)) << "threads " << threads;
        EXPECT_EQ(st.samples, kSampledPixels * 7);
        EXPECT_EQ(st.tiles, threads);
        EXPECT_EQ(st.sampler, "stochastic");
    }
}

TEST(ImageSampler, DifferentSampleRangesGiveDifferentFilms) {
    TestScene su;
    HashSource src;
    Film a = su.film(), b = su.film();
    ImageSampler sampler;
    sampler.run(src, su.splatter, a, tiled(2, 8, 1.5, 0, 3));
    sampler.run(src, su.splatter, b, tiled(2, 8, 1.5, 3, 6));
    EXPECT_FALSE(same_sums(a, b));
}

TEST(ImageSampler, SampleRangeSplitsMergeToTheWholeRange) {
    TestScene su;
    HashSource src;
    const Film ref = reference(su, src, 0, 11);
    // [0,4) tiled + [4,11) stochastic, as separate films merged like `tessera merge` does.
    Film first = su.film(), second = su.film();
    ImageSampler sampler;
    sampler.run(src, su.splatter, first, tiled(3, 8, 1.5, 0, 4));
    sampler.run(src, su.splatter, second, stochastic(2, 4, 11));
    EXPECT_TRUE(same_sums(first, reference(su, src, 0, 4)));
    second.accum().merge_into(first.accum());
    EXPECT_TRUE(same_sums(first, ref));
    // [0,5) then [5,11) accumulated into one film (a resumed render).
    Film resumed = su.film();
    sampler.run(src, su.splatter, resumed, tiled(2, 4, 3.0, 0, 5));
    sampler.run(src, su.splatter, resumed, tiled(8, 32, 1.0, 5, 11));
    EXPECT_TRUE(same_sums(resumed, ref));
}

TEST(ImageSampler, CropHoldsExactlyThePixelsOfTheFullRender) {
    TestScene su;
    HashSource src;
    const IntRect crop{5, 4, 21, 17};
    const Film full = reference(su, src, 0, 5);
    for (auto kind : {SamplerOptions::Kind::kTiled, SamplerOptions::Kind::kStochastic}) {
        Film film = su.film(crop);
        SamplerOptions o = tiled(3, 8, 1.5, 0, 5);
        o.kind = kind;
        ImageSampler sampler;
        const SamplerStats st = sampler.run(src, su.splatter, film, o);
        const int b = su.splatter.border();
        EXPECT_EQ(st.sample_pixels, crop.expanded(b));
        const int ch = su.layout.channels();
        for (int y = crop.y0; y < crop.y1; ++y) {
            for (int x = crop.x0; x < crop.x1; ++x) {
                for (int c = 0; c < ch; ++c) {
                    ASSERT_EQ(film.accum().pixel(x, y)[c], full.accum().pixel(x, y)[c])
                        << "pixel " << x << "," << y << " channel " << c;
                }
            }
        }
    }
}

TEST(ImageSampler, SinglePixelRenderMatchesFullRender) {
    TestScene su;
    HashSource src;
    const Film full = reference(su, src, 0, 4);
    Film film = su.film({36, 0, 37, 1});  // a corner pixel: the border is clipped
    ImageSampler sampler;
    sampler.run(src, su.splatter, film, tiled(2, 4, 1.5, 0, 4));
    for (int c = 0; c < su.layout.channels(); ++c) {
        EXPECT_EQ(film.accum().pixel(36, 0)[c], full.accum().pixel(36, 0)[c]) << c;
    }
}

TEST(ImageSampler, NonFiniteSamplesAreDroppedAndTheFirstReportedDeterministically) {
    TestScene su;
    HashSource src;
    src.nan_at = {{3, 2, 4}, {1, 5, 2}, {10, 0, 2}, {30, 20, 0}};
    const Film ref = reference(su, src, 0, 5);  // skips the same samples
    for (auto o : {tiled(3, 8, 1.5, 0, 5), tiled(1, 32, 1.0, 0, 5), stochastic(3, 0, 5)}) {
        Film film = su.film();
        ImageSampler sampler;
        const SamplerStats st = sampler.run(src, su.splatter, film, o);
        EXPECT_TRUE(same_sums(film, ref)) << st.sampler;
        EXPECT_EQ(st.dropped, 4u);
        ASSERT_TRUE(st.has_first_dropped);
        // Smallest in (s, y, x) order: s = 0 beats the rest.
        EXPECT_EQ(st.first_dropped, (DroppedSample{30, 20, 0}));
    }
    src.nan_at.erase({30, 20, 0});
    Film film = su.film();
    ImageSampler sampler;
    const SamplerStats st = sampler.run(src, su.splatter, film, tiled(2, 4, 1.5, 0, 5));
    EXPECT_EQ(st.dropped, 3u);
    EXPECT_EQ(st.first_dropped, (DroppedSample{10, 0, 2}));
}

/// Per-window evaluation counts after a stopped render: every pixel of a window must have been
/// evaluated equally often (whole batches) and the film must hold exactly those samples.
void check_whole_batches(const TestScene& su, const HashSource& counted, const SamplerStats& st,
                         const Film& film, int tile) {
    const auto windows = make_windows(st.sample_pixels, tile);
    std::vector<uint64_t> per_pixel(kPadded, 0);
    uint64_t evaluated = 0;
    bool some_short = false;
    for (const IntRect& w : windows) {
        // A window may hold nothing yet (0 is a whole number of batches too).
        const uint64_t n = counted.counts[padded_index(w.x0, w.y0)].load();
        for (int y = w.y0; y < w.y1; ++y) {
            for (int x = w.x0; x < w.x1; ++x) {
                ASSERT_EQ(counted.counts[padded_index(x, y)].load(), n)
                    << "pixel " << x << "," << y;
                per_pixel[padded_index(x, y)] = n;
            }
        }
        evaluated += n * uint64_t(w.width()) * uint64_t(w.height());
        some_short = some_short || n < 1000;
    }
    EXPECT_TRUE(some_short);
    EXPECT_GT(evaluated, 0u);
    EXPECT_EQ(st.samples, evaluated);  // everything rendered was merged
    HashSource plain;
    const Film ref = reference(
        su, plain, film.region(), [](int, int) { return uint64_t(0); },
        [&](int x, int y) { return per_pixel[padded_index(x, y)]; });
    EXPECT_TRUE(same_sums(film, ref));
}

TEST(ImageSampler, WriteExitStopsEarlyWithWholeBatchesMerged) {
    TestScene su;
    HashSource src;
    src.counts = std::make_unique<std::atomic<uint64_t>[]>(kPadded);
    Film film = su.film();
    ImageSampler sampler;
    int merged = 0, exits = 0;
    std::string exit_payload;
    SamplerHooks hooks;
    hooks.on_merged = [&](const Film&, const IntRect&) {
        if (++merged == 3) sampler.request(TaskType::kWriteExit, "out.exr");
    };
    hooks.on_write = [&](const Film&, TaskType t, const std::string& p) {
        if (t == TaskType::kWriteExit) {
            ++exits;
            exit_payload = p;
        }
    };
    const SamplerStats st = sampler.run(src, su.splatter, film, tiled(2, 8, 1.5, 0, 1000), hooks);
    EXPECT_TRUE(st.stopped_early);
    EXPECT_EQ(exits, 1);
    EXPECT_EQ(exit_payload, "out.exr");
    EXPECT_LT(st.samples, kSampledPixels * 1000);
    check_whole_batches(su, src, st, film, 8);
}

TEST(ImageSampler, UnlimitedTiledRenderStopsOnRequest) {
    TestScene su;
    HashSource src;
    src.counts = std::make_unique<std::atomic<uint64_t>[]>(kPadded);
    Film film = su.film();
    ImageSampler sampler;
    SamplerOptions o = tiled(3, 16, 1.5, 0, 0);
    o.unlimited = true;
    uint64_t last_total = 1;
    SamplerHooks hooks;
    hooks.on_progress = [&](uint64_t done, uint64_t total) {
        last_total = total;
        if (done >= kSampledPixels * 5) sampler.request(TaskType::kPoison);
    };
    const SamplerStats st = sampler.run(src, su.splatter, film, o, hooks);
    EXPECT_EQ(last_total, 0u);  // unlimited: no total
    EXPECT_TRUE(st.stopped_early);
    EXPECT_GE(st.samples, kSampledPixels * 5);
    check_whole_batches(su, src, st, film, 16);
}

TEST(ImageSampler, UnlimitedStochasticRenderStopsAfterWholeRounds) {
    TestScene su;
    HashSource src;
    Film film = su.film();
    ImageSampler sampler;
    SamplerOptions o = stochastic(3, 2, 0);
    o.unlimited = true;
    SamplerHooks hooks;
    hooks.on_progress = [&](uint64_t done, uint64_t) {
        if (done >= kSampledPixels * 4) sampler.request(TaskType::kWriteExit);
    };
    const SamplerStats st = sampler.run(src, su.splatter, film, o, hooks);
    EXPECT_TRUE(st.stopped_early);
    ASSERT_GT(st.epochs, 0);
    EXPECT_EQ(st.epochs % 3, 0);  // whole rounds of one sample per thread
    EXPECT_TRUE(same_sums(film, reference(su, src, 2, 2 + uint64_t(st.epochs))));
}

TEST(ImageSampler, RequestsReachTheWriteHook) {
    TestScene su;
    HashSource src;
    Film film = su.film();
    ImageSampler sampler;
    sampler.request(TaskType::kWriteSnapshot, "early.exr");  // before run(): served by it
    std::vector<std::pair<TaskType, std::string>> writes;
    int merged = 0;
    SamplerHooks hooks;
    hooks.on_merged = [&](const Film& f, const IntRect& w) {
        EXPECT_EQ(w.intersect(f.region()), w);
        if (++merged == 2) sampler.request(TaskType::kWritePreview, "preview.png");
    };
    hooks.on_write = [&](const Film&, TaskType t, const std::string& p) {
        writes.emplace_back(t, p);
    };
    uint64_t done = 0, total = 0;
    hooks.on_progress = [&](uint64_t d, uint64_t t) {
        EXPECT_GE(d, done);
        done = d;
        total = t;
    };
    const SamplerStats st = sampler.run(src, su.splatter, film, tiled(2, 8, 1.5, 0, 4), hooks);
    ASSERT_EQ(writes.size(), 2u);
    EXPECT_EQ(writes[0], std::make_pair(TaskType::kWriteSnapshot, std::string("early.exr")));
    EXPECT_EQ(writes[1], std::make_pair(TaskType::kWritePreview, std::string("preview.png")));
    EXPECT_EQ(done, kSampledPixels * 4);
    EXPECT_EQ(total, done);
    EXPECT_EQ(uint64_t(merged), st.merges);
    EXPECT_FALSE(st.stopped_early);
}

TEST(ImageSampler, SourceExceptionsPropagateAfterShutdown) {
    TestScene su;
    HashSource src;
    src.throw_at = std::make_unique<std::tuple<int, int, uint64_t>>(12, 9, 2);
    for (auto o : {tiled(3, 8, 1.5, 0, 4), stochastic(3, 0, 4)}) {
        Film film = su.film();
        ImageSampler sampler;
        EXPECT_THROW(sampler.run(src, su.splatter, film, o), std::runtime_error);
        EXPECT_FALSE(sampler.running());
    }
}

TEST(ImageSampler, BadOptionsAreRejected) {
    TestScene su;
    HashSource src;
    Film film = su.film();
    ImageSampler sampler;
    EXPECT_THROW(sampler.run(src, su.splatter, film, tiled(0, 8, 1.5, 0, 1)),
                 std::invalid_argument);
    EXPECT_THROW(sampler.run(src, su.splatter, film, tiled(1, 0, 1.5, 0, 1)),
                 std::invalid_argument);
    EXPECT_THROW(sampler.run(src, su.splatter, film, tiled(1, 8, 0.0, 0, 1)),
                 std::invalid_argument);
    EXPECT_THROW(sampler.run(src, su.splatter, film, tiled(1, 8, 1.5, 5, 2)),
                 std::invalid_argument);
    EXPECT_TRUE(same_sums(film, su.film()));  // nothing rendered
}

SamplerOptions per_thread(SamplerOptions o) {
    o.queues = SamplerOptions::Queues::kPerThread;
    return o;
}

TEST(ImageSampler, PerThreadQueuesGiveTheSharedFilmAcrossThreadsTileSizesAndMultipliers) {
    TestScene su;
    HashSource src;
    const Film ref = reference(su, src, 0, 6);
    Film shared = su.film();
    SamplerOptions so = tiled(3, 8, 1.5, 0, 6);
    so.queues = SamplerOptions::Queues::kShared;
    EXPECT_EQ(ImageSampler().run(src, su.splatter, shared, so).render_queues, "shared");
    ASSERT_TRUE(same_sums(shared, ref));
    for (int threads : {1, 2, 3, 8}) {
        for (int tile : {4, 8, 32}) {
            for (double mult : {1.0, 1.5, 3.0}) {
                Film film = su.film();
                ImageSampler sampler;
                const SamplerStats st = sampler.run(src, su.splatter, film,
                                                    per_thread(tiled(threads, tile, mult, 0, 6)));
                EXPECT_TRUE(same_sums(film, shared))
                    << "per-thread, threads " << threads << " tile " << tile << " mult " << mult;
                EXPECT_EQ(st.samples, kSampledPixels * 6);
                EXPECT_EQ(st.render_queues, "per-thread");
                if (threads == 1) EXPECT_EQ(st.steals, 0u);  // one queue: nothing to steal
            }
        }
    }
    EXPECT_NE(ref.pixel_weight(10, 10), 0.0);
}

TEST(ImageSampler, PerThreadQueuesStopWithWholeBatchesAndShutDownOnErrors) {
    TestScene su;
    {
        HashSource src;
        src.counts = std::make_unique<std::atomic<uint64_t>[]>(kPadded);
        Film film = su.film();
        ImageSampler sampler;
        int merged = 0;
        SamplerHooks hooks;
        hooks.on_merged = [&](const Film&, const IntRect&) {
            if (++merged == 3) sampler.request(TaskType::kWriteExit);
        };
        const SamplerStats st = sampler.run(src, su.splatter, film,
                                            per_thread(tiled(3, 8, 1.5, 0, 1000)), hooks);
        EXPECT_TRUE(st.stopped_early);
        EXPECT_LT(st.samples, kSampledPixels * 1000);
        check_whole_batches(su, src, st, film, 8);
    }
    {
        HashSource src;
        src.throw_at = std::make_unique<std::tuple<int, int, uint64_t>>(12, 9, 2);
        Film film = su.film();
        ImageSampler sampler;
        EXPECT_THROW(sampler.run(src, su.splatter, film, per_thread(tiled(3, 8, 1.5, 0, 4))),
                     std::runtime_error);
        EXPECT_FALSE(sampler.running());
    }
    for (auto queues : {SamplerOptions::Queues::kShared, SamplerOptions::Queues::kPerThread}) {
        // A hook that throws stops the render threads at once (poison in front of the queue).
        HashSource src;
        Film film = su.film();
        ImageSampler sampler;
        SamplerHooks hooks;
        int merged = 0;
        hooks.on_merged = [&](const Film&, const IntRect&) {
            if (++merged == 2) throw std::runtime_error("hook failed");
        };
        SamplerOptions o = tiled(4, 4, 3.0, 0, 50);
        o.queues = queues;
        EXPECT_THROW(sampler.run(src, su.splatter, film, o, hooks), std::runtime_error);
        EXPECT_FALSE(sampler.running());
        EXPECT_EQ(merged, 2);
    }
}

TEST(SamplerStats, JsonHasTheBenchmarkFields) {
    SamplerStats st;
    st.sampler = "tiled";
    st.samples = 1234;
    st.largest_batch = 16;
    st.has_first_dropped = true;
    st.first_dropped = {3, 4, 5};
    const std::string j = to_json(st, {{"peak_rss_bytes", std::to_string(peak_rss_bytes())},
                                       {"scene", json_quote("a \"b\"")}});
    EXPECT_NE(j.find("\"sampler\": \"tiled\""), std::string::npos);
    EXPECT_NE(j.find("\"samples\": 1234,"), std::string::npos);
    EXPECT_NE(j.find("\"largest_batch\": 16,"), std::string::npos);
    EXPECT_NE(j.find("\"render_queues\": \"\","), std::string::npos);
    EXPECT_NE(j.find("\"steals\": 0"), std::string::npos);
    EXPECT_NE(j.find("\"first_dropped\": {\"x\": 3, \"y\": 4, \"s\": 5}"), std::string::npos);
    EXPECT_NE(j.find("\"scene\": \"a \\\"b\\\"\""), std::string::npos);
    EXPECT_EQ(j.front(), '{');
    EXPECT_EQ(j[j.size() - 2], '}');
    EXPECT_GT(peak_rss_bytes(), 1L << 20);  // any running test binary uses more than 1 MiB
}

}  // namespace
}  // namespace tessera
