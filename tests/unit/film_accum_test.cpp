// Exact accumulation: fixed-point associativity and overflow, tile-with-border merging versus
// direct splatting, constant-radiance readout, film layouts, and partial files and their merge.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "film/accum_buffer.h"
#include "film/film.h"
#include "film/partial_file.h"
#include "film/splatter.h"
#include "partial_test_util.h"
#include "tessera_tables.inc"

#define XXH_INLINE_ALL
#include <xxhash.h>

namespace tessera {
namespace {

FilmSample random_sample(std::mt19937& rng, const IntRect& window) {
    std::uniform_real_distribution<float> u(0, 1);
    FilmSample s;
    s.px = window.x0 + u(rng) * window.width();
    s.py = window.y0 + u(rng) * window.height();
    s.px = std::min(s.px, std::nextafter(float(window.x1), 0.0f));
    s.py = std::min(s.py, std::nextafter(float(window.y1), 0.0f));
    for (int i = 0; i < kSpectrumSamples; ++i) {
        s.wl.lambda[i] = 360 + 470 * u(rng);
        s.wl.pdf[i] = 1.0f / 470;
        s.L[i] = 3 * u(rng);
    }
    s.aov = {u(rng), 2 * u(rng), -u(rng)};
    return s;
}

std::string temp_path(const std::string& name) {
    return (std::filesystem::temp_directory_path() / ("tessera_film_" + name)).string();
}

TEST(FilmAccum, IntersectRects) {
    const IntRect a{0, 0, 10, 8}, b{4, -2, 20, 5};
    EXPECT_EQ(a.intersect(b), (IntRect{4, 0, 10, 5}));
    const IntRect e = a.intersect({12, 0, 15, 3});
    EXPECT_TRUE(e.empty());
    EXPECT_GE(e.width(), 0);
}

TEST(FilmAccum, SumsAreIndependentOfOrderAndGrouping) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> mag(-6, 6), sign(-1, 1);
    std::vector<double> v(20000);
    for (double& x : v) x = std::copysign(std::pow(10.0, mag(rng)), sign(rng));
    const IntRect px{0, 0, 1, 1};
    AccumBuffer forward(px, 1), backward(px, 1), grouped(px, 1);
    for (double x : v) forward.add(0, 0, 0, x);
    for (auto it = v.rbegin(); it != v.rend(); ++it) backward.add(0, 0, 0, *it);
    // Seven partial buffers of interleaved elements, merged in a shuffled order.
    std::vector<AccumBuffer> parts(7, AccumBuffer(px, 1));
    for (size_t i = 0; i < v.size(); ++i) parts[(i * 5) % 7].add(0, 0, 0, v[i]);
    std::vector<int> order{4, 1, 6, 0, 3, 5, 2};
    for (int k : order) parts[k].merge_into(grouped);
    EXPECT_EQ(forward.data()[0], backward.data()[0]);
    EXPECT_EQ(forward.data()[0], grouped.data()[0]);
    // The double sums of the same values differ in order, which is why we do not use them.
    double df = 0, db = 0;
    for (double x : v) df += x;
    for (auto it = v.rbegin(); it != v.rend(); ++it) db += *it;
    EXPECT_NEAR(from_fixed(forward.data()[0]), df, 1e-6 * std::abs(df) + 1e-5);
    EXPECT_EQ(forward.overflows(), 0u);
}

TEST(FilmAccum, OverflowClampsAndCounts) {
    AccumBuffer b({0, 0, 2, 1}, 2);
    b.add(0, 0, 0, 1e10);  // single value beyond ±2^31
    EXPECT_EQ(b.pixel(0, 0)[0], kFixedMax);
    EXPECT_EQ(b.overflows(), 1u);
    b.add(0, 0, 1, 2.0e9);
    b.add(0, 0, 1, 2.0e9);  // each fits, the sum does not
    EXPECT_EQ(b.pixel(0, 0)[1], kFixedMax);
    EXPECT_EQ(b.overflows(), 2u);
    b.add(1, 0, 0, -1e12);
    EXPECT_EQ(b.pixel(1, 0)[0], kFixedMin);
    b.add(1, 0, 1, std::nan(""));
    EXPECT_EQ(b.pixel(1, 0)[1], 0);
    EXPECT_EQ(b.overflows(), 4u);

    // Merging saturates too; dst counts its own saturations and inherits the source's count.
    AccumBuffer dst({0, 0, 2, 1}, 2);
    dst.add(0, 0, 0, 5.0);
    b.merge_into(dst);
    EXPECT_EQ(dst.pixel(0, 0)[0], kFixedMax);
    EXPECT_EQ(dst.overflows(), 4u + 1u);
    b.clear();
    EXPECT_EQ(b.overflows(), 0u);
    EXPECT_EQ(b.pixel(0, 0)[0], 0);
}

TEST(FilmAccum, MergeOnlyTouchesOverlap) {
    AccumBuffer tile({-2, -2, 3, 3}, 1), film({0, 0, 4, 4}, 1);
    for (int y = -2; y < 3; ++y)
        for (int x = -2; x < 3; ++x) tile.add(x, y, 0, 1.0);
    tile.merge_into(film);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x)
            EXPECT_EQ(film.pixel(x, y)[0], (x < 3 && y < 3) ? int64_t(1) << 32 : 0);
}

