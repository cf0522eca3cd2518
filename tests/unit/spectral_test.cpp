// Unit tests of the spectral module: wavelength sampling, scene spectra, colorimetry, colour
// spaces and RGB → spectrum, checked against pbrt-v4's published numbers and analytic properties
// (the comparison with pbrt-v4's own spectra is spectral_rgb_table_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "spectral/color.h"
#include "spectral/rgb_spectrum.h"
#include "spectral/sampled.h"
#include "spectral/spectrum.h"
#include "tessera_tables.inc"

namespace tessera {
namespace {

// A spectrum times the CIE D65 table, i.e. what a reflectance looks like under D65.
class UnderD65 final : public Spectrum {
  public:
    explicit UnderD65(const Spectrum& s) : s_(s) {}
    float eval(float l) const override { return s_.eval(l) * cie_d65().eval(l); }
    float max_value() const override { return s_.max_value() * cie_d65().max_value(); }

  private:
    const Spectrum& s_;
};

// Linear sRGB of a reflectance under D65, normalised so the constant 1 gives (1, 1, 1).
Vec3d reflectance_srgb(const Spectrum& s) {
    return xyz_to_linear_srgb(spectrum_to_xyz_sum(UnderD65(s)) /
                              spectrum_to_photometric(cie_d65()));
}

// Linear sRGB of an emitter normalised to luminance 1, as a pbrt light with scale 1 renders.
Vec3d normalised_emitter_srgb(const Spectrum& s) {
    return xyz_to_linear_srgb(spectrum_to_xyz_sum(s) / spectrum_to_photometric(s));
}

void expect_vec_near(const Vec3d& a, const Vec3d& b, double tol, const std::string& what = "") {
    EXPECT_NEAR(a.x, b.x, tol) << what;
    EXPECT_NEAR(a.y, b.y, tol) << what;
    EXPECT_NEAR(a.z, b.z, tol) << what;
}

Vec3d cmf_column_sums() {
    Vec3d s;
    const int n = int(std::size(tables::k_cie_xyz_1931)) / tables::k_cie_xyz_1931_columns;
    for (int i = 0; i < n; ++i) {
        const double* row = &tables::k_cie_xyz_1931[i * tables::k_cie_xyz_1931_columns];
        s += Vec3d(row[1], row[2], row[3]);
    }
    return s;
}

// ---- colorimetry ----

TEST(SpectralColor, D65ChromaticityWith1931Observer) {
    const Vec3d xyz = spectrum_to_xyz_sum(cie_d65());
    const double sum = xyz.x + xyz.y + xyz.z;
    EXPECT_NEAR(xyz.x / sum, 0.3127, 2e-4);
    EXPECT_NEAR(xyz.y / sum, 0.3290, 2e-4);
}

TEST(SpectralColor, ConstantSpectrumXyzIsCmfColumnSumsTimesValue) {
    const Vec3d expected = cmf_column_sums() * double(0.25f);
    expect_vec_near(spectrum_to_xyz_sum(ConstantSpectrum(0.25f)), expected, 1e-9);
    // the table sum of ȳ quoted by pbrt-v4 next to its CIE_Y_integral
    EXPECT_NEAR(cmf_column_sums().y, 106.856917, 1e-5);
}

TEST(SpectralColor, ConstantSpectrumSrgbIsEqualEnergyWhite) {
    // PBRT_SEMANTICS (probe table): the constant 1, normalised to Y = 1, has sRGB
    // (1.20488, 0.94824, 0.90920); the absolute value must cancel.
    expect_vec_near(normalised_emitter_srgb(ConstantSpectrum(3.0f)), {1.20488, 0.94824, 0.90920},
                    2e-5);
}

TEST(SpectralColor, SrgbMatrixMatchesPbrtDerivation) {
    const double m[3][3] = {{3.240444, -1.537134, -0.498530},
                            {-0.969267, 1.876012, 0.041556},
                            {0.055644, -0.204026, 1.057227}};
    for (int c = 0; c < 3; ++c) {
        Vec3d e;
        e[c] = 1.0;
        const Vec3d col = xyz_to_linear_srgb(e);
        for (int r = 0; r < 3; ++r) EXPECT_NEAR(col[r], m[r][c], 5e-6) << r << "," << c;
    }
    const Vec3d rgb(0.3, 0.6, 0.9);
    expect_vec_near(xyz_to_linear_srgb(linear_srgb_to_xyz(rgb)), rgb, 1e-12);
    // the white of the D65 table maps to rgb (1, 1, 1)
    const Vec3d w = spectrum_to_xyz_sum(cie_d65());
    expect_vec_near(xyz_to_linear_srgb(w / w.y), {1, 1, 1}, 1e-12);
    // sRGB luminance weights (BT.709) are the Y row of the inverse
    expect_vec_near(linear_srgb_to_xyz({1, 0, 0}), {0.4124, 0.2126, 0.0193}, 2e-4);
}

TEST(SpectralColor, CmfInterpolationAndRounding) {
    const double* r555 = &tables::k_cie_xyz_1931[(555 - 360) * 4];
    const double* r556 = &tables::k_cie_xyz_1931[(556 - 360) * 4];
    const Vec3d mid = cie_xyz_bar(555.25);
    EXPECT_NEAR(mid.y, 0.75 * r555[2] + 0.25 * r556[2], 1e-12);
    EXPECT_NEAR(mid.x, 0.75 * r555[1] + 0.25 * r556[1], 1e-12);
    EXPECT_EQ(cie_xyz_bar_rounded(555.4f).y, float(r555[2]));
    EXPECT_EQ(cie_xyz_bar_rounded(555.6f).y, float(r556[2]));
    EXPECT_EQ(cie_xyz_bar(359.0).y, 0.0);
    EXPECT_EQ(cie_xyz_bar(831.0).y, 0.0);
    EXPECT_EQ(cie_xyz_bar_rounded(300.0f).y, 0.0f);
    EXPECT_NEAR(cie_xyz_bar(830.0).x, tables::k_cie_xyz_1931[470 * 4 + 1], 1e-15);
}

TEST(SpectralColor, SrgbTransferFunction) {
    EXPECT_NEAR(srgb_encode(0.5f), 0.735357f, 1e-5);
    EXPECT_NEAR(srgb_encode(0.002f), 0.02584f, 1e-6);  // linear segment, 12.92 x
    EXPECT_EQ(srgb_encode(-1.0f), 0.0f);
    EXPECT_EQ(srgb_encode(2.0f), 1.0f);
    EXPECT_NEAR(srgb_decode(0.735357f), 0.5f, 1e-5);
    for (float x : {0.0f, 0.001f, 0.0031308f, 0.01f, 0.2f, 0.7f, 1.0f})
        EXPECT_NEAR(srgb_decode(srgb_encode(x)), x, 2e-6) << x;
}

TEST(SpectralColor, CieD65TableIsRelativeTo560) {
    EXPECT_NEAR(cie_d65().eval(560.0f), 100.0f, 1e-4);
    EXPECT_NEAR(cie_d65().eval(300.0f), 0.0341f, 1e-6);
    EXPECT_EQ(cie_d65().eval(299.0f), 0.0f);
}

// ---- spectra ----

TEST(SpectralSpectrum, PiecewiseLinearZeroOutsideRange) {
    PiecewiseLinearSpectrum s({500.0f, 600.0f}, {1.0f, 3.0f});
    EXPECT_EQ(s.eval(499.9f), 0.0f);
    EXPECT_EQ(s.eval(600.1f), 0.0f);
    EXPECT_EQ(s.eval(360.0f), 0.0f);
    EXPECT_FLOAT_EQ(s.eval(500.0f), 1.0f);
    EXPECT_FLOAT_EQ(s.eval(600.0f), 3.0f);
    EXPECT_FLOAT_EQ(s.eval(525.0f), 1.5f);
    EXPECT_EQ(s.max_value(), 3.0f);
    // the probe of PBRT_SEMANTICS: [500 1 600 1] as an emitter renders (0.36368, 1.30143, -0.11173)
    PiecewiseLinearSpectrum flat({500.0f, 600.0f}, {1.0f, 1.0f});
    expect_vec_near(normalised_emitter_srgb(flat), {0.36368, 1.30143, -0.11173}, 1e-4);
}

TEST(SpectralSpectrum, PiecewiseLinearValidation) {
    EXPECT_THROW(PiecewiseLinearSpectrum({500.0f, 500.0f}, {1.0f, 2.0f}), std::invalid_argument);
    EXPECT_THROW(PiecewiseLinearSpectrum({600.0f, 500.0f}, {1.0f, 2.0f}), std::invalid_argument);
    EXPECT_THROW(PiecewiseLinearSpectrum({500.0f}, {1.0f, 2.0f}), std::invalid_argument);
    EXPECT_THROW(PiecewiseLinearSpectrum({}, {}), std::invalid_argument);
    EXPECT_THROW(PiecewiseLinearSpectrum({500.0f, NAN}, {1.0f, 2.0f}), std::invalid_argument);
}

TEST(SpectralSpectrum, ExtendedRepeatsEndValuesOnePastTheRange) {
    const auto s = PiecewiseLinearSpectrum::extended({400.0f, 700.0f}, {2.0f, 4.0f});
    EXPECT_FLOAT_EQ(s->eval(360.0f), 2.0f);
    EXPECT_FLOAT_EQ(s->eval(359.0f), 2.0f);
    EXPECT_FLOAT_EQ(s->eval(830.0f), 4.0f);
    EXPECT_FLOAT_EQ(s->eval(831.0f), 4.0f);
    EXPECT_EQ(s->eval(900.0f), 0.0f);
    EXPECT_FLOAT_EQ(s->eval(550.0f), 3.0f);
    // a table already covering 360..830 is left alone
    const auto wide = PiecewiseLinearSpectrum::extended({300.0f, 900.0f}, {1.0f, 1.0f});
    EXPECT_EQ(wide->lambdas().size(), 2u);
}

TEST(SpectralSpectrum, DenselySampledReadsAtRoundedWavelength) {
    PiecewiseLinearSpectrum ramp({400.0f, 500.0f}, {0.0f, 100.0f});
    DenselySampledSpectrum d(ramp, 2.0f);
    EXPECT_FLOAT_EQ(d.eval(450.4f), 100.0f);  // 2 · ramp(450)
    EXPECT_FLOAT_EQ(d.eval(450.6f), 102.0f);  // 2 · ramp(451)
    EXPECT_EQ(d.eval(359.0f), 0.0f);
    EXPECT_EQ(d.eval(831.0f), 0.0f);
    EXPECT_FLOAT_EQ(d.max_value(), 200.0f);
    ConstantSpectrum one(1.0f);
    DenselySampledSpectrum dc(one);
    EXPECT_EQ(dc.eval(360.0f), 1.0f);
    EXPECT_EQ(dc.eval(830.4f), 1.0f);
}

TEST(SpectralSpectrum, BlackbodyPhotometricSums) {
    const std::pair<float, double> cases[] = {
        {2700.0f, 29.527}, {3000.0f, 44.454}, {5500.0f, 104.672}, {6500.0f, 94.663}};
    for (const auto& [t, expected] : cases)
        EXPECT_NEAR(spectrum_to_photometric(BlackbodySpectrum(t)), expected, 1e-3 * expected) << t;
}

TEST(SpectralSpectrum, BlackbodyPeakIsOneAtWien) {
    BlackbodySpectrum b(5000.0f);
    const float peak = 2.8977721e-3f / 5000.0f * 1e9f;  // 579.55 nm
    EXPECT_NEAR(b.eval(peak), 1.0f, 1e-6);
    EXPECT_LT(b.eval(peak - 20.0f), 1.0f);
    EXPECT_LT(b.eval(peak + 20.0f), 1.0f);
    // Planck's law itself at 500 nm, 5000 K: 2hc²/λ⁵ / (e^{hc/λkT} − 1) = 1.2107e13 W/m²/sr/m
    EXPECT_NEAR(BlackbodySpectrum::planck(500.0, 5000.0) / 1.2107e13, 1.0, 1e-3);
    EXPECT_THROW(BlackbodySpectrum(0.0f), std::invalid_argument);
}

TEST(SpectralSpectrum, Blackbody6500SeenDirectly) {
    expect_vec_near(normalised_emitter_srgb(BlackbodySpectrum(6500.0f)),
                    {1.04321, 0.98359, 1.03522}, 1e-4);
}

TEST(SpectralSpectrum, CornellEmission) {
    PiecewiseLinearSpectrum s({400.0f, 500.0f, 600.0f, 700.0f}, {0.0f, 8.0f, 15.6f, 18.4f});
    EXPECT_NEAR(spectrum_to_photometric(s), 1321.664, 0.01);
    expect_vec_near(normalised_emitter_srgb(s), {1.67496, 0.87759, 0.22402}, 1e-4);
    EXPECT_NEAR(s.eval(600.0f) / spectrum_to_photometric(s), 0.011803, 1e-6);
}

TEST(SpectralSpectrum, NamedSpectraExist) {
    const auto names = named_spectrum_names();
    for (const char* n :
         {"stdillum-D65", "stdillum-A", "stdillum-D50", "glass-BK7", "glass-fused-silica",
          "metal-Cu-eta", "metal-Cu-k", "metal-Au-eta", "metal-Au-k", "metal-Ag-eta", "metal-Ag-k",
          "metal-Al-eta", "metal-Al-k", "illum-acesD60"}) {
        EXPECT_NE(named_spectrum(n), nullptr) << n;
        EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
    }
    EXPECT_EQ(names.size(), 14u);
    EXPECT_EQ(named_spectrum("glass-unobtainium"), nullptr);
    // cached: the same object each time
    EXPECT_EQ(named_spectrum("glass-BK7").get(), named_spectrum("glass-BK7").get());
}

TEST(SpectralSpectrum, NamedGlassIndices) {
    EXPECT_NEAR(named_spectrum("glass-BK7")->eval(587.56f), 1.5168f, 1e-4);
    // fused silica n_d = 1.45846 (Malitson 1965), n at 404.7 nm = 1.46962
    EXPECT_NEAR(named_spectrum("glass-fused-silica")->eval(587.56f), 1.45846f, 2e-5);
    EXPECT_NEAR(named_spectrum("glass-fused-silica")->eval(404.66f), 1.46962f, 5e-5);
}

TEST(SpectralSpectrum, NamedMetalsFiniteOverVisible) {
    for (const char* n : {"metal-Cu-eta", "metal-Cu-k", "metal-Au-eta", "metal-Al-k"}) {
        const auto s = named_spectrum(n);
        for (int l = 360; l <= 830; ++l) {
            const float v = s->eval(float(l));
            EXPECT_TRUE(std::isfinite(v) && v > 0.0f) << n << " at " << l;
        }
    }
    // copper's eta at its table row 826.56 nm is 0.26
    EXPECT_NEAR(named_spectrum("metal-Cu-eta")->eval(826.561157f), 0.26f, 1e-5);
}

TEST(SpectralSpectrum, NamedIlluminantsNormalisedToCieYIntegral) {
    for (const char* n : {"stdillum-D65", "stdillum-A", "stdillum-D50", "illum-acesD60"})
        EXPECT_NEAR(spectrum_to_photometric(*named_spectrum(n)), kCieYIntegral, 1e-3) << n;
    // the shape is the CIE table's: D65n / D65 is a constant
    const auto d65n = named_spectrum("stdillum-D65");
    const float k = d65n->eval(560.0f) / cie_d65().eval(560.0f);
    EXPECT_NEAR(d65n->eval(450.0f) / cie_d65().eval(450.0f), k, 1e-6 * k);
    // the table reaches 830 nm, so (as in pbrt) nothing is appended: 0 beyond it
    EXPECT_GT(d65n->eval(830.0f), 0.0f);
    EXPECT_EQ(d65n->eval(831.0f), 0.0f);
    // illuminant A is Planck at 2856 K: chromaticity (0.44757, 0.40745)
    const Vec3d a = spectrum_to_xyz_sum(*named_spectrum("stdillum-A"));
    EXPECT_NEAR(a.x / (a.x + a.y + a.z), 0.44757, 2e-4);
    EXPECT_NEAR(a.y / (a.x + a.y + a.z), 0.40745, 2e-4);
}

// ---- wavelength sampling ----

TEST(SpectralSampled, VisiblePdfIntegratesToOne) {
    double integral = 0.0;
    const int n = 47000;
    const double h = (kLambdaMax - kLambdaMin) / n;
    for (int i = 0; i <= n; ++i) {
        const double w = (i == 0 || i == n) ? 0.5 : 1.0;
        integral += w * visible_wavelength_pdf(float(kLambdaMin + i * h));
    }
    EXPECT_NEAR(integral * h, 1.0, 1e-4);
    EXPECT_EQ(visible_wavelength_pdf(359.0f), 0.0f);
    EXPECT_EQ(visible_wavelength_pdf(831.0f), 0.0f);
}

TEST(SpectralSampled, SampleVisibleInvertsTheCdf) {
    // The fraction of pdf mass below λ(u) must equal u; integrate the pdf numerically.
    for (float u : {0.1f, 0.25f, 0.5f, 0.77f, 0.9f}) {
        const float l = SampledWavelengths::sample_visible(u).lambda[0];
        double cdf = 0.0;
        const int n = 20000;
        const double h = (l - kLambdaMin) / n;
        for (int i = 0; i <= n; ++i)
            cdf += ((i == 0 || i == n) ? 0.5 : 1.0) *
                   visible_wavelength_pdf(float(kLambdaMin + i * h));
        EXPECT_NEAR(cdf * h, u, 2e-4) << u;
    }
}

TEST(SpectralSampled, SampleVisibleInRangeWithRotation) {
    for (float u : {0.0f, 0.1f, 0.3f, 0.5f, 0.74999f, 0.9f, 0.99999994f}) {
        const SampledWavelengths wl = SampledWavelengths::sample_visible(u);
        for (int i = 0; i < kSpectrumSamples; ++i) {
            EXPECT_GE(wl.lambda[i], kLambdaMin);
            EXPECT_LE(wl.lambda[i], kLambdaMax);
            EXPECT_FLOAT_EQ(wl.pdf[i], visible_wavelength_pdf(wl.lambda[i]));
            float up = u + float(i) / kSpectrumSamples;
            if (up > 1.0f) up -= 1.0f;
            EXPECT_FLOAT_EQ(wl.lambda[i], SampledWavelengths::sample_visible(up).lambda[0]);
        }
    }
    EXPECT_NEAR(SampledWavelengths::sample_visible(0.0f).lambda[0], 360.0f, 0.01f);
    EXPECT_NEAR(SampledWavelengths::sample_visible(0.5f).lambda[0],
                538.0f - 138.888889f * std::atanh(0.85691062f - 0.5f * 1.82750197f), 1e-3f);
}

TEST(SpectralSampled, SampleUniformRotatesEvenly) {
    const SampledWavelengths wl = SampledWavelengths::sample_uniform(0.8f, 400.0f, 800.0f);
    EXPECT_FLOAT_EQ(wl.lambda[0], 720.0f);
    EXPECT_FLOAT_EQ(wl.lambda[1], 420.0f);  // 820 wraps to 420
    EXPECT_FLOAT_EQ(wl.lambda[2], 520.0f);
    EXPECT_FLOAT_EQ(wl.lambda[3], 620.0f);
    for (float p : wl.pdf) EXPECT_FLOAT_EQ(p, 1.0f / 400.0f);
    const SampledWavelengths d = SampledWavelengths::sample_uniform(0.0f);
    EXPECT_FLOAT_EQ(d.lambda[0], kLambdaMin);
    EXPECT_FLOAT_EQ(d.lambda[2], kLambdaMin + 235.0f);
}

TEST(SpectralSampled, TerminateSecondaryKeepsHeroWithQuarterPdf) {
    SampledWavelengths wl = SampledWavelengths::sample_visible(0.3f);
    const float p0 = wl.pdf[0];
    wl.terminate_secondary();
    EXPECT_TRUE(wl.secondary_terminated());
    EXPECT_FLOAT_EQ(wl.pdf[0], p0 / 4);
    wl.terminate_secondary();  // idempotent
    EXPECT_FLOAT_EQ(wl.pdf[0], p0 / 4);
}

// ---- RGB → spectrum ----

// The round trip rgb → table spectrum → rgb is as good as pbrt-v4's tables: the optimiser stops
// at a CIELAB residual² < 1e-6 and the lookup interpolates between 64³ solutions. Measured worst
// component errors: 1.02e-3 on this grid, 1.06e-3 for the saturated cases.
TEST(SpectralRgb, AlbedoRoundTripGrid) {
    double worst = 0.0;
    for (double r = 0.05; r < 1.0; r += 0.15)
        for (double g = 0.05; g < 1.0; g += 0.15)
            for (double b = 0.05; b < 1.0; b += 0.15) {
                const Vec3d rgb(r, g, b);
                const Vec3d back = reflectance_srgb(*rgb_albedo_spectrum(rgb));
                worst = std::max(worst, max_component(abs(back - rgb)));
            }
    EXPECT_LT(worst, 1.5e-3);
}

TEST(SpectralRgb, AlbedoRoundTripSaturatedAndCorners) {
    const Vec3d cases[] = {{0.8, 0.1, 0.1}, {0.1, 0.8, 0.1}, {0.1, 0.1, 0.8}, {1, 0, 0},
                           {0, 1, 0},       {0, 0, 1},       {1, 1, 0},       {0, 1, 1},
                           {1, 0, 1},       {0.7, 0.35, 0.0}};
    for (const Vec3d& rgb : cases) {
        const auto s = rgb_albedo_spectrum(rgb);
        expect_vec_near(
            reflectance_srgb(*s), rgb, 1.5e-3,
            std::to_string(rgb.x) + " " + std::to_string(rgb.y) + " " + std::to_string(rgb.z));
        for (int l = 360; l <= 830; l += 10) {
            EXPECT_GE(s->eval(float(l)), 0.0f);
            EXPECT_LE(s->eval(float(l)), 1.0f);
        }
    }
}

TEST(SpectralRgb, TableLimitsNearWhiteAndBlackAsPbrt) {
    // Next to white the table cannot follow (white itself is the exact grey ±∞, which no table
    // entry holds): pbrt-v4's rgb (1, 1, 0.999) reflects ≈ (0.984, 0.985, 1.001). Next to black
    // the brightness nodes are sparse in absolute terms: (0.001, 0, 0) gives ≈ 0.0045 red. Both
    // are the tables' behaviour, kept for fidelity; the bounds only catch a broken lookup.
    const Vec3d w = reflectance_srgb(*rgb_albedo_spectrum({1, 1, 0.999}));
    expect_vec_near(w, {0.984, 0.985, 1.0}, 3e-3);
    const Vec3d k = reflectance_srgb(*rgb_albedo_spectrum({0.001, 0, 0}));
    expect_vec_near(k, {0.0045, 0.0, 0.0}, 1e-3);
}

TEST(SpectralRgb, TableNodesAreTheGeneratorsBrightnessSteps) {
    const RgbToSpectrumTable& t = RgbColorSpace::srgb().table();
    for (int k = 0; k < RgbToSpectrumTable::kRes; ++k) {
        const double u = k / 63.0;
        const double s1 = u * u * (3 - 2 * u);
        EXPECT_EQ(t.z_nodes()[k], float(s1 * s1 * (3 - 2 * s1))) << k;
    }
}

TEST(SpectralRgb, LookupAtAGridNodeReturnsTheStoredCoefficients) {
    // rgb with largest component g = z_k and the others r (slot (maxc+2)%3 = 0, index j) and
    // b (slot (maxc+1)%3 = 2, index i) at exact multiples of z/63: no interpolation.
    for (const RgbColorSpace* cs : {&RgbColorSpace::srgb(), &RgbColorSpace::aces2065_1()}) {
        const RgbToSpectrumTable& t = cs->table();
        const int k = 40, j = 21, i = 7;
        const float z = t.z_nodes()[k];
        const Vec3f rgb(z * float(j) / 63, z, z * float(i) / 63);
        const SigmoidPolynomial p = t(rgb);
        const float* c = t.coefficients() + 3 * (((size_t(1) * 64 + k) * 64 + j) * 64 + i);
        EXPECT_NEAR(p.c0, c[0], 1e-6f * std::abs(c[0])) << cs->name();
        EXPECT_NEAR(p.c1, c[1], 1e-6f * std::abs(c[1])) << cs->name();
        EXPECT_NEAR(p.c2, c[2], 1e-6f * std::abs(c[2])) << cs->name();
    }
}

TEST(SpectralRgb, GreyIsExactConstant) {
    for (double v : {0.0, 0.18, 0.5, 0.73, 1.0}) {
        const auto s = rgb_albedo_spectrum({v, v, v});
        for (float l : {360.0f, 451.3f, 600.0f, 830.0f}) EXPECT_NEAR(s->eval(l), v, 1e-6) << v;
    }
    EXPECT_EQ(rgb_albedo_spectrum({0, 0, 0})->eval(500.0f), 0.0f);
    EXPECT_EQ(rgb_albedo_spectrum({1, 1, 1})->eval(500.0f), 1.0f);
    const SigmoidPolynomial p = RgbColorSpace::srgb().table()({0.5f, 0.5f, 0.5f});
    EXPECT_EQ(p.c0, 0.0f);
    EXPECT_EQ(p.c1, 0.0f);
    EXPECT_EQ(p.c2, 0.0f);
    // grey is the same constant in every colour space (it does not read the table)
    const auto aces = rgb_albedo_spectrum({0.18, 0.18, 0.18}, RgbColorSpace::aces2065_1());
    EXPECT_EQ(aces->eval(555.0f), rgb_albedo_spectrum({0.18, 0.18, 0.18})->eval(555.0f));
}

TEST(SpectralRgb, AlbedoRejectsOutOfRange) {
    EXPECT_THROW(rgb_albedo_spectrum({1.1, 0.5, 0.5}), std::invalid_argument);
    EXPECT_THROW(rgb_albedo_spectrum({0.5, -0.1, 0.5}), std::invalid_argument);
    EXPECT_THROW(rgb_albedo_spectrum({0.5, 0.5, NAN}), std::invalid_argument);
    EXPECT_THROW(rgb_unbounded_spectrum({-1.0, 0.5, 0.5}), std::invalid_argument);
    EXPECT_THROW(rgb_illuminant_spectrum({INFINITY, 0.5, 0.5}), std::invalid_argument);
}

TEST(SpectralRgb, UnboundedRoundTrip) {
    const Vec3d rgb(2.0, 1.0, 0.5);
    const auto s = rgb_unbounded_spectrum(rgb);
    expect_vec_near(reflectance_srgb(*s), rgb, 2e-3);
    // 2m scaling: the value is scale · s with s ≤ 1, here scale = 4
    EXPECT_LE(s->max_value(), 4.0f);
    EXPECT_GE(s->max_value(), s->eval(700.0f));
    EXPECT_EQ(rgb_unbounded_spectrum({0, 0, 0})->eval(500.0f), 0.0f);
    const auto grey = rgb_unbounded_spectrum({1.5, 1.5, 1.5});
    EXPECT_NEAR(grey->eval(420.0f), 1.5f, 1e-6);
}

TEST(SpectralRgb, IlluminantWhiteRendersWhite) {
    const auto s = rgb_illuminant_spectrum({1, 1, 1});
    // pbrt measures an RGB illuminant by its D65 alone: Σȳ·D65n = CIE_Y_integral
    const double y = spectrum_to_photometric(*s);
    EXPECT_NEAR(y, kCieYIntegral, 1e-3);
    expect_vec_near(xyz_to_linear_srgb(spectrum_to_xyz_sum(*s) / y), {1, 1, 1}, 1e-3);
    // S = 2m · ½ · D65n = D65n for white
    EXPECT_NEAR(s->eval(560.0f), named_spectrum("stdillum-D65")->eval(560.0f), 1e-4);
}

TEST(SpectralRgb, IlluminantColourRendersItsRgb) {
    // pbrt probe: rgb L (0.2, 0.5, 0.8) renders ≈ (0.1995, 0.4998, 0.7989); the luminance is Y(rgb)
    // because the normalisation ignores the RGB factor.
    const Vec3d rgb(0.2, 0.5, 0.8);
    const auto s = rgb_illuminant_spectrum(rgb);
    const double y = spectrum_to_photometric(*s);
    EXPECT_NEAR(y, kCieYIntegral, 1e-3);
    expect_vec_near(xyz_to_linear_srgb(spectrum_to_xyz_sum(*s) / y), rgb, 1e-3);
    EXPECT_GE(s->max_value(), s->eval(450.0f));
}

TEST(SpectralRgb, SigmoidMaxValueBoundsEval) {
    for (const Vec3d& rgb : {Vec3d(0.8, 0.1, 0.1), Vec3d(0.1, 0.8, 0.1), Vec3d(0.3, 0.1, 0.9)}) {
        const auto s = rgb_albedo_spectrum(rgb);
        float m = 0.0f;
        for (int l = 360; l <= 830; ++l) m = std::max(m, s->eval(float(l)));
        EXPECT_GE(s->max_value(), m);
        EXPECT_NEAR(s->max_value(), m, 1e-3);
    }
}

TEST(SpectralRgb, SampledFormsEqualTheSpectrumObjects) {
    const SampledWavelengths wl = SampledWavelengths::sample_visible(0.37f);
    const RgbColorSpace& cs = RgbColorSpace::rec2020();
    const Vec3f rgb(0.6f, 0.25f, 0.05f);
    const SampledSpectrum a = sample_rgb_albedo(cs, rgb, wl);
    const SampledSpectrum u = sample_rgb_unbounded(cs, rgb * 3.0f, wl);
    const SampledSpectrum e = sample_rgb_illuminant(cs, rgb * 3.0f, wl);
    const SampledSpectrum a2 = rgb_albedo_spectrum(Vec3d(rgb), cs)->sample(wl);
    const SampledSpectrum u2 = rgb_unbounded_spectrum(Vec3d(rgb * 3.0f), cs)->sample(wl);
    const SampledSpectrum e2 = rgb_illuminant_spectrum(Vec3d(rgb * 3.0f), cs)->sample(wl);
    for (int i = 0; i < kSpectrumSamples; ++i) {
        EXPECT_EQ(a[i], a2[i]);
        EXPECT_EQ(u[i], u2[i]);
        EXPECT_EQ(e[i], e2[i]);
    }
}

// ---- colour spaces ----

TEST(SpectralColorSpace, NamesAsPbrt) {
    EXPECT_EQ(RgbColorSpace::named("srgb"), &RgbColorSpace::srgb());
    EXPECT_EQ(RgbColorSpace::named("sRGB"), &RgbColorSpace::srgb());  // pbrt lower-cases
    EXPECT_EQ(RgbColorSpace::named("dci-p3"), &RgbColorSpace::dci_p3());
    EXPECT_EQ(RgbColorSpace::named("rec2020"), &RgbColorSpace::rec2020());
    EXPECT_EQ(RgbColorSpace::named("ACES2065-1"), &RgbColorSpace::aces2065_1());
    EXPECT_EQ(RgbColorSpace::named("aces"), nullptr);
    EXPECT_EQ(RgbColorSpace::named("DCI_P3"), nullptr);  // rgb2spec_opt's spelling is not a name
    EXPECT_EQ(RgbColorSpace::names().size(), 4u);
}

TEST(SpectralColorSpace, MatricesMatchPublishedOnes) {
    struct Case {
        const RgbColorSpace* cs;
        double m[3][3];  // RGB from XYZ
        double tol;
    };
    // Rec. 2020 and P3-D65 (SMPTE EG 432-1) use the rounded D65 white (0.3127, 0.3290), pbrt-v4
    // (and Tessera) the D65 table's (0.31273, 0.32902): entries differ by up to 3.2e-4. ACES2065-1
    // (SMPTE ST 2065-1) has white (0.32168, 0.33767); ours is the xy of pbrt's illum-acesD60.
    const Case cases[] = {
        {&RgbColorSpace::rec2020(),
         {{1.7166512, -0.3556708, -0.2533663},
          {-0.6666844, 1.6164812, 0.0157685},
          {0.0176399, -0.0427706, 0.9421031}},
         3e-4},
        {&RgbColorSpace::dci_p3(),
         {{2.4934969, -0.9313836, -0.4027108},
          {-0.8294890, 1.7626641, 0.0236247},
          {0.0358458, -0.0761724, 0.9568845}},
         4e-4},
        {&RgbColorSpace::aces2065_1(),
         {{1.0498110, 0.0, -0.0000975}, {-0.4959030, 1.3733130, 0.0982400}, {0.0, 0.0, 0.9912520}},
         3e-4},
    };
    for (const Case& c : cases)
        for (int col = 0; col < 3; ++col) {
            Vec3d e;
            e[col] = 1.0;
            const Vec3d v = c.cs->to_rgb(e);
            for (int r = 0; r < 3; ++r)
                EXPECT_NEAR(v[r], c.m[r][col], c.tol) << c.cs->name() << " " << r << "," << col;
        }
    for (const std::string& n : RgbColorSpace::names()) {
        const RgbColorSpace& cs = *RgbColorSpace::named(n);
        expect_vec_near(cs.to_rgb(cs.white()), {1, 1, 1}, 1e-12, n);
        expect_vec_near(cs.to_rgb(cs.to_xyz({0.3, 0.6, 0.9})), {0.3, 0.6, 0.9}, 1e-12, n);
    }
    const Vec3d w = RgbColorSpace::aces2065_1().white();
    EXPECT_NEAR(w.x / (w.x + w.y + w.z), 0.32168, 1e-4);
    EXPECT_NEAR(w.y / (w.x + w.y + w.z), 0.33767, 1e-4);
}

TEST(SpectralColorSpace, IlluminantsAndRgbIlluminantSpectra) {
    // pbrt: the ACES space's illuminant is "illum-acesD60" (normalised), the others D65.
    const RgbColorSpace& aces = RgbColorSpace::aces2065_1();
    EXPECT_NEAR(aces.illuminant()->eval(560.0f), named_spectrum("illum-acesD60")->eval(560.0f),
                1e-6);
    EXPECT_NEAR(spectrum_to_photometric(*aces.illuminant()), kCieYIntegral, 1e-2);
    EXPECT_EQ(RgbColorSpace::dci_p3().illuminant()->eval(480.0f),
              RgbColorSpace::srgb().illuminant()->eval(480.0f));
    // rgb L (1, 1, 1) in a space is its illuminant (2 · ½ · S) and renders as that space's white
    for (const std::string& n : RgbColorSpace::names()) {
        const RgbColorSpace& cs = *RgbColorSpace::named(n);
        const auto s = rgb_illuminant_spectrum({1, 1, 1}, cs);
        EXPECT_EQ(s->eval(612.0f), cs.illuminant()->eval(612.0f)) << n;
        const double y = spectrum_to_photometric(*s);
        expect_vec_near(cs.to_rgb(spectrum_to_xyz_sum(*s) / y), {1, 1, 1}, 2e-3, n);
    }
    // a colour renders as its rgb in its own space (round trip through that space's table)
    const Vec3d rgb(0.2, 0.5, 0.8);
    for (const std::string& n : RgbColorSpace::names()) {
        const RgbColorSpace& cs = *RgbColorSpace::named(n);
        const auto s = rgb_illuminant_spectrum(rgb, cs);
        const double y = spectrum_to_photometric(*s);
        expect_vec_near(cs.to_rgb(spectrum_to_xyz_sum(*s) / y), rgb, 3e-3, n);
    }
}

}  // namespace
}  // namespace tessera
