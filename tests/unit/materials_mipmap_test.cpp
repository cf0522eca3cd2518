// pbrt-v4's MIP pyramid and filters (materials/mipmap.h): hand-computed levels, the resampling
// of non-power-of-2 images, level selection from a footprint against pbrt-v4's formula, EWA,
// and the filtered checkerboard weight.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>

#include <cmath>
#include <random>

#include "materials/mipmap.h"
#include "materials/textures.h"

namespace tessera {
namespace {

/// An image whose red channel is v, green 2v and blue 0 (channels kept apart).
std::vector<float> rgb_of(const std::vector<float>& v) {
    std::vector<float> out;
    for (float x : v) {
        out.push_back(x);
        out.push_back(2 * x);
        out.push_back(0);
    }
    return out;
}

TEST(MipMap, PowerOfTwoPyramidIsBoxFiltered) {
    // 4×2: [1 2 3 4; 5 6 7 8] (row 0 on top).
    const RgbMipMap m(4, 2, rgb_of({1, 2, 3, 4, 5, 6, 7, 8}), WrapMode::kRepeat);
    ASSERT_EQ(m.levels(), 3);  // 1 + log2(max(4, 2))
    EXPECT_EQ(m.level(1).width, 2);
    EXPECT_EQ(m.level(1).height, 1);
    EXPECT_EQ(m.level(2).width, 1);
    EXPECT_EQ(m.level(2).height, 1);
    EXPECT_FLOAT_EQ(m.texel(0, 2, 1).x, 7);
    // Level 1: 2×2 means (1+2+5+6)/4, (3+4+7+8)/4.
    EXPECT_FLOAT_EQ(m.texel(1, 0, 0).x, 3.5f);
    EXPECT_FLOAT_EQ(m.texel(1, 1, 0).x, 5.5f);
    EXPECT_FLOAT_EQ(m.texel(1, 1, 0).y, 11.0f);
    EXPECT_FLOAT_EQ(m.texel(1, 1, 0).z, 0.0f);
    // Level 2 from a 2×1 level: the single row counts twice, (3.5 + 5.5 + 3.5 + 5.5)/4.
    EXPECT_FLOAT_EQ(m.texel(2, 0, 0).x, 4.5f);
    // A column image (1×4) halves only in y: [1;2;3;4] → [1.5;3.5] → [2.5].
    const RgbMipMap c(1, 4, rgb_of({1, 2, 3, 4}), WrapMode::kClamp);
    ASSERT_EQ(c.levels(), 3);
    EXPECT_FLOAT_EQ(c.texel(1, 0, 1).x, 3.5f);
    EXPECT_FLOAT_EQ(c.texel(2, 0, 0).x, 2.5f);
}

double windowed_sinc_ref(double x) {  // Lanczos: sinc(x)·sinc(x/2), |x| ≤ 2
    if (std::abs(x) > 2) return 0;
    const auto sinc = [](double y) { return y == 0 ? 1.0 : std::sin(M_PI * y) / (M_PI * y); };
    return sinc(x) * sinc(x / 2);
}

TEST(MipMap, NonPowerOfTwoIsResampledUpWithLanczosWeights) {
    // resample_weights(3, 4): output texel i centred at (i + ½)·3/4 takes 4 source texels from
    // ⌊centre − 2 + ½⌋ with normalised sinc(x)·sinc(x/2) weights.
    const auto w = resample_weights(3, 4);
    ASSERT_EQ(w.size(), 4u);
    for (int i = 0; i < 4; ++i) {
        const double centre = (i + 0.5) * 3 / 4;
        EXPECT_EQ(w[size_t(i)].first, int(std::floor(centre - 2 + 0.5))) << i;
        double ref[4], sum = 0;
        for (int j = 0; j < 4; ++j) sum += ref[j] = windowed_sinc_ref(w[size_t(i)].first + j + 0.5 - centre);
        for (int j = 0; j < 4; ++j) EXPECT_NEAR(w[size_t(i)].w[j], ref[j] / sum, 1e-6) << i << " " << j;
    }
    // A 3×1 ramp [0 3 6] under clamp becomes a 4×1 level 0: each output the weighted clamped
    // sources (y is 1 → 1, the identity up to sinc(±1) ≈ 0 in float), clamped at 0.
    const std::vector<float> src = {0, 3, 6};
    const RgbMipMap m(3, 1, rgb_of(src), WrapMode::kClamp);
    ASSERT_EQ(m.level(0).width, 4);
    ASSERT_EQ(m.level(0).height, 1);
    ASSERT_EQ(m.levels(), 3);
    for (int i = 0; i < 4; ++i) {
        double v = 0;
        for (int j = 0; j < 4; ++j)
            v += w[size_t(i)].w[j] * src[size_t(std::clamp(w[size_t(i)].first + j, 0, 2))];
        EXPECT_NEAR(m.texel(0, i, 0).x, std::max(0.0, v), 1e-5) << i;
    }
    // The ends overshoot the ramp (a sinc filter rings): pbrt-v4 keeps that, clamped at 0.
    EXPECT_LT(m.texel(0, 0, 0).x, 0.3f);
    // A constant image stays constant through the resampling (normalised weights).
    const RgbMipMap k(5, 3, rgb_of(std::vector<float>(15, 0.25f)), WrapMode::kRepeat);
    EXPECT_EQ(k.level(0).width, 8);
    EXPECT_EQ(k.level(0).height, 4);
    for (int l = 0; l < k.levels(); ++l)
        for (int y = 0; y < k.level(l).height; ++y)
            for (int x = 0; x < k.level(l).width; ++x)
                ASSERT_NEAR(k.texel(l, x, y).x, 0.25f, 1e-6f) << l << " " << x << " " << y;
}

TEST(MipMap, WrapModesOfTexelLookups) {
    const RgbMipMap r(4, 2, rgb_of({1, 2, 3, 4, 5, 6, 7, 8}), WrapMode::kRepeat);
    const RgbMipMap c(4, 2, rgb_of({1, 2, 3, 4, 5, 6, 7, 8}), WrapMode::kClamp);
    const RgbMipMap b(4, 2, rgb_of({1, 2, 3, 4, 5, 6, 7, 8}), WrapMode::kBlack);
    EXPECT_FLOAT_EQ(r.texel(0, -1, 0).x, 4);
    EXPECT_FLOAT_EQ(r.texel(0, 5, -1).x, 6);
    EXPECT_FLOAT_EQ(c.texel(0, -1, 0).x, 1);
    EXPECT_FLOAT_EQ(c.texel(0, 9, 7).x, 8);
    EXPECT_FLOAT_EQ(b.texel(0, -1, 0).x, 0);
    EXPECT_FLOAT_EQ(b.texel(0, 3, 1).x, 8);
}

/// pbrt-v4's level for the non-EWA filters: nLevels − 1 + log2(max(2·max|d|, 1e-8)).
float pbrt_level(int n_levels, float a, float b, float c, float d) {
    const float width = 2 * std::max({std::abs(a), std::abs(b), std::abs(c), std::abs(d)});
    return float(n_levels - 1) + std::log2(std::max(width, 1e-8f));
}

TEST(MipMap, LevelSelectionFollowsTheFootprint) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    std::vector<float> v(16 * 16);
    for (float& x : v) x = uni(rng);
    const RgbMipMap m(16, 16, rgb_of(v), WrapMode::kRepeat);
    ASSERT_EQ(m.levels(), 5);
    // A footprint of 1/16 in s (one texel of level 0) and less in t: width 1/8, level 1.
    EXPECT_FLOAT_EQ(m.level_for(1.0f / 16, 0, 0, 1.0f / 32), 1.0f);
    EXPECT_FLOAT_EQ(m.level_for(0, 0, 0, 0), 4 + std::log2(1e-8f));
    for (int k = 0; k < 2000; ++k) {
        const float s = uni(rng) * 3 - 1, t = uni(rng) * 3 - 1;
        const float scale = std::exp2(-8 * uni(rng));
        const float a = (uni(rng) - 0.5f) * scale, b = (uni(rng) - 0.5f) * scale;
        const float c = (uni(rng) - 0.5f) * scale, d = (uni(rng) - 0.5f) * scale;
        const float level = pbrt_level(m.levels(), a, b, c, d);
        ASSERT_FLOAT_EQ(m.level_for(a, b, c, d), level);
        const Vec3f bil = m.filter(MipFilter::kBilinear, 8, s, t, a, b, c, d);
        const Vec3f tri = m.filter(MipFilter::kTrilinear, 8, s, t, a, b, c, d);
        const Vec3f pt = m.filter(MipFilter::kPoint, 8, s, t, a, b, c, d);
        if (level >= 4) {  // wider than the image: the 1×1 level
            ASSERT_EQ(bil.x, m.texel(4, 0, 0).x);
            ASSERT_EQ(tri.x, m.texel(4, 0, 0).x);
            ASSERT_EQ(pt.x, m.texel(4, 0, 0).x);
            continue;
        }
        const int il = std::max(0, int(std::floor(level)));
        ASSERT_EQ(bil.x, m.bilerp(il, s, t).x) << level;
        const float frac = level - float(il);
        const float tri_ref = il == 0 ? m.bilerp(0, s, t).x
                                      : (1 - frac) * m.bilerp(il, s, t).x + frac * m.bilerp(il + 1, s, t).x;
        ASSERT_NEAR(tri.x, tri_ref, 1e-6f) << level;
        const int res = m.level(il).width;
        ASSERT_EQ(pt.x, m.texel(il, int(std::round(s * float(res) - 0.5f)),
                                int(std::round(t * float(res) - 0.5f))).x);
    }
}

TEST(MipMap, EwaWeightsAndConstantImages) {
    // pbrt-v4's MIPFilterLUT values, as printed in its source (mipmap.cpp).
    EXPECT_NEAR(ewa_weight(0), 0.864664733f, 1e-7f);
    EXPECT_NEAR(ewa_weight(1), 0.849040031f, 1e-7f);
    EXPECT_NEAR(ewa_weight(2), 0.83365953f, 1e-7f);
    EXPECT_NEAR(ewa_weight(126), 0.0021481365f, 1e-8f);
    EXPECT_EQ(ewa_weight(127), 0.0f);
    // EWA of a constant image is the constant, whatever the ellipse (normalised weights).
    const RgbMipMap k(8, 8, rgb_of(std::vector<float>(64, 0.3f)), WrapMode::kRepeat);
    for (float scale : {0.0f, 0.001f, 0.02f, 0.2f, 3.0f})
        EXPECT_NEAR(k.filter(MipFilter::kEwa, 8, 0.3f, 0.6f, scale, 0.1f * scale, -0.05f * scale,
                             0.5f * scale).x,
                    0.3f, 1e-6f)
            << scale;
    // A 1-texel checker seen through a footprint of several texels averages to ½.
    std::vector<float> checks(64 * 64);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) checks[size_t(y * 64 + x)] = float((x + y) & 1);
    const RgbMipMap cm(64, 64, rgb_of(checks), WrapMode::kRepeat);
    EXPECT_NEAR(cm.filter(MipFilter::kEwa, 8, 0.37f, 0.61f, 0.1f, 0.02f, -0.01f, 0.05f).x, 0.5f,
                0.02f);
    // Zero footprint: bilinear at level 0.
    EXPECT_EQ(cm.filter(MipFilter::kEwa, 8, 0.37f, 0.61f, 0, 0, 0, 0).x, cm.bilerp(0, 0.37f, 0.61f).x);
}

