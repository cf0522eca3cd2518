// Spectral EXR output (channel names, windows, attributes, values) read back with OpenEXR and
// OpenImageIO, the pixel hash, and the tonemapped PNG preview.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfStringAttribute.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "film/exr_io.h"
#include "film/png_io.h"
#include "film/splatter.h"
#include "spectral/color.h"

namespace tessera {
namespace {

std::string temp_path(const std::string& name) {
    return (std::filesystem::temp_directory_path() / ("tessera_film_" + name)).string();
}

void fill(Film& film, uint32_t seed) {
    auto f = make_filter("gaussian");
    const Splatter sp(film.layout(), *f, film.full());
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0, 1);
    for (int k = 0; k < film.width() * film.height() * 8; ++k) {
        FilmSample s;
        s.px = u(rng) * film.width();
        s.py = u(rng) * film.height();
        for (int i = 0; i < kSpectrumSamples; ++i) {
            s.wl.lambda[i] = 380 + 320 * u(rng);
            s.wl.pdf[i] = 1.0f / 320;
            s.L[i] = u(rng);
        }
        s.aov = {u(rng), u(rng), u(rng)};
        sp.splat(s, film.accum());
    }
}

TEST(FilmExr, SpectralChannelNames) {
    EXPECT_EQ(spectral_channel_name(400.0f), "S0.400,000000nm");
    EXPECT_EQ(spectral_channel_name(345.5f), "S0.345,500000nm");
    EXPECT_EQ(spectral_channel_name(1000.0f), "S0.1000,000000nm");
    const FilmReadout r = film_readout(Film(FilmLayout::from_preset("s8v"), 2, 2, {0, 0, 2, 2}));
    ASSERT_EQ(r.channels.size(), 8u + 3 + 4);
    EXPECT_EQ(r.channels[0], "S0.400,000000nm");
    EXPECT_EQ(r.channels[7], "S0.680,000000nm");
    EXPECT_EQ(r.channels[8], "X");
    EXPECT_EQ(r.channels.back(), "W");
}

TEST(FilmExr, CropRoundTripThroughOpenExr) {
    Film film(FilmLayout::from_preset("s8v"), 10, 8, {3, 2, 9, 7});
    fill(film, 1);
    film.metadata()["seed"] = "1234";
    film.metadata()["tessera:spp"] = "16";
    ExrOptions opt;
    opt.attributes["tessera:scene_hash"] = "deadbeef";
    const std::string path = temp_path("crop.exr");
    write_exr(path, film, opt);
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));

    Imf::InputFile in(path.c_str());
    const Imf::Header& h = in.header();
    EXPECT_EQ(h.dataWindow().min.x, 3);
    EXPECT_EQ(h.dataWindow().min.y, 2);
    EXPECT_EQ(h.dataWindow().max.x, 8);
    EXPECT_EQ(h.dataWindow().max.y, 6);
    EXPECT_EQ(h.displayWindow().max.x, 9);
    EXPECT_EQ(h.displayWindow().max.y, 7);
    auto attr = [&h](const char* name) {
        const auto* a = h.findTypedAttribute<Imf::StringAttribute>(name);
        return a ? a->value() : std::string("<missing>");
    };
    EXPECT_EQ(attr("spectralLayoutVersion"), "1.0");
    EXPECT_EQ(attr("emissiveUnits"), "W.m^-2.sr^-1");
    EXPECT_EQ(attr("tessera:seed"), "1234");
    EXPECT_EQ(attr("tessera:spp"), "16");
    EXPECT_EQ(attr("tessera:scene_hash"), "deadbeef");
    EXPECT_EQ(attr("tessera:spectrum"), "s8v");
    EXPECT_EQ(attr("tessera:overflows"), "0");

    const FilmReadout r = film_readout(film);
    const size_t nc = r.channels.size();
    int found = 0;
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it, ++found)
        EXPECT_EQ(it.channel().type, Imf::FLOAT) << it.name();
    EXPECT_EQ(found, int(nc));
    ASSERT_NE(h.channels().findChannel("S0.400,000000nm"), nullptr);
    ASSERT_NE(h.channels().findChannel("S0.560,000000nm"), nullptr);

    std::vector<float> back(r.pixels.size(), -1.0f);
    Imf::FrameBuffer fb;
    for (size_t c = 0; c < nc; ++c)
        fb.insert(r.channels[c], Imf::Slice::Make(Imf::FLOAT, &back[c], h.dataWindow(),
                                                  nc * sizeof(float), nc * sizeof(float) * 6));
    in.setFrameBuffer(fb);
    in.readPixels(2, 6);
    EXPECT_TRUE(back == r.pixels);

    // The values themselves: band 2 and R of pixel (5, 4) from the film's exact readout.
    double v[12];
    film.pixel_values(5, 4, v);
    const size_t p = (size_t(4 - 2) * 6 + (5 - 3)) * nc;
    EXPECT_EQ(back[p + 2], float(v[2]));
    EXPECT_EQ(back[p + 11], float(film.pixel_rgb(5, 4).x));
    EXPECT_EQ(back[p + nc - 1], float(film.pixel_weight(5, 4)));
    EXPECT_GT(back[p + 2], 0.0f);
    std::filesystem::remove(path);
}

