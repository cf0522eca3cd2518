// Unit tests of the image ("infinite" with filename) light: pbrt-v4's equal-area octahedral map,
// nearest-texel emission, the sampling density against pdf_direction, an importance-sampled
// integral against the exact texel sum, and the upper-hemisphere illuminance used by
// "float illuminance".
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "lights/image_infinite_light.h"

namespace tessera {
namespace {

using Rgb = std::array<float, 3>;

TEST(EqualAreaMap, KnownPointsAndRoundTrip) {
    auto expect_dir = [](float u, float v, Vec3f want) {
        const Vec3f d = equal_area_square_to_sphere(u, v);
        EXPECT_NEAR(d.x, want.x, 1e-6f) << u << " " << v;
        EXPECT_NEAR(d.y, want.y, 1e-6f) << u << " " << v;
        EXPECT_NEAR(d.z, want.z, 1e-6f) << u << " " << v;
    };
    expect_dir(0.5f, 0.5f, {0, 0, 1});   // centre: +z
    expect_dir(0.0f, 0.0f, {0, 0, -1});  // corners: −z
    expect_dir(1.0f, 1.0f, {0, 0, -1});
    expect_dir(1.0f, 0.5f, {1, 0, 0});   // edge midpoints: the equator
    expect_dir(0.5f, 1.0f, {0, 1, 0});
    expect_dir(0.0f, 0.5f, {-1, 0, 0});
    std::mt19937 g(3);
    std::uniform_real_distribution<float> u01(0, 1);
    for (int i = 0; i < 100000; ++i) {
        const float u = u01(g), v = u01(g);
        const Vec3f d = equal_area_square_to_sphere(u, v);
        ASSERT_NEAR(length(d), 1.0f, 1e-5f);
        const Vec2f back = equal_area_sphere_to_square(d);
        ASSERT_NEAR(back.x, u, 2e-5f);
        ASSERT_NEAR(back.y, v, 2e-5f);
    }
}

TEST(EqualAreaMap, PreservesArea) {
    // Equal areas of the square → equal solid angles: the fraction of a uniform grid landing in
    // a spherical cap of height h is h/2, and the mean of cos⁺ about any axis is 1/4.
    const int n = 1024;
    const Vec3f axes[] = {{0, 0, 1}, {1, 0, 0}, normalize(Vec3f{0.3f, -0.8f, 0.5f})};
    for (const Vec3f& a : axes) {
        double cap = 0, cos_plus = 0;
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const float c = dot(equal_area_square_to_sphere((x + 0.5f) / n, (y + 0.5f) / n), a);
                cap += c > 0.6f;
                cos_plus += std::max(0.0f, c);
            }
        EXPECT_NEAR(cap / (double(n) * n), 0.2, 1e-3);  // the rim of the cap is cut by grid cells
        EXPECT_NEAR(cos_plus / (double(n) * n), 0.25, 2e-5);
    }
}

/// A map with one hot texel, a warm quarter and a dim remainder.
std::vector<Rgb> test_map(int n) {
    std::vector<Rgb> m(size_t(n) * n, Rgb{0.05f, 0.05f, 0.05f});
    for (int y = 0; y < n / 2; ++y)
        for (int x = 0; x < n / 2; ++x) m[size_t(y) * n + x] = {0.8f, 0.5f, 0.2f};
    m[size_t(5) * n + 11] = {50, 40, 30};
    return m;
}

TEST(ImageInfiniteLight, EmissionIsTheNearestTexel) {
    const int n = 16;
    const auto map = test_map(n);
    const ImageInfiniteLight light(map, n, 1.0f, Transform(), 1.0f);
    const SampledWavelengths wl = SampledWavelengths::sample_uniform(0.37f);
    // Every point of texel (11, 5) — not only its centre — has the texel's emission, and the
    // neighbouring dim texel has its own (no interpolation).
    const SampledSpectrum hot = light.Le(equal_area_square_to_sphere(11.5f / n, 5.5f / n), wl);
    for (float f : {0.05f, 0.5f, 0.95f}) {
        const SampledSpectrum s = light.Le(equal_area_square_to_sphere((11 + f) / n, (5 + f) / n), wl);
        for (int i = 0; i < kSpectrumSamples; ++i) EXPECT_FLOAT_EQ(s[i], hot[i]);
    }
    const SampledSpectrum dim = light.Le(equal_area_square_to_sphere(12.5f / n, 5.5f / n), wl);
    for (int i = 0; i < kSpectrumSamples; ++i) EXPECT_LT(dim[i] * 100, hot[i]);
}

TEST(ImageInfiniteLight, SampledPdfMatchesPdfDirectionAndIntegralIsExact) {
    // ∫ Le(ω) dω over the sphere = Σ texels Le·4π/n² (nearest emission, equal-area texels);
    // the importance-sampled estimate E[Le/pdf] must agree within its standard error, and every
    // sample's pdf must equal pdf_direction of its direction.
    const int n = 32;
    const auto map = test_map(n);
    const Transform rot = Transform::rotate(37.0, Vec3d{1, 2, 3});
    const ImageInfiniteLight light(map, n, 1.0f, rot, 1.0f);
    const SampledWavelengths wl = SampledWavelengths::sample_uniform(0.61f);
    double exact = 0;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
            exact += light.Le(rot.vector(equal_area_square_to_sphere((x + 0.5f) / n, (y + 0.5f) / n)), wl)[0];
    exact *= 4 * kPi / (double(n) * n);
    std::mt19937 g(11);
    std::uniform_real_distribution<float> u01(0, 1);
    const int samples = 400000;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < samples; ++i) {
        LightSample ls;
        ASSERT_TRUE(light.sample_li({0, 0, 0}, u01(g), u01(g), wl, ls));
        ASSERT_NEAR(light.pdf_direction(ls.wi), ls.pdf, 1e-4f * ls.pdf);
        ASSERT_TRUE(ls.at_infinity);
        const double v = ls.L[0] / ls.pdf;
        sum += v;
        sum2 += v * v;
    }
    const double mean = sum / samples;
    const double se = std::sqrt((sum2 / samples - mean * mean) / samples);
    EXPECT_LT(std::abs(mean - exact), 4 * se) << "mean " << mean << " exact " << exact << " se " << se;
    EXPECT_LT(se, 0.01 * exact);  // importance sampling by luminance: low variance
}

TEST(ImageInfiniteLight, UpperHemisphereIlluminance) {
    // Constant luminance L: E = π L; only the upper hemisphere (z > 0) counts.
    const int n = 64;
    std::vector<Rgb> ones(size_t(n) * n, Rgb{1, 1, 1});
    EXPECT_NEAR(ImageInfiniteLight::upper_hemisphere_illuminance(ones, n), kPi, 2e-3);
    std::vector<Rgb> half(size_t(n) * n);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const float z = equal_area_square_to_sphere((x + 0.5f) / n, (y + 0.5f) / n).z;
            half[size_t(y) * n + x] = z > 0 ? Rgb{0, 0, 0} : Rgb{5, 5, 5};
        }
    // Only the lower half is lit: just the texels cut by the horizon contribute, with cos ≈ 0
    // there (< 0.5 % of the 5π the same texels would give from above).
    EXPECT_LT(ImageInfiniteLight::upper_hemisphere_illuminance(half, n), 5e-3 * 5 * kPi);
    // Pure green: luminance weight 0.7152.
    std::vector<Rgb> green(size_t(n) * n, Rgb{0, 1, 0});
    EXPECT_NEAR(ImageInfiniteLight::upper_hemisphere_illuminance(green, n), 0.7152 * kPi, 2e-3);
}

}  // namespace
}  // namespace tessera