TEST(MipMap, EightBitLevelsAreStoredAsCodesAgain) {
    // pbrt-v4 keeps each level in the file's pixel format: an 8-bit sRGB file's levels are
    // averaged in linear, then stored as the nearest sRGB code.
    const ColorEncoding srgb = *ColorEncoding::parse("sRGB");
    const ColorEncoding lin = *ColorEncoding::parse("linear");
    for (int c = 0; c < 256; ++c) {  // decoded codes are stored as themselves
        ASSERT_EQ(srgb.quantize8(srgb.to_linear(float(c) / 255)), srgb.to_linear(float(c) / 255)) << c;
        ASSERT_EQ(lin.quantize8(float(c) / 255), float(c) / 255) << c;
    }
    RgbImage img;
    img.width = 2;
    img.height = 1;
    img.rgb = {srgb.to_linear(0), srgb.to_linear(0), srgb.to_linear(0), 1, 1, 1};
    img.eight_bit = true;
    img.encoding = srgb;
    const ImageSpectrumTexture t(img, {});
    // Level 1: the linear mean ½ is sRGB 0.7354 → code round(187.5…) = 188 → 0.5029.
    const float stored = t.mipmap().texel(1, 0, 0).x;
    EXPECT_EQ(stored, srgb.to_linear(188.0f / 255));
    EXPECT_NEAR(stored, 0.5029f, 1e-4f);
    img.eight_bit = false;  // a float file keeps the exact mean
    EXPECT_EQ(ImageSpectrumTexture(img, {}).mipmap().texel(1, 0, 0).x, 0.5f);
}