TEST(FilmExr, ReadImageThroughOiio) {
    Film film(FilmLayout::from_preset("s8v"), 10, 8, {3, 2, 9, 7});
    fill(film, 2);
    film.metadata()["seed"] = "77";
    const std::string path = temp_path("oiio.exr");
    write_exr(path, film);
    const ImageData d = read_image(path);
    EXPECT_EQ(d.width, 6);
    EXPECT_EQ(d.height, 5);
    EXPECT_EQ(d.x0, 3);
    EXPECT_EQ(d.y0, 2);
    EXPECT_EQ(d.display_width, 10);
    EXPECT_EQ(d.display_height, 8);
    EXPECT_EQ(d.attributes.at("tessera:seed"), "77");
    EXPECT_EQ(d.attributes.at("spectralLayoutVersion"), "1.0");
    const FilmReadout r = film_readout(film);
    ASSERT_EQ(d.channels.size(), r.channels.size());
    for (size_t c = 0; c < r.channels.size(); ++c) {
        const int k = d.channel_index(r.channels[c]);
        ASSERT_GE(k, 0) << r.channels[c];
        EXPECT_EQ(d.value(7, 5, k), r.pixels[(size_t(5 - 2) * 6 + (7 - 3)) * r.channels.size() + c])
            << r.channels[c];
    }
    EXPECT_EQ(d.channel_index("nope"), -1);
    std::filesystem::remove(path);
}

TEST(FilmExr, AovFilmsHaveRgbAndWeightOnly) {
    Film film(FilmLayout::aov(), 5, 4, {0, 0, 5, 4});
    fill(film, 3);
    const std::string path = temp_path("aov.exr");
    ExrOptions opt;
    opt.half = true;
    write_exr(path, film, opt);
    Imf::InputFile in(path.c_str());
    std::vector<std::string> names;
    for (auto it = in.header().channels().begin(); it != in.header().channels().end(); ++it) {
        names.push_back(it.name());
        EXPECT_EQ(it.channel().type, Imf::HALF);
    }
    EXPECT_EQ(names, (std::vector<std::string>{"B", "G", "R", "W"}));
    EXPECT_EQ(in.header().findTypedAttribute<Imf::StringAttribute>("spectralLayoutVersion"),
              nullptr);
    const ImageData d = read_image(path);
    const Vec3d rgb = film.pixel_rgb(2, 1);
    EXPECT_NEAR(d.value(2, 1, d.channel_index("G")), rgb.y, 1e-3 * std::abs(rgb.y));
    std::filesystem::remove(path);
}