// Samples lying in windows are splatted into tiles (window + border), merged into one film in
// shuffled order, and compared bitwise with splatting the same samples directly into a film.
void check_tiles_match_direct(const std::string& filter, float radius, FilmLayout layout) {
    const int w = 37, h = 29, tile = 8;
    auto f = make_filter(filter, radius);
    const Splatter sp(layout, *f, {0, 0, w, h});
    Film direct(layout, w, h, {0, 0, w, h}), merged(layout, w, h, {0, 0, w, h});
    std::vector<AccumBuffer> tiles;
    std::mt19937 rng(99);
    for (int y0 = 0; y0 < h; y0 += tile)
        for (int x0 = 0; x0 < w; x0 += tile) {
            const IntRect win{x0, y0, std::min(w, x0 + tile), std::min(h, y0 + tile)};
            AccumBuffer t(win.expanded(sp.border()), layout.channels());
            for (int k = 0; k < 6 * win.width() * win.height(); ++k) {
                const FilmSample s = random_sample(rng, win);
                sp.splat(s, t);
                sp.splat(s, direct.accum());
            }
            tiles.push_back(std::move(t));
        }
    std::shuffle(tiles.begin(), tiles.end(), std::mt19937(5));
    for (const AccumBuffer& t : tiles) t.merge_into(merged.accum());
    EXPECT_TRUE(merged.accum().data() == direct.accum().data()) << filter;
    // Every pixel got weight (not vacuous).
    EXPECT_NE(direct.accum().pixel(w - 1, h - 1)[layout.weight_channel()], 0);
}

TEST(FilmAccum, TilesWithBorderEqualDirectGaussian) {
    check_tiles_match_direct("gaussian", 1.5f, FilmLayout::from_preset("s8v"));
}

TEST(FilmAccum, TilesWithBorderEqualDirectMitchell) {
    check_tiles_match_direct("mitchell", 2.0f, FilmLayout::from_preset("s8v"));
}

TEST(FilmAccum, TilesWithBorderEqualDirectTentAndBox) {
    check_tiles_match_direct("tent", 2.0f, FilmLayout::aov());
    check_tiles_match_direct("box", 0.5f, FilmLayout::aov());
}