TEST(MipMap, Decode8TableGivesTheEncodingsOwnFloats) {
    // The table behind 8-bit texture loading: the same bits as ColorEncoding's to_linear and
    // quantize8, for every code and for values between codes, in every encoding.
    for (const char* name : {"sRGB", "linear", "gamma 2.2"}) {
        const ColorEncoding e = *ColorEncoding::parse(name);
        const Decode8Table t(e);
        for (int c = 0; c < 256; ++c) {
            const float v = float(c) / 255;
            ASSERT_EQ(std::bit_cast<uint32_t>(t.to_linear(v)), std::bit_cast<uint32_t>(e.to_linear(v)))
                << name << " code " << c;
        }
        uint32_t state = 12345;
        for (int i = 0; i < 20000; ++i) {
            state = state * 1664525u + 1013904223u;
            const float v = float(state >> 8) * 0x1p-24f * 1.1f;  // [0, 1.1): off-code values too
            ASSERT_EQ(std::bit_cast<uint32_t>(t.to_linear(v)), std::bit_cast<uint32_t>(e.to_linear(v)))
                << name << " " << v;
            ASSERT_EQ(std::bit_cast<uint32_t>(t.quantize8(v)), std::bit_cast<uint32_t>(e.quantize8(v)))
                << name << " " << v;
        }
    }
}