TEST(FilmExr, HashFollowsPixelData) {
    Film a(FilmLayout::from_preset("s8v"), 6, 5, {0, 0, 6, 5});
    Film b(FilmLayout::from_preset("s8v"), 6, 5, {0, 0, 6, 5});
    fill(a, 4);
    fill(b, 4);
    EXPECT_EQ(pixel_hash(a), pixel_hash(b));
    EXPECT_EQ(film_hash_hex(a).size(), 16u);
    EXPECT_EQ(film_hash_hex(a), film_hash_hex(b));
    b.accum().add(3, 3, 2, 1e-3);  // one band of one pixel
    EXPECT_NE(pixel_hash(a), pixel_hash(b));
    Film c(FilmLayout::from_preset("s8v"), 6, 5, {0, 0, 6, 4});  // same zeros, other region
    Film d(FilmLayout::from_preset("s8v"), 6, 5, {0, 0, 6, 5});
    EXPECT_NE(pixel_hash(c), pixel_hash(d));
}

TEST(FilmExr, WriteErrorsNameThePath) {
    Film film(FilmLayout::aov(), 2, 2, {0, 0, 2, 2});
    const std::string bad = "/nonexistent_dir_tessera/out.exr";
    try {
        write_exr(bad, film);
        ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
    EXPECT_THROW(write_png("/nonexistent_dir_tessera/out.png", film), std::runtime_error);
    EXPECT_THROW(read_image("/nonexistent_dir_tessera/in.exr"), std::runtime_error);
}

TEST(FilmExr, TonemapOperators) {
    TonemapOptions o;
    EXPECT_EQ(tonemap(0.5f, o), 0.5f);
    EXPECT_EQ(tonemap(3.0f, o), 1.0f);
    EXPECT_EQ(tonemap(-1.0f, o), 0.0f);
    EXPECT_EQ(tonemap(std::nanf(""), o), 0.0f);
    o.op = parse_tonemap_operator("reinhard");
    EXPECT_FLOAT_EQ(tonemap(1.0f, o), 0.5f);
    EXPECT_FLOAT_EQ(tonemap(3.0f, o), 0.75f);
    o.op = parse_tonemap_operator("filmic");
    // 1 → (2.51 + 0.03) / (2.43 + 0.59 + 0.14) = 2.54 / 3.16
    EXPECT_NEAR(tonemap(1.0f, o), 2.54 / 3.16, 1e-6);
    EXPECT_EQ(tonemap(1e6f, o), 1.0f);
    float prev = 0;
    for (float x = 0.01f; x < 20; x *= 1.1f) {
        EXPECT_GE(tonemap(x, o), prev);
        prev = tonemap(x, o);
    }
    EXPECT_THROW(parse_tonemap_operator("aces"), std::invalid_argument);
}

TEST(FilmExr, PngHasRegionSizeAndEncodedValues) {
    Film film(FilmLayout::aov(), 9, 6, {1, 1, 8, 6});  // 7 × 5 crop
    // Every pixel: Σw = 1, value (0.25, 1.0, 4.0).
    for (int y = 1; y < 6; ++y)
        for (int x = 1; x < 8; ++x) {
            film.accum().add(x, y, 0, 0.25);
            film.accum().add(x, y, 1, 1.0);
            film.accum().add(x, y, 2, 4.0);
            film.accum().add(x, y, 3, 1.0);
        }
    TonemapOptions o;
    o.exposure = 1;  // ×2 → 0.5, 2, 8 → clamp → 0.5, 1, 1
    const std::string path = temp_path("preview.png");
    write_png(path, film, o);
    const ImageData d = read_image(path);
    EXPECT_EQ(d.width, 7);
    EXPECT_EQ(d.height, 5);
    ASSERT_EQ(d.channels.size(), 3u);
    const float expect_r = std::lround(srgb_encode(0.5f) * 255.0f) / 255.0f;
    EXPECT_FLOAT_EQ(d.value(3, 2, 0), expect_r);
    EXPECT_FLOAT_EQ(d.value(3, 2, 1), 1.0f);
    EXPECT_FLOAT_EQ(d.value(3, 2, 2), 1.0f);
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
    std::filesystem::remove(path);
}

}  // namespace
}  // namespace tessera
