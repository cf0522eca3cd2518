// Unit tests of the textures: checkerboard parity under the uv mapping, image maps (bilinear
// lookups, wrap modes, uv orientation, sRGB/linear/gamma decoding, scale/invert, the RGB →
// spectrum palette) on tiny images written through the OpenImageIO module here, and factory errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "image_test_util.h"
#include "materials/textures.h"
#include "scene/material_factory.h"
#include "spectral/color.h"

namespace tessera {
namespace {

namespace fs = std::filesystem;

Param make_param(const std::string& type, const std::string& name, std::vector<double> numbers,
                 std::vector<std::string> strings = {}, const std::string& file = "scene.pbrt") {
    Param p;
    p.type = p.declared_type = type;
    p.name = name;
    p.numbers = std::move(numbers);
    p.strings = std::move(strings);
    p.loc = FileLoc{file, 5, 3};
    return p;
}

Param bool_param(const std::string& name, bool v) {
    Param p = make_param("bool", name, {});
    p.bools = {v};
    return p;
}

TextureEntity texture(const std::string& cls, std::vector<Param> params,
                      const std::string& value_type = "spectrum") {
    TextureEntity t;
    t.name = "t";
    t.value_type = value_type;
    t.tex_class = cls;
    t.params = ParamDict(std::move(params), "Texture");
    t.loc = FileLoc{"scene.pbrt", 4, 1};
    return t;
}

SurfacePoint at_uv(float u, float v) {
    SurfacePoint sp;
    sp.ng = sp.ns = {0, 0, 1};
    sp.uv = {u, v};
    return sp;
}

float value_at(const SpectrumTexture& t, float u, float v, float lambda = 550) {
    SampledWavelengths wl = SampledWavelengths::sample_uniform(0.0f);
    wl.lambda = {lambda, lambda, lambda, lambda};
    return t.eval(at_uv(u, v), wl)[0];
}

// A scratch directory unique to this process, removed at exit.
const fs::path& scratch_dir() {
    static const fs::path dir = [] {
        fs::path d =
            fs::temp_directory_path() / ("tessera_texture_test_" + std::to_string(getpid()));
        fs::create_directories(d);
        std::atexit([] {
            std::error_code ec;
            fs::remove_all(scratch_dir(), ec);
        });
        return d;
    }();
    return dir;
}

using tessera::testing::PixelType;
void write_image(const fs::path& path, int w, int h, int nc, PixelType type, const void* data) {
    tessera::testing::write_test_image(path, w, h, nc, type, data);
}

float srgb_decode(double c) {
    return float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

TEST(MaterialsTexture, CheckerboardValuesAtKnownUv) {
    const auto t = make_spectrum_texture(texture(
        "checkerboard", {make_param("float", "uscale", {4}), make_param("float", "vscale", {2}),
                         make_param("spectrum", "tex1", {300, 0.2, 900, 0.2}),
                         make_param("rgb", "tex2", {0.8, 0.8, 0.8})}));
    // s = 4u, t = 2v: (0.1, 0.1) → (0.4, 0.2) even; (0.3, 0.1) → (1.2, 0.2) odd;
    // (0.3, 0.6) → (1.2, 1.2) even; (0.9, 0.9) → (3.6, 1.8) even; (0.6, 0.2) → (2.4, 0.4) even.
    EXPECT_FLOAT_EQ(value_at(*t, 0.1f, 0.1f), 0.2f);
    EXPECT_NEAR(value_at(*t, 0.3f, 0.1f), 0.8f, 1e-5f);
    EXPECT_FLOAT_EQ(value_at(*t, 0.3f, 0.6f), 0.2f);
    EXPECT_FLOAT_EQ(value_at(*t, 0.9f, 0.9f), 0.2f);
    EXPECT_NEAR(value_at(*t, 0.9f, 0.4f), 0.8f, 1e-5f);
    // Negative coordinates use floor, not truncation: s = −0.4 lies in cell −1 (odd).
    EXPECT_NEAR(value_at(*t, -0.1f, 0.1f), 0.8f, 1e-5f);
    // Defaults tex1 = 1, tex2 = 0 and udelta shifts by whole cells.
    const auto d =
        make_spectrum_texture(texture("checkerboard", {make_param("float", "udelta", {1})}));
    EXPECT_FLOAT_EQ(value_at(*d, 0.5f, 0.5f), 0.0f);
    EXPECT_FLOAT_EQ(value_at(*d, 0.5f, 1.5f), 1.0f);
}

TEST(MaterialsTexture, CheckerboardNestedTexturesAndFloatValues) {
    const auto inner =
        make_spectrum_texture(texture("constant", {make_param("float", "value", {0.3})}, "float"));
    EXPECT_FLOAT_EQ(value_at(*inner, 0.7f, 0.2f), 0.3f);
    TextureLookup lookup = [&](const std::string& n, const FileLoc&, TextureKind) {
        return n == "inner" ? inner : nullptr;
    };
    const auto t = make_spectrum_texture(
        texture("checkerboard",
                {make_param("texture", "tex2", {}, {"inner"}), make_param("float", "tex1", {0.9})},
                "float"),
        lookup);
    EXPECT_FLOAT_EQ(value_at(*t, 0.5f, 0.5f), 0.9f);
    EXPECT_FLOAT_EQ(value_at(*t, 1.5f, 0.5f), 0.3f);
}

TEST(MaterialsTexture, ScaleMixAndBilerp) {
    // Constant inputs: scale 0.4 × 0.5; mix (1 − 0.25)·0.2 + 0.25·0.6; bilerp at (¼, ¾).
    const auto scale = make_spectrum_texture(texture(
        "scale", {make_param("spectrum", "tex", {360, 0.4, 830, 0.4}), make_param("float", "scale", {0.5})}));
    EXPECT_FLOAT_EQ(value_at(*scale, 0.3f, 0.3f), 0.2f);
    const auto mix = make_spectrum_texture(texture(
        "mix", {make_param("float", "tex1", {0.2}), make_param("float", "tex2", {0.6}),
                make_param("float", "amount", {0.25})},
        "float"));
    EXPECT_FLOAT_EQ(value_at(*mix, 0.3f, 0.3f), 0.3f);
    const auto bilerp = make_spectrum_texture(texture(
        "bilerp", {make_param("float", "v00", {0.1}), make_param("float", "v10", {0.2}),
                   make_param("float", "v01", {0.3}), make_param("float", "v11", {0.4})},
        "float"));
    EXPECT_NEAR(value_at(*bilerp, 0.25f, 0.75f), 0.275f, 1e-6f);
    EXPECT_NEAR(value_at(*bilerp, 0.0f, 0.0f), 0.1f, 1e-6f);
    EXPECT_NEAR(value_at(*bilerp, 1.0f, 1.0f), 0.4f, 1e-6f);
    // pbrt-v4's defaults: scale 1 × tex 1; mix amount ½ of 0 and 1; bilerp (0, 1, 0, 1) = t.
    EXPECT_FLOAT_EQ(value_at(*make_spectrum_texture(texture("scale", {}, "float")), 0.5f, 0.5f), 1.0f);
    EXPECT_FLOAT_EQ(value_at(*make_spectrum_texture(texture("mix", {}, "float")), 0.5f, 0.5f), 0.5f);
    EXPECT_FLOAT_EQ(value_at(*make_spectrum_texture(texture("bilerp", {}, "float")), 0.2f, 0.7f), 0.7f);
}

TEST(MaterialsTexture, FloatParametersNameFloatTextures) {
    // A spectrum "scale"/"mix" texture: tex/tex1/tex2 name spectrum textures, scale/amount float
    // textures (pbrt-v4's separate namespaces), and the lookup is asked for the right kind.
    const auto half = make_spectrum_texture(texture("constant", {make_param("float", "value", {0.5})}, "float"));
    const auto spec = make_spectrum_texture(texture("constant", {make_param("spectrum", "value", {360, 0.8, 830, 0.8})}));
    std::vector<std::pair<std::string, TextureKind>> asked;
    TextureLookup lookup = [&](const std::string& n, const FileLoc&, TextureKind k) -> SpectrumTexturePtr {
        asked.emplace_back(n, k);
        if (n != "x") return nullptr;
        return k == TextureKind::kFloat ? half : spec;
    };
    const auto s = make_spectrum_texture(
        texture("scale", {make_param("texture", "tex", {}, {"x"}), make_param("texture", "scale", {}, {"x"})}),
        lookup);
    EXPECT_FLOAT_EQ(value_at(*s, 0.1f, 0.1f), 0.4f);
    ASSERT_EQ(asked.size(), 2u);  // one of each kind (argument evaluation order is unspecified)
    EXPECT_NE(asked[0].second, asked[1].second);
    const auto m = make_spectrum_texture(
        texture("mix", {make_param("texture", "tex2", {}, {"x"}), make_param("texture", "amount", {}, {"x"})}),
        lookup);
    EXPECT_FLOAT_EQ(value_at(*m, 0.1f, 0.1f), 0.4f);  // ½·0 + ½·0.8
    // An unknown name is an error naming the kind that was looked for.
    try {
        make_spectrum_texture(texture("scale", {make_param("texture", "scale", {}, {"nope"})}), lookup);
        FAIL() << "expected a SceneError";
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("no float texture named \"nope\""), std::string::npos) << e.what();
    }
}

TEST(MaterialsTexture, UnsupportedClassNamesTheClass) {
    try {
        make_spectrum_texture(texture("wrinkled", {}));
        FAIL() << "expected a SceneError";
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("\"wrinkled\" is not supported"), std::string::npos) << e.what();
    }
}

// 2×2 float EXR, grey texels (exact spectra): row 0 (top) = 0.1 0.2, row 1 = 0.3 0.4.
fs::path grey_exr() {
    const fs::path p = scratch_dir() / "grey.exr";
    const float px[] = {0.1f, 0.1f, 0.1f, 0.2f, 0.2f, 0.2f, 0.3f, 0.3f, 0.3f, 0.4f, 0.4f, 0.4f};
    write_image(p, 2, 2, 3, PixelType::kFloat, px);
    return p;
}

TEST(MaterialsTexture, ImagemapBilinearLookup) {
    const RgbImage img = read_rgb_image(grey_exr().string(), *ColorEncoding::parse("sRGB"));
    ASSERT_EQ(img.width, 2);
    EXPECT_FLOAT_EQ(img.texel(1, 1).y, 0.4f);  // float files are not decoded
    const ImageSpectrumTexture t(img, {});
    // uv (0, 0) is the bottom-left corner: texel centres at u, v ∈ {0.25, 0.75}.
    EXPECT_NEAR(value_at(t, 0.25f, 0.75f), 0.1f, 1e-5f);
    EXPECT_NEAR(value_at(t, 0.75f, 0.75f), 0.2f, 1e-5f);
    EXPECT_NEAR(value_at(t, 0.25f, 0.25f), 0.3f, 1e-5f);
    EXPECT_NEAR(value_at(t, 0.75f, 0.25f), 0.4f, 1e-5f);
    EXPECT_NEAR(value_at(t, 0.5f, 0.5f), 0.25f, 1e-5f);  // mean of four
    // A quarter of the way from texel (0,0) towards (1,0): 0.75·0.1 + 0.25·0.2.
    EXPECT_NEAR(value_at(t, 0.375f, 0.75f), 0.125f, 1e-5f);
    // u = 0.25, v between rows: 0.6·0.1 + 0.4·0.3 at v = 0.75 − 0.4·0.5.
    EXPECT_NEAR(value_at(t, 0.25f, 0.55f), 0.18f, 1e-5f);
    EXPECT_NEAR(t.rgb({0.5f, 0.5f}).x, 0.25f, 1e-6f);
    // Point filtering takes the texel under the point.
    ImageTextureOptions point;
    point.filter = MipFilter::kPoint;
    EXPECT_NEAR(value_at(ImageSpectrumTexture(img, point), 0.45f, 0.55f), 0.1f, 1e-5f);
}

TEST(MaterialsTexture, ImagemapWrapModes) {
    const RgbImage img = read_rgb_image(grey_exr().string(), *ColorEncoding::parse("linear"));
    auto with = [&](WrapMode w) {
        ImageTextureOptions o;
        o.wrap = w;
        return ImageSpectrumTexture(img, o);
    };
    // u = −0.25 is the centre of texel column −1; v = 0.75 the top row.
    EXPECT_NEAR(value_at(with(WrapMode::kRepeat), -0.25f, 0.75f), 0.2f, 1e-5f);
    EXPECT_NEAR(value_at(with(WrapMode::kClamp), -0.25f, 0.75f), 0.1f, 1e-5f);
    EXPECT_NEAR(value_at(with(WrapMode::kBlack), -0.25f, 0.75f), 0.0f, 1e-6f);
    // At u = 0 the lookup straddles column −1 and 0 equally.
    EXPECT_NEAR(value_at(with(WrapMode::kRepeat), 0.0f, 0.75f), 0.15f, 1e-5f);
    EXPECT_NEAR(value_at(with(WrapMode::kClamp), 0.0f, 0.75f), 0.1f, 1e-5f);
    EXPECT_NEAR(value_at(with(WrapMode::kBlack), 0.0f, 0.75f), 0.05f, 1e-5f);
    // Repeat is periodic in whole uv units.
    EXPECT_NEAR(value_at(with(WrapMode::kRepeat), 3.75f, -1.75f), 0.4f, 1e-5f);
}

TEST(MaterialsTexture, ImagemapSrgbDecodingOf8BitFiles) {
    const fs::path p = scratch_dir() / "grey8.png";
    const unsigned char px[] = {128, 128, 128, 255, 255, 255, 0, 0, 0, 64, 64, 64};
    write_image(p, 2, 2, 3, PixelType::kUint8, px);
    const auto srgb = make_spectrum_texture(
        texture("imagemap", {make_param("string", "filename", {}, {"grey8.png"},
                                        (scratch_dir() / "scene.pbrt").string())}));
    EXPECT_NEAR(value_at(*srgb, 0.25f, 0.75f), srgb_decode(128 / 255.0), 1e-5f);
    EXPECT_NEAR(value_at(*srgb, 0.25f, 0.75f), 0.2158605f, 1e-5f);
    EXPECT_NEAR(value_at(*srgb, 0.75f, 0.75f), 1.0f, 1e-6f);
    EXPECT_NEAR(value_at(*srgb, 0.25f, 0.25f), 0.0f, 1e-6f);
    EXPECT_NEAR(value_at(*srgb, 0.75f, 0.25f), srgb_decode(64 / 255.0), 1e-5f);
    const auto linear = make_spectrum_texture(
        texture("imagemap", {make_param("string", "filename", {}, {"grey8.png"},
                                        (scratch_dir() / "scene.pbrt").string()),
                             make_param("string", "encoding", {}, {"linear"})}));
    EXPECT_NEAR(value_at(*linear, 0.25f, 0.75f), 128 / 255.0f, 1e-5f);
    const auto gamma = make_spectrum_texture(
        texture("imagemap", {make_param("string", "filename", {}, {"grey8.png"},
                                        (scratch_dir() / "scene.pbrt").string()),
                             make_param("string", "encoding", {}, {"gamma 2.2"})}));
    EXPECT_NEAR(value_at(*gamma, 0.25f, 0.75f), std::pow(128 / 255.0f, 2.2f), 1e-5f);
    // scale then invert: 1 − 0.5·v.
    const auto inv = make_spectrum_texture(
        texture("imagemap", {make_param("string", "filename", {}, {"grey8.png"},
                                        (scratch_dir() / "scene.pbrt").string()),
                             make_param("float", "scale", {0.5}), bool_param("invert", true)}));
    EXPECT_NEAR(value_at(*inv, 0.75f, 0.75f), 0.5f, 1e-5f);
    EXPECT_NEAR(value_at(*inv, 0.25f, 0.75f), 1 - 0.5f * srgb_decode(128 / 255.0), 1e-5f);
}

// The sensor RGB (D65, CIE 1931, normalised as the fit) of a texture's value at uv.
Vec3d reflectance_rgb(const SpectrumTexture& t, float u, float v) {
    Vec3d xyz{0, 0, 0};
    for (int l = 360; l <= 830; ++l)
        xyz += cie_xyz_bar(l) * (double(value_at(t, u, v, float(l))) * cie_d65().eval(float(l)));
    return xyz_to_linear_srgb(xyz * (1.0 / spectrum_to_xyz_sum(cie_d65()).y));
}

TEST(MaterialsTexture, ImagemapColourTexelsBecomeMatchingSpectra) {
    const fs::path p = scratch_dir() / "colour8.png";
    const unsigned char px[] = {200, 40, 30, 20, 160, 60, 50, 70, 220, 250, 240, 10};
    write_image(p, 2, 2, 3, PixelType::kUint8, px);
    const RgbImage img = read_rgb_image(p.string(), *ColorEncoding::parse("sRGB"));
    const ImageSpectrumTexture t(img, {});
    const float uv[4][2] = {{0.25f, 0.75f}, {0.75f, 0.75f}, {0.25f, 0.25f}, {0.75f, 0.25f}};
    for (int i = 0; i < 4; ++i) {
        const Vec3d rgb = reflectance_rgb(t, uv[i][0], uv[i][1]);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(rgb[c], srgb_decode(px[3 * i + c] / 255.0), 2e-3) << i << " " << c;
    }
    // Bilinear filtering interpolates the RGB, which then becomes a spectrum (pbrt-v4).
    const Vec3d mid = reflectance_rgb(t, 0.5f, 0.75f);
    EXPECT_NEAR(mid.x, 0.5 * (srgb_decode(200 / 255.0) + srgb_decode(20 / 255.0)), 3e-3);
}

TEST(MaterialsTexture, ImagemapManyColoursEachMatchTheirRgb) {
    // Every texel colour goes through the RGB → spectrum table (no palette, no quantisation).
    // A power-of-2 size: pbrt-v4 resamples other sizes up, so their texels are not the file's.
    RgbImage img;
    img.width = img.height = 128;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    for (int i = 0; i < 3 * 128 * 128; ++i) img.rgb.push_back(u01(rng));
    const ImageSpectrumTexture t(img, {});
    for (int k = 0; k < 20; ++k) {
        const int x = k * 5, y = (k * 37) % 100;
        const Vec3f want = img.texel(x, y);
        const float u = (x + 0.5f) / 128, v = 1 - (y + 0.5f) / 128;
        const Vec3d got = reflectance_rgb(t, u, v);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 5e-3) << k << " " << c;
    }
}