// Constant values c: each pixel reads (c·Σw + e1) / (Σw + e2) where every splat rounds w·c and w
// once to 2^-32 (error <= 2^-33 each), so |v − c| <= n·2^-33·(1 + |c|) / (Σw − n·2^-33) for n
// splats into the pixel; plus one double division.
TEST(FilmAccum, ConstantRadianceGivesConstantReadout) {
    const double c[3] = {0.7310163, 1.9, -0.0512};
    const int w = 12, h = 10;
    for (const char* name : {"box", "tent", "gaussian", "mitchell"}) {
        const FilmLayout layout = FilmLayout::aov();
        auto f = make_filter(name);
        const Splatter sp(layout, *f, {0, 0, w, h});
        Film film(layout, w, h, {0, 0, w, h});
        std::vector<int> n(w * h, 0);
        std::mt19937 rng(17);
        std::uniform_real_distribution<float> ux(0, w), uy(0, h);
        const float r = f->radius();
        for (int k = 0; k < w * h * 64; ++k) {
            FilmSample s;
            s.px = ux(rng);
            s.py = uy(rng);
            s.aov = {float(c[0]), float(c[1]), float(c[2])};
            sp.splat(s, film.accum());
            for (int j = 0; j < h; ++j)
                for (int i = 0; i < w; ++i)
                    if (std::abs(i + 0.5f - s.px) <= r && std::abs(j + 0.5f - s.py) <= r)
                        ++n[j * w + i];
        }
        for (int j = 0; j < h; ++j)
            for (int i = 0; i < w; ++i) {
                double v[3];
                film.pixel_values(i, j, v);
                const double sw = film.pixel_weight(i, j);
                ASSERT_GT(sw, 0) << name;
                const double e = n[j * w + i] * std::ldexp(1.0, -33);
                for (int k = 0; k < 3; ++k) {
                    const double cf = double(float(c[k]));
                    const double bound = e * (1 + std::abs(cf)) / (sw - e) + 4e-16 * std::abs(cf);
                    EXPECT_LE(std::abs(v[k] - cf), bound) << name << " " << i << "," << j;
                }
            }
    }
}

TEST(FilmAccum, PresetsAndCustomLayouts) {
    const FilmLayout s8 = FilmLayout::from_preset("s8v");
    EXPECT_EQ(s8.bands, 8);
    EXPECT_FLOAT_EQ(s8.band_center(0), 400.0f);
    EXPECT_EQ(s8.channels(), 8 + 3 + 1);
    const FilmLayout s11 = FilmLayout::from_preset("s11e");
    EXPECT_EQ(s11.bands, 11);
    EXPECT_FLOAT_EQ(s11.lambda_min, 340.0f);
    EXPECT_FLOAT_EQ(s11.lambda_max, 780.0f);
    const FilmLayout s18 = FilmLayout::from_preset("s18v");
    EXPECT_EQ(s18.bands, 18);
    EXPECT_FLOAT_EQ(s18.band_width(), 20.0f);
    const FilmLayout s46 = FilmLayout::from_preset("s46e");
    EXPECT_EQ(s46.bands, 46);
    EXPECT_FLOAT_EQ(s46.band_center(45), 815.0f);
    EXPECT_EQ(s46.preset, "s46e");
    EXPECT_THROW(FilmLayout::from_preset("s9x"), std::invalid_argument);
    EXPECT_THROW(FilmLayout::custom(0, 400, 700), std::invalid_argument);
    EXPECT_THROW(FilmLayout::custom(4, 700, 400), std::invalid_argument);
    const FilmLayout a = FilmLayout::aov();
    EXPECT_EQ(a.channels(), 4);
    EXPECT_EQ(a.weight_channel(), 3);
}

TEST(FilmAccum, SampleValuesBandsAndXyz) {
    const FilmLayout l = FilmLayout::from_preset("s8v");  // 380..700, 40 nm
    FilmSample s;
    s.wl.lambda = {400.0f, 420.0f, 700.0f, 379.9f};
    s.wl.pdf = {0.01f, 0.02f, 0.01f, 0.01f};
    s.L = SampledSpectrum(2.0f);
    std::vector<double> v(l.value_channels());
    l.sample_values(s, v.data());
    // λ 400 → band 0, 420 → band 1 (edges belong to the upper band), 700 and 379.9 → none.
    EXPECT_DOUBLE_EQ(v[0], 2.0 / (double(0.01f) * 4 * 40));
    EXPECT_DOUBLE_EQ(v[1], 2.0 / (double(0.02f) * 4 * 40));
    for (int b = 2; b < 8; ++b) EXPECT_EQ(v[b], 0.0) << b;
    // XYZ from the 1 nm CMF table at lround(λ) (pbrt-v4's film), for every wavelength.
    for (int k = 0; k < 3; ++k) {
        double expect = 0;
        for (int i = 0; i < 4; ++i) {
            const long row = std::lround(s.wl.lambda[i]) - 360;
            expect += double(float(tables::k_cie_xyz_1931[row * 4 + 1 + k])) * 2.0 /
                      (double(s.wl.pdf[i]) * 4);
        }
        EXPECT_NEAR(v[8 + k], expect, 1e-12 * std::abs(expect)) << k;
    }
    // A terminated secondary wavelength (pdf 0) contributes nothing.
    s.wl.pdf = {0.01f, 0, 0, 0};
    l.sample_values(s, v.data());
    EXPECT_EQ(v[1], 0.0);
    EXPECT_GT(v[0], 0.0);

    const FilmLayout a = FilmLayout::aov();
    s.aov = {0.25f, -3.0f, 7.5f};
    a.sample_values(s, v.data());
    EXPECT_EQ(v[0], 0.25);
    EXPECT_EQ(v[1], -3.0);
    EXPECT_EQ(v[2], 7.5);
}