TEST(MipMap, CheckerboardWeightFiltersOverTheFootprint) {
    // Zero footprint: the parity of ⌊s⌋ + ⌊t⌋ (0 → tex1, 1 → tex2).
    EXPECT_EQ(checkerboard_weight(0.5f, 0.5f, 0, 0), 0.0f);
    EXPECT_EQ(checkerboard_weight(1.5f, 0.5f, 0, 0), 1.0f);
    EXPECT_EQ(checkerboard_weight(-0.5f, 0.5f, 0, 0), 1.0f);
    EXPECT_EQ(checkerboard_weight(-0.5f, -0.5f, 0, 0), 0.0f);
    // A footprint inside one check keeps it.
    EXPECT_EQ(checkerboard_weight(0.5f, 0.5f, 0.1f, 0.1f), 0.0f);
    // The 1D filtered value is the triangle-filtered ±1 square wave: compare by quadrature.
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    for (int k = 0; k < 200; ++k) {
        const float s = uni(rng) * 10 - 5, t = uni(rng) * 10 - 5;
        const float ds = 0.05f + uni(rng), dt = 0.05f + uni(rng);
        const auto filtered = [](double x, double r) {  // ∫ tri(y; r) · (±1)(x + y) dy
            const int n = 4000;
            double sum = 0, wsum = 0;
            for (int i = 0; i < n; ++i) {
                const double y = -r + (i + 0.5) * 2 * r / n;
                const double w = r - std::abs(y);
                sum += w * (1 - 2 * (int64_t(std::floor(x + y)) & 1));
                wsum += w;
            }
            return sum / wsum;
        };
        const double ref = 0.5 - filtered(s, 1.5 * ds) * filtered(t, 1.5 * dt) / 2;
        ASSERT_NEAR(checkerboard_weight(s, t, ds, dt), ref, 2e-3) << s << " " << t;
    }
    // A footprint of many checks: grey.
    EXPECT_NEAR(checkerboard_weight(0.3f, 0.7f, 40, 40), 0.5f, 1e-3f);
}

}  // namespace
}  // namespace tessera