TEST(MaterialsTexture, FactoryErrors) {
    EXPECT_THROW(make_spectrum_texture(texture("marble", {})), SceneError);
    EXPECT_THROW(make_spectrum_texture(texture("imagemap", {})), SceneError);
    EXPECT_THROW(make_spectrum_texture(texture(
                     "imagemap", {make_param("string", "filename", {}, {"does-not-exist.png"},
                                             (scratch_dir() / "scene.pbrt").string())})),
                 SceneError);
    EXPECT_THROW(make_spectrum_texture(
                     texture("checkerboard", {make_param("string", "mapping", {}, {"spherical"})})),
                 SceneError);
    EXPECT_THROW(
        make_spectrum_texture(texture("checkerboard", {make_param("integer", "dimension", {3})})),
        SceneError);
    grey_exr();
    EXPECT_THROW(make_spectrum_texture(
                     texture("imagemap", {make_param("string", "filename", {}, {"grey.exr"},
                                                     (scratch_dir() / "scene.pbrt").string()),
                                          make_param("string", "wrap", {}, {"mirror"})})),
                 SceneError);
    try {
        make_spectrum_texture(texture("marble", {}));
    } catch (const SceneError& e) {
        EXPECT_NE(e.message().find("imagemap"), std::string::npos) << e.message();
        EXPECT_EQ(e.loc().line, 4);
    }
}

}  // namespace
}  // namespace tessera