TEST(FilmAccum, ReadoutOfNonPositiveWeightIsZero) {
    Film film(FilmLayout::aov(), 4, 4, {0, 0, 4, 4});
    film.accum().add(1, 1, 0, 0.5);
    film.accum().add(1, 1, 3, -0.25);  // mitchell can leave Σw < 0
    film.accum().add(2, 1, 0, 0.5);
    film.accum().add(2, 1, 3, 2.0);
    double v[3];
    film.pixel_values(1, 1, v);
    EXPECT_EQ(v[0], 0.0);
    film.pixel_values(2, 1, v);
    EXPECT_EQ(v[0], 0.25);
    EXPECT_EQ(film.pixel_rgb(2, 1).x, 0.25);
    EXPECT_EQ(film.pixel_weight(1, 1), -0.25);
    film.pixel_values(0, 0, v);
    EXPECT_EQ(v[1], 0.0);
    EXPECT_THROW(Film(FilmLayout::aov(), 4, 4, {2, 2, 5, 3}), std::invalid_argument);
}

// Renders sample range [a, b) of every pixel of a 9×7 image into `film` (a pure function of the
// pixel and the sample index, like the real sampler).
void render_range(Film& film, const Splatter& sp, int a, int b) {
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x)
            for (int k = a; k < b; ++k) {
                std::mt19937 rng(uint32_t(((y * 131 + x) * 1009 + k)));
                sp.splat(random_sample(rng, {x, y, x + 1, y + 1}), film.accum());
            }
}


TEST(FilmAccum, PartialRoundTripIsExact) {
    const FilmLayout l = FilmLayout::from_preset("s8v");
    auto f = make_filter("gaussian");
    const Splatter sp(l, *f, {0, 0, 9, 7});
    Film film(l, 9, 7, {2, 1, 8, 6});
    render_range(film, sp, 0, 3);
    film.accum().add_overflows(5);
    film.metadata()["sampler"] = "tiled";
    PartialInfo info = info_for(0, 3);
    info.extra = std::string(
        "\0\x01\xff"
        "binary",
        9);
    const std::string path = temp_path("roundtrip.tpart");
    write_partial(path, film, info);
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
    const PartialFile p = read_partial(path);
    EXPECT_TRUE(p.film.accum().data() == film.accum().data());
    EXPECT_EQ(p.film.region(), film.region());
    EXPECT_EQ(p.film.width(), 9);
    EXPECT_EQ(p.film.layout().preset, "s8v");
    EXPECT_EQ(p.film.layout().bands, 8);
    EXPECT_EQ(p.film.accum().overflows(), 5u);
    EXPECT_EQ(p.film.metadata().at("sampler"), "tiled");
    EXPECT_EQ(p.info.extra, info.extra);
    EXPECT_EQ(p.info.seed, 42u);
    EXPECT_EQ(p.info.sample_end, 3u);
    EXPECT_EQ(p.info.filter, "gaussian:1.5");
    std::filesystem::remove(path);
}

TEST(FilmAccum, MergedPartialsEqualOneRender) {
    const FilmLayout l = FilmLayout::from_preset("s8v");
    auto f = make_filter("mitchell");
    const Splatter sp(l, *f, {0, 0, 9, 7});
    const IntRect all{0, 0, 9, 7};
    Film whole(l, 9, 7, all), a(l, 9, 7, all), b(l, 9, 7, all), c(l, 9, 7, all);
    render_range(whole, sp, 0, 7);
    render_range(a, sp, 0, 2);
    render_range(b, sp, 2, 5);
    render_range(c, sp, 5, 7);
    const std::string pa = temp_path("a.tpart"), pb = temp_path("b.tpart"),
                      pc = temp_path("c.tpart");
    write_partial(pa, a, info_for(0, 2));
    write_partial(pb, b, info_for(2, 5));
    write_partial(pc, c, info_for(5, 7));
    const PartialFile m =
        merge_partial_files({read_partial(pc), read_partial(pa), read_partial(pb)});
    EXPECT_TRUE(m.film.accum().data() == whole.accum().data());
    EXPECT_EQ(m.info.sample_begin, 0u);
    EXPECT_EQ(m.info.sample_end, 7u);
    EXPECT_EQ(m.info.spp, 7u);
    EXPECT_EQ(m.film.metadata().at("sample_ranges"), "0:2,2:5,5:7");
    EXPECT_EQ(m.film.metadata().at("sample_ranges_contiguous"), "true");
    const Film m2 = merge_partials({read_partial(pa), read_partial(pc)});
    EXPECT_EQ(m2.metadata().at("sample_ranges_contiguous"), "false");
    for (const auto& p : {pa, pb, pc}) std::filesystem::remove(p);
}

TEST(FilmAccum, MismatchedPartialsAreRefused) {
    const FilmLayout l = FilmLayout::aov();
    const IntRect all{0, 0, 4, 3};
    auto make = [&](const PartialInfo& i, const FilmLayout& lay = FilmLayout::aov(),
                    IntRect reg = {0, 0, 4, 3}) {
        return PartialFile{i, Film(lay, 4, 3, reg)};
    };
    const PartialFile base = make(info_for(0, 4));
    PartialInfo seed = info_for(4, 8);
    seed.seed = 43;
    PartialInfo scene = info_for(4, 8);
    scene.scene_hash = "other";
    PartialInfo filter = info_for(4, 8);
    filter.filter = "box:0.5";
    auto msg = [](const std::vector<PartialFile>& v) {
        try {
            merge_partials(v);
        } catch (const std::runtime_error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(msg({base, make(seed)}).find("seed"), std::string::npos);
    EXPECT_NE(msg({base, make(scene)}).find("scene hash"), std::string::npos);
    EXPECT_NE(msg({base, make(filter)}).find("filter"), std::string::npos);
    EXPECT_NE(msg({base, make(info_for(2, 6))}).find("overlap"), std::string::npos);
    EXPECT_NE(msg({base, make(info_for(4, 8), FilmLayout::from_preset("s8v"))}).find("layout"),
              std::string::npos);
    EXPECT_NE(msg({base, make(info_for(4, 8), l, {0, 0, 2, 2})}).find("region"), std::string::npos);
    EXPECT_EQ(msg({base, make(info_for(4, 8))}), "no error");
    EXPECT_THROW(merge_partials({}), std::runtime_error);
    (void)all;
}

TEST(FilmAccum, VersionOneAndTwoPartialFilesAreStillRead) {
    // Version 2 changed only the checksum (FNV-1a -> XXH3-64, for merge speed); version 3 added
    // the adaptive section (two strings before the checksum). Files of both older versions (what
    // Tessera wrote before) must still read, with the same sums, as uniform renders.
    Film film(FilmLayout::aov(), 4, 3, {0, 0, 4, 3});
    film.accum().add(1, 1, 0, 1.5);
    film.accum().add(3, 2, 1, -2.25);
    const std::string path = temp_path("v1.tpart");
    write_partial(path, film, info_for(0, 1));
    std::string v3;
    {
        std::ifstream in(path, std::ios::binary);
        v3.assign(std::istreambuf_iterator<char>(in), {});
    }
    ASSERT_EQ(v3[8], char(kPartialVersion));
    ASSERT_EQ(kPartialVersion, 3u);
    // Without the adaptive section (two empty strings: 16 zero bytes) and the checksum.
    ASSERT_EQ(v3.substr(v3.size() - 24, 16), std::string(16, '\0'));
    const std::string body = v3.substr(0, v3.size() - 24);
    auto with_checksum = [](std::string bytes, uint32_t version) {
        bytes[8] = char(version);
        uint64_t h = 14695981039346656037ull;
        if (version == 1)
            for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
        else
            h = XXH3_64bits(bytes.data(), bytes.size());
        for (int i = 0; i < 8; ++i) bytes.push_back(char(uint8_t(h >> (8 * i))));
        return bytes;
    };
    auto write = [&](const std::string& bytes) {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out << bytes;
    };
    for (uint32_t version : {1u, 2u}) {
        write(with_checksum(body, version));
        const PartialFile old = read_partial(path);
        EXPECT_EQ(old.film.accum().data(), film.accum().data()) << "version " << version;
        EXPECT_TRUE(old.info.adaptive.empty());
        EXPECT_TRUE(old.film.pixel_stats().empty());
    }
    // Version 1's bytes under version 2's checksum are corrupt.
    std::string v1 = with_checksum(body, 1);
    v1[8] = 2;
    write(v1);
    EXPECT_THROW(read_partial(path), std::runtime_error);
    // A version-2 file with the adaptive section has trailing bytes.
    std::string v2 = with_checksum(v3.substr(0, v3.size() - 8), 2);
    write(v2);
    EXPECT_THROW(read_partial(path), std::runtime_error);
    std::filesystem::remove(path);
}

TEST(FilmAccum, AdaptivePartialsCarryTheirPixelStatistics) {
    // An adaptive render's partial: the rule and every sampled pixel's n, Σ Y, Σ Y², error and
    // active flag, read back exactly (the spp and error channels of an assembled image).
    Film film(FilmLayout::aov(), 6, 4, {1, 1, 5, 3});
    film.accum().add(2, 1, 0, 0.5);
    PixelStatsBuffer& ps = film.pixel_stats();
    ps.reset({0, 0, 6, 4});  // the sample area: the region and its filter border
    uint64_t overflows = 0;
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 6; ++x) {
            PixelStat& p = ps.at(x, y);
            for (int k = 0; k <= x + y; ++k) add_luminance(p, 0.25 * k + 1e-3 * x - 3.0 * (y == 2), overflows);
            p.sum2 += Int128(1) << 70;  // a high word the low 64 bits do not hold
            p.error = float(x) * 0.5f - 1;
            p.active = uint8_t((x + y) % 2);
        }
    PartialInfo info = info_for(0, 64);
    info.adaptive = "threshold=0.01,min_spp=8,step=8";
    const std::string path = temp_path("adaptive.tpart");
    write_partial(path, film, info);
    const PartialFile back = read_partial(path);
    EXPECT_EQ(back.info.adaptive, info.adaptive);
    EXPECT_EQ(back.film.pixel_stats(), ps);
    EXPECT_EQ(back.film.accum().data(), film.accum().data());
    // Statistics without a rule are refused; a uniform partial has neither.
    info.adaptive.clear();
    write_partial(path, film, info);
    EXPECT_THROW(read_partial(path), std::runtime_error);
    film.pixel_stats() = PixelStatsBuffer();
    write_partial(path, film, info);
    EXPECT_TRUE(read_partial(path).film.pixel_stats().empty());
    std::filesystem::remove(path);
    // The range merge refuses adaptive partials (their samples depend on earlier ones).
    PartialFile a = back;
    EXPECT_THROW(merge_partial_files({a}), std::runtime_error);
}

TEST(FilmAccum, CorruptPartialFilesAreRejected) {
    Film film(FilmLayout::aov(), 4, 3, {0, 0, 4, 3});
    film.accum().add(1, 1, 0, 1.5);
    const std::string path = temp_path("corrupt.tpart");
    write_partial(path, film, info_for(0, 1));
    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    auto expect_error = [&](const std::string& content, const std::string& what) {
        {
            std::ofstream out(path, std::ios::binary | std::ios::trunc);
            out << content;
        }
        try {
            read_partial(path);
            ADD_FAILURE() << "no error for " << what;
        } catch (const std::runtime_error& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find(path), std::string::npos) << m;
            EXPECT_NE(m.find(what), std::string::npos) << m;
        }
    };
    std::string bad = bytes;
    bad[0] = 'X';
    expect_error(bad, "magic");
    bad = bytes;
    bad[8] = 9;  // no such version
    expect_error(bad, "version");
    bad = bytes;
    bad[bytes.size() - 40] ^= 1;  // inside the sums
    expect_error(bad, "checksum");
    expect_error(bytes.substr(0, bytes.size() - 30), "truncated");
    expect_error(bytes + "x", "trailing");
    std::filesystem::remove(path);
    EXPECT_THROW(read_partial(path), std::runtime_error);
}

}  // namespace
}  // namespace tessera
