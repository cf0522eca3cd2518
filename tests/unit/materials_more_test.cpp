// Unit tests of pbrt-v4's thindielectric, diffusetransmission and mix materials: the slab's
// reflectance series and its straight-through transmission, χ² of the two-sided Lambertian's
// sampling over the whole sphere with its energy and reciprocity, and the mix's per-hit choice
// (rule, frequency, nesting, and that f/pdf/sample at one vertex agree on it).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "material_test_util.h"
#include "materials/diffuse.h"
#include "materials/diffuse_transmission.h"
#include "materials/fresnel.h"
#include "materials/mix.h"
#include "materials/thin_dielectric.h"
#include "scene_test_util.h"

namespace tessera {
namespace {

constexpr double kPiD = 3.14159265358979323846;

/// A texture that varies with λ: a ramp from lo at 360 nm to hi at 830 nm.
SpectrumTexturePtr ramp(float lo, float hi) {
    return std::make_shared<ConstantSpectrumTexture>(std::make_shared<PiecewiseLinearSpectrum>(
        std::vector<float>{360, 830}, std::vector<float>{lo, hi}));
}

/// Single-interface Fresnel reflectance, unpolarised, from Snell's law in double precision.
double fresnel_ref(double cos_i, double n) {
    const double sin_t = std::sqrt(std::max(0.0, 1 - cos_i * cos_i)) / n;
    const double cos_t = std::sqrt(1 - sin_t * sin_t);
    const double rs = (cos_i - n * cos_t) / (cos_i + n * cos_t);
    const double rp = (n * cos_i - cos_t) / (n * cos_i + cos_t);
    return (rs * rs + rp * rp) / 2;
}

// --- thindielectric --------------------------------------------------------------------------

TEST(MaterialsMore, ThinDielectricReflectancePlusTransmittanceIsOne) {
    for (float n : {1.33f, 1.5f, 2.4f}) {
        const ThinDielectricMaterial m(std::make_shared<ConstantSpectrum>(n));
        EXPECT_TRUE(m.is_specular());
        for (double theta : {0.0, 0.4, 0.9, 1.3, 1.55}) {
            for (bool below : {false, true}) {  // the slab is symmetric: same from either side
                const Vec3f wo = spherical(below ? kPiD - theta : theta, 0.7);
                SampledWavelengths wl = SampledWavelengths::sample_uniform(0.3f);
                BsdfSample r, t;
                ASSERT_TRUE(m.sample(flat_point(), wo, 0.0f, 0.5f, 0.5f, wl, r));
                ASSERT_TRUE(m.sample(flat_point(), wo, 0.999999f, 0.5f, 0.5f, wl, t));
                EXPECT_FALSE(r.transmission);
                EXPECT_TRUE(t.transmission);
                EXPECT_TRUE(r.specular && t.specular);
                EXPECT_NEAR(r.pdf + t.pdf, 1.0f, 1e-6f);
                const double R0 = fresnel_ref(std::cos(theta), n);
                EXPECT_NEAR(r.pdf, 2 * R0 / (1 + R0), 2e-6) << n << " " << theta;
                EXPECT_NEAR(m.reflectance(wo.z, 550), 2 * R0 / (1 + R0), 2e-6);
                // Delta weights R/|cos| and T/|cos|: estimator 1 either way, no η² (eta = 1).
                EXPECT_NEAR(r.f[0] * std::abs(r.wi.z) / r.pdf, 1.0f, 1e-5f);
                EXPECT_NEAR(t.f[0] * std::abs(t.wi.z) / t.pdf, 1.0f, 1e-5f);
                EXPECT_EQ(r.eta, 1.0f);
                EXPECT_EQ(t.eta, 1.0f);
            }
        }
    }
}

TEST(MaterialsMore, ThinDielectricNormalIncidenceClosedForm) {
    for (float n : {1.2f, 1.5f, 1.9f, 3.0f}) {
        const ThinDielectricMaterial m(std::make_shared<ConstantSpectrum>(n));
        const double R0 = sqr((n - 1.0) / (n + 1.0));
        SampledWavelengths wl = SampledWavelengths::sample_uniform(0.6f);
        BsdfSample bs;
        ASSERT_TRUE(m.sample(flat_point(), Vec3f{0, 0, 1}, 0.0f, 0, 0, wl, bs));
        EXPECT_NEAR(bs.pdf, 2 * R0 / (1 + R0), 1e-6) << n;
        EXPECT_NEAR(bs.f[0], 2 * R0 / (1 + R0), 1e-6) << n;  // |cos| = 1
    }
    // Default eta 1.5: R0 = 0.04, R = 0.08 / 1.04.
    const ThinDielectricMaterial def(nullptr);
    EXPECT_NEAR(def.reflectance(1.0f, 500), 0.08 / 1.04, 1e-6);
}

TEST(MaterialsMore, ThinDielectricTransmitsStraightThrough) {
    const ThinDielectricMaterial m(std::make_shared<ConstantSpectrum>(1.7f));
    SurfacePoint sp = flat_point({1, 2, 3});
    sp.ns = sp.ng = normalize(Vec3f{0.2f, -0.3f, 0.9f});
    sp.dpdu = {1, 0, 0};
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> ut(0.01, kPiD - 0.01), up(0, 2 * kPiD);
    for (int i = 0; i < 200; ++i) {
        const Vec3f wo = spherical(ut(rng), up(rng));
        if (dot(wo, sp.ns) == 0) continue;
        SampledWavelengths wl = SampledWavelengths::sample_uniform(0.5f);
        BsdfSample t, r;
        ASSERT_TRUE(m.sample(sp, wo, 0.999999f, 0.1f, 0.9f, wl, t));
        ASSERT_TRUE(t.transmission);
        // Undeviated: exactly −wo (no refraction at a slab with parallel faces).
        EXPECT_EQ(t.wi.x, -wo.x);
        EXPECT_EQ(t.wi.y, -wo.y);
        EXPECT_EQ(t.wi.z, -wo.z);
        ASSERT_TRUE(m.sample(sp, wo, 0.0f, 0.1f, 0.9f, wl, r));
        ASSERT_FALSE(r.transmission);
        const Vec3f mirror = reflect(wo, sp.ns);
        EXPECT_NEAR(length(r.wi - mirror), 0.0f, 2e-6f);
        // Deltas: nothing for NEE or MIS.
        EXPECT_TRUE(m.f(sp, wo, t.wi, wl).is_black());
        EXPECT_EQ(m.pdf(sp, wo, r.wi), 0.0f);
    }
}

TEST(MaterialsMore, ThinDielectricReflectionFrequencyMatchesR) {
    const float n = 2.0f;
    const ThinDielectricMaterial m(std::make_shared<ConstantSpectrum>(n));
    const double theta = 1.2;  // R ≈ 0.3: a fraction far from 0 and 1
    const Vec3f wo = spherical(theta, 0.2);
    const double R0 = fresnel_ref(std::cos(theta), n), R = 2 * R0 / (1 + R0);
    std::mt19937 rng(8);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    constexpr int kN = 200000;
    int reflections = 0;
    for (int i = 0; i < kN; ++i) {
        SampledWavelengths wl = SampledWavelengths::sample_uniform(u01(rng));
        BsdfSample bs;
        ASSERT_TRUE(m.sample(flat_point(), wo, u01(rng), u01(rng), u01(rng), wl, bs));
        reflections += !bs.transmission;
    }
    const double sigma = std::sqrt(R * (1 - R) / kN);
    EXPECT_NEAR(double(reflections) / kN, R, 4 * sigma) << "R " << R;
}

TEST(MaterialsMore, ThinDielectricDispersionKeepsHeroWavelength) {
    // pbrt-v4's ThinDielectricMaterial::GetBxDF terminates the secondary wavelengths unless
    // eta is a ConstantSpectrum; it reads eta at λ0.
    const auto cauchy = std::make_shared<PiecewiseLinearSpectrum>(std::vector<float>{360, 830},
                                                                  std::vector<float>{1.8f, 1.4f});
    const ThinDielectricMaterial disp(cauchy), plain(std::make_shared<ConstantSpectrum>(1.5f));
    EXPECT_TRUE(disp.dispersive());
    EXPECT_FALSE(plain.dispersive());
    SampledWavelengths wl = SampledWavelengths::sample_uniform(0.1f), wl2 = wl;
    const float hero_pdf = wl.pdf[0];
    BsdfSample bs;
    ASSERT_TRUE(disp.sample(flat_point(), Vec3f{0, 0, 1}, 0.0f, 0, 0, wl, bs));
    EXPECT_TRUE(wl.secondary_terminated());
    EXPECT_FLOAT_EQ(wl.pdf[0], hero_pdf / kSpectrumSamples);
    const double n0 = cauchy->eval(wl.lambda[0]), R0 = sqr((n0 - 1) / (n0 + 1));
    EXPECT_NEAR(bs.pdf, 2 * R0 / (1 + R0), 1e-6);
    ASSERT_TRUE(plain.sample(flat_point(), Vec3f{0, 0, 1}, 0.0f, 0, 0, wl2, bs));
    EXPECT_FALSE(wl2.secondary_terminated());
}

// --- diffusetransmission ---------------------------------------------------------------------

/// Pearson χ² of sample() against pdf() on an equal-area grid over the whole sphere (cos θ in
/// kRows bands × kCols azimuths, expected counts from a midpoint sub-grid), cells expected < 5
/// pooled. Returns the upper-tail p-value (Wilson–Hilferty) and ∫pdf over the sphere.
struct SphereFit {
    double p_value = 0, pdf_integral = 0;
};
SphereFit sphere_chi2(const Material& m, const Vec3f& wo, int n, uint32_t seed) {
    constexpr int kRows = 32, kCols = 64, kSub = 6;
    const SurfacePoint sp = flat_point();
    std::vector<double> obs(kRows * kCols, 0), expct(kRows * kCols, 0);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    for (int i = 0; i < n; ++i) {
        SampledWavelengths wl = SampledWavelengths::sample_uniform(u01(rng));
        BsdfSample bs;
        if (!m.sample(sp, wo, u01(rng), u01(rng), u01(rng), wl, bs)) continue;
        const int row = std::clamp(int((1 - bs.wi.z) / 2 * kRows), 0, kRows - 1);
        double phi = std::atan2(double(bs.wi.y), double(bs.wi.x));
        if (phi < 0) phi += 2 * kPiD;
        const int col = std::min(int(phi / (2 * kPiD) * kCols), kCols - 1);
        obs[size_t(row * kCols + col)] += 1;
    }
    SphereFit fit;
    const double dz = 2.0 / kRows, dphi = 2 * kPiD / kCols;
    for (int row = 0; row < kRows; ++row)
        for (int col = 0; col < kCols; ++col) {
            double sum = 0;
            for (int a = 0; a < kSub; ++a)
                for (int b = 0; b < kSub; ++b) {
                    const double z = 1 - (row + (a + 0.5) / kSub) * dz;
                    const double phi = (col + (b + 0.5) / kSub) * dphi;
                    sum += m.pdf(sp, wo, spherical(std::acos(z), phi));
                }
            const double cell = sum * dz * dphi / (kSub * kSub);
            expct[size_t(row * kCols + col)] = cell * n;
            fit.pdf_integral += cell;
        }
    double chi2 = 0, pool_o = 0, pool_e = 0;
    int dof = -1;
    for (size_t i = 0; i < obs.size(); ++i) {
        if (expct[i] < 5) {
            pool_o += obs[i];
            pool_e += expct[i];
        } else {
            chi2 += sqr(obs[i] - expct[i]) / expct[i];
            ++dof;
        }
    }
    if (pool_e >= 5) {
        chi2 += sqr(pool_o - pool_e) / pool_e;
        ++dof;
    } else if (pool_o > 5 + 3 * pool_e) {
        chi2 = 1e12;  // samples where the pdf says there are none
    }
    const int k = std::max(dof, 1);
    const double z = (std::cbrt(chi2 / k) - (1 - 2.0 / (9 * k))) / std::sqrt(2.0 / (9 * k));
    fit.p_value = 0.5 * std::erfc(z / std::sqrt(2.0));
    return fit;
}

TEST(MaterialsMore, DiffuseTransmissionChi2FullSphere) {
    // pr/(pr + pt) = 0.75.
    const DiffuseTransmissionMaterial m(constant_tex(0.6f), constant_tex(0.2f), 1.0f);
    int k = 0;
    for (const Vec3f& wo : {spherical(0.4, 0.3), spherical(kPiD - 1.1, 2.0), spherical(1.5, 5.0)}) {
        const SphereFit fit = sphere_chi2(m, wo, 300000, 40 + k++);
        EXPECT_GT(fit.p_value, 0.01) << wo.z;
        EXPECT_NEAR(fit.pdf_integral, 1.0, 2e-3) << wo.z;
    }
    // Transmission only (R = 0): all samples on the far side.
    const DiffuseTransmissionMaterial t_only(constant_tex(0.0f), constant_tex(0.5f), 1.0f);
    const SphereFit fit = sphere_chi2(t_only, spherical(0.8, 1.0), 200000, 49);
    EXPECT_GT(fit.p_value, 0.01);
    EXPECT_NEAR(fit.pdf_integral, 1.0, 2e-3);
}

TEST(MaterialsMore, DiffuseTransmissionChi2DetectsWrongLobeChoice) {
    // The test above must be able to fail: a pdf that claims 50/50 where sampling is 75/25.
    class Misreported final : public Material {
      public:
        Misreported()
            : d_(constant_tex(0.6f), constant_tex(0.2f), 1.0f),
              even_(constant_tex(0.4f), constant_tex(0.4f), 1.0f) {}
        SampledSpectrum f(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                          const SampledWavelengths& wl) const override {
            return d_.f(sp, wo, wi, wl);
        }
        float pdf(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi) const override {
            return even_.pdf(sp, wo, wi);
        }
        bool sample(const SurfacePoint& sp, const Vec3f& wo, float uc, float u0, float u1,
                    SampledWavelengths& wl, BsdfSample& out) const override {
            return d_.sample(sp, wo, uc, u0, u1, wl, out);
        }
        SampledSpectrum albedo(const SurfacePoint&, const SampledWavelengths&) const override {
            return SampledSpectrum(1.0f);
        }
        std::string name() const override { return "misreported"; }

      private:
        DiffuseTransmissionMaterial d_, even_;
    };
    EXPECT_LT(sphere_chi2(Misreported(), spherical(0.4, 0.3), 50000, 50).p_value, 0.01);
}

TEST(MaterialsMore, DiffuseTransmissionEnergyIsRPlusT) {
    // ∫ f |cos θi| dωi = R + T per wavelength: the mean of the sample weights f|cos|/pdf. With
    // λ-dependent R and T the lobe choice uses max over the path's wavelengths (pbrt-v4).
    const DiffuseTransmissionMaterial m(ramp(0.1f, 0.7f), ramp(0.6f, 0.05f), 1.0f);
    const SurfacePoint sp = flat_point();
    std::mt19937 rng(60);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    for (const Vec3f& wo : {spherical(0.3, 1.0), spherical(kPiD - 0.9, 4.0)}) {
        const SampledWavelengths wl0 = SampledWavelengths::sample_uniform(0.27f);
        const SampledSpectrum expect = m.reflectance(sp, wl0) + m.transmittance(sp, wl0);
        constexpr int kN = 200000;
        std::vector<double> sum(kSpectrumSamples, 0), sum2(kSpectrumSamples, 0);
        int lost = 0;
        for (int i = 0; i < kN; ++i) {
            SampledWavelengths wl = wl0;
            BsdfSample bs;
            if (!m.sample(sp, wo, u01(rng), u01(rng), u01(rng), wl, bs)) {
                ++lost;
                continue;
            }
            const double c = std::abs(dot(bs.wi, sp.ns));
            for (int j = 0; j < kSpectrumSamples; ++j) {
                const double w = bs.f[j] * c / bs.pdf;
                sum[j] += w;
                sum2[j] += w * w;
            }
        }
        EXPECT_LT(lost, 5);
        for (int j = 0; j < kSpectrumSamples; ++j) {
            const double mean = sum[j] / kN, var = sum2[j] / kN - mean * mean;
            EXPECT_NEAR(mean, expect[j], 4 * std::sqrt(var / kN) + 1e-6) << j;
        }
        EXPECT_NEAR(m.albedo(sp, wl0)[2], expect[2], 1e-7f);
    }
    // Grey R and T: every weight is exactly R + T (pbrt's pr/(pr+pt) choice cancels).
    const DiffuseTransmissionMaterial g(constant_tex(0.3f), constant_tex(0.45f), 1.0f);
    SampledWavelengths wl = SampledWavelengths::sample_uniform(0.5f);
    for (float uc : {0.1f, 0.9f}) {
        BsdfSample bs;
        ASSERT_TRUE(g.sample(sp, spherical(0.5, 0.5), uc, 0.3f, 0.6f, wl, bs));
        EXPECT_NEAR(bs.f[0] * std::abs(bs.wi.z) / bs.pdf, 0.75f, 1e-5f);
    }
}

TEST(MaterialsMore, DiffuseTransmissionReciprocityAndSides) {
    const DiffuseTransmissionMaterial m(constant_tex(0.7f), constant_tex(0.3f), 1.0f);
    const SurfacePoint sp = flat_point();
    const SampledWavelengths wl = SampledWavelengths::sample_uniform(0.4f);
    std::mt19937 rng(70);
    std::uniform_real_distribution<double> ut(0.02, kPiD - 0.02), up(0, 2 * kPiD);
    for (int i = 0; i < 500; ++i) {
        const Vec3f a = spherical(ut(rng), up(rng)), b = spherical(ut(rng), up(rng));
        const float fab = m.f(sp, a, b, wl)[0], fba = m.f(sp, b, a, wl)[0];
        EXPECT_EQ(fab, fba);
        const bool same_side = a.z * b.z > 0;
        EXPECT_FLOAT_EQ(fab, float((same_side ? 0.7 : 0.3) / kPiD));
    }
}

TEST(MaterialsMore, DiffuseTransmissionSampleMatchesEval) {
    const DiffuseTransmissionMaterial m(constant_tex(0.5f), constant_tex(0.25f), 1.0f);
    const SurfacePoint sp = flat_point();
    std::mt19937 rng(80);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    int transmitted = 0;
    for (const Vec3f& wo : {spherical(0.7, 0.1), spherical(kPiD - 0.3, 2.2)}) {
        for (int i = 0; i < 2000; ++i) {
            SampledWavelengths wl = SampledWavelengths::sample_uniform(u01(rng));
            BsdfSample bs;
            ASSERT_TRUE(m.sample(sp, wo, u01(rng), u01(rng), u01(rng), wl, bs));
            EXPECT_FALSE(bs.specular);
            EXPECT_FALSE(bs.pdf_is_proportional);  // grey: pdf() is exact
            EXPECT_EQ(bs.transmission, bs.wi.z * wo.z < 0);
            EXPECT_NEAR(m.pdf(sp, wo, bs.wi), bs.pdf, 1e-5f * bs.pdf);
            EXPECT_NEAR(m.f(sp, wo, bs.wi, wl)[0], bs.f[0], 1e-7f);
            transmitted += bs.transmission;
        }
    }
    // pt/(pr+pt) = 1/3 of 4000.
    EXPECT_NEAR(transmitted, 4000 / 3.0, 4 * std::sqrt(4000 * (1 / 3.0) * (2 / 3.0)));
}

TEST(MaterialsMore, DiffuseTransmissionScaleClampAndDefaults) {
    const SurfacePoint sp = flat_point();
    const SampledWavelengths wl = SampledWavelengths::sample_uniform(0.2f);
    const DiffuseTransmissionMaterial def(nullptr, nullptr);
    EXPECT_FLOAT_EQ(def.reflectance(sp, wl)[0], 0.25f);
    EXPECT_FLOAT_EQ(def.transmittance(sp, wl)[3], 0.25f);
    // scale multiplies both, then [0, 1] clamps (pbrt-v4's GetBxDF).
    const DiffuseTransmissionMaterial s(constant_tex(0.7f), constant_tex(0.3f), 2.0f);
    EXPECT_FLOAT_EQ(s.reflectance(sp, wl)[1], 1.0f);
    EXPECT_FLOAT_EQ(s.transmittance(sp, wl)[1], 0.6f);
    const DiffuseTransmissionMaterial neg(constant_tex(-0.5f), constant_tex(0.4f), 1.0f);
    EXPECT_EQ(neg.reflectance(sp, wl)[0], 0.0f);
    // Black on both sides: nothing to sample.
    const DiffuseTransmissionMaterial black(constant_tex(0.0f), constant_tex(0.0f), 1.0f);
    SampledWavelengths w = wl;
    BsdfSample bs;
    EXPECT_FALSE(black.sample(sp, spherical(0.3, 0.3), 0.5f, 0.5f, 0.5f, w, bs));
    EXPECT_EQ(black.pdf(sp, spherical(0.3, 0.3), spherical(2.0, 1.0)), 0.0f);
}

TEST(MaterialsMore, DiffuseTransmissionSpectralLobeChoiceFlagsMis) {
    // λ-dependent R, T: the lobe probabilities at the path's wavelengths differ from what pdf()
    // (no wavelengths: 550 nm) uses, so sample() asks the integrator to take MIS densities from
    // pdf(); pdf_at() with the same wavelengths is sample()'s density.
    const DiffuseTransmissionMaterial m(ramp(0.1f, 0.9f), ramp(0.8f, 0.1f), 1.0f);
    const SurfacePoint sp = flat_point();
    SampledWavelengths wl = SampledWavelengths::sample_uniform(0.05f);
    const SampledWavelengths wl0 = wl;
    BsdfSample bs;
    ASSERT_TRUE(m.sample(sp, spherical(0.4, 0.2), 0.3f, 0.4f, 0.5f, wl, bs));
    EXPECT_TRUE(bs.pdf_is_proportional);
    EXPECT_NEAR(m.pdf_at(sp, spherical(0.4, 0.2), bs.wi, wl0), bs.pdf, 1e-5f * bs.pdf);
    const float pr = m.reflectance(sp, wl0).max_value(), pt = m.transmittance(sp, wl0).max_value();
    const float lobe = bs.transmission ? pt / (pr + pt) : pr / (pr + pt);
    EXPECT_NEAR(bs.pdf, lobe * std::abs(bs.wi.z) / kPiD, 1e-6f);
}

// --- mix -------------------------------------------------------------------------------------

/// A random point and direction (uniform on the sphere) for choice statistics.
struct Vertex {
    SurfacePoint sp;
    Vec3f wo;
};
Vertex random_vertex(std::mt19937& rng) {
    std::uniform_real_distribution<float> up(-10.0f, 10.0f), u01(0.0f, 1.0f);
    Vertex v{flat_point({up(rng), up(rng), up(rng)}), {}};
    const float z = 1 - 2 * u01(rng), phi = float(2 * kPiD) * u01(rng);
    const float r = std::sqrt(std::max(0.0f, 1 - z * z));
    v.wo = {r * std::cos(phi), r * std::sin(phi), z};
    if (v.wo.z == 0) v.wo.z = 1e-3f;
    return v;
}

/// Which diffuse reflectance f shows at this vertex (the same-side f of a Lambertian).
float diffuse_reflectance_seen(const Material& m, const Vertex& v, const Vec3f& wi) {
    const SampledWavelengths wl = SampledWavelengths::sample_uniform(0.5f);
    return m.f(v.sp, v.wo, wi, wl)[0] * float(kPiD);
}

TEST(MaterialsMore, MixAmountZeroAndOneSelectOneMaterial) {
    const auto a = std::make_shared<DiffuseMaterial>(constant_tex(0.2f));
    const auto b = std::make_shared<DiffuseMaterial>(constant_tex(0.8f));
    const MixMaterial zero(a, b, constant_tex(0.0f)), one(a, b, constant_tex(1.0f)),
        neg(a, b, constant_tex(-1.0f)), big(a, b, constant_tex(3.0f));
    std::mt19937 rng(90);
    for (int i = 0; i < 2000; ++i) {
        const Vertex v = random_vertex(rng);
        const Vec3f wi = v.wo.z > 0 ? Vec3f{0, 0, 1} : Vec3f{0, 0, -1};
        EXPECT_NEAR(diffuse_reflectance_seen(zero, v, wi), 0.2f, 1e-6f);
        EXPECT_NEAR(diffuse_reflectance_seen(neg, v, wi), 0.2f, 1e-6f);
        EXPECT_NEAR(diffuse_reflectance_seen(one, v, wi), 0.8f, 1e-6f);
        EXPECT_NEAR(diffuse_reflectance_seen(big, v, wi), 0.8f, 1e-6f);
    }
}

TEST(MaterialsMore, MixFrequencyIsAmount) {
    // pbrt-v4: materials[0] if amount < u else materials[1] — the second with probability amount.
    const auto a = std::make_shared<DiffuseMaterial>(constant_tex(0.2f));
    const auto b = std::make_shared<DiffuseMaterial>(constant_tex(0.8f));
    for (float amount : {0.3f, 0.75f}) {
        const MixMaterial m(a, b, constant_tex(amount));
        std::mt19937 rng(100);
        constexpr int kN = 100000;
        int chose_b = 0;
        for (int i = 0; i < kN; ++i) {
            const Vertex v = random_vertex(rng);
            const Vec3f wi = v.wo.z > 0 ? Vec3f{0, 0, 1} : Vec3f{0, 0, -1};
            const float seen = diffuse_reflectance_seen(m, v, wi);
            ASSERT_TRUE(std::abs(seen - 0.2f) < 1e-6f || std::abs(seen - 0.8f) < 1e-6f) << seen;
            chose_b += seen > 0.5f;
            // The rule itself, on the hash value the choice reads.
            EXPECT_EQ(seen > 0.5f, !(amount < m.hash_u(v.sp, v.wo)));
        }
        const double sigma = std::sqrt(amount * (1.0 - amount) / kN);
        EXPECT_NEAR(double(chose_b) / kN, amount, 4 * sigma) << amount;
    }
}

TEST(MaterialsMore, MixNestedChoicesAreIndependent) {
    // mix(mix(A, B, ½), C, ½): A, B ¼ each and C ½ only if the two levels hash differently.
    const auto A = std::make_shared<DiffuseMaterial>(constant_tex(0.1f));
    const auto B = std::make_shared<DiffuseMaterial>(constant_tex(0.5f));
    const auto C = std::make_shared<DiffuseMaterial>(constant_tex(0.9f));
    const auto inner = std::make_shared<MixMaterial>(A, B, constant_tex(0.5f));
    const MixMaterial outer(inner, C, constant_tex(0.5f));
    EXPECT_NE(inner->salt(), outer.salt());
    std::mt19937 rng(110);
    constexpr int kN = 60000;
    int count[3] = {0, 0, 0};
    for (int i = 0; i < kN; ++i) {
        const Vertex v = random_vertex(rng);
        const Vec3f wi = v.wo.z > 0 ? Vec3f{0, 0, 1} : Vec3f{0, 0, -1};
        const float seen = diffuse_reflectance_seen(outer, v, wi);
        count[seen < 0.3f ? 0 : seen < 0.7f ? 1 : 2] += 1;
    }
    for (int k = 0; k < 3; ++k) {
        const double p = k == 2 ? 0.5 : 0.25, sigma = std::sqrt(p * (1 - p) / kN);
        EXPECT_NEAR(double(count[k]) / kN, p, 4 * sigma) << k;
    }
}

TEST(MaterialsMore, MixFPdfAndSampleAgreeOnTheChoice) {
    // Two diffuse materials (0.2, 0.8) tell the choice by f; a diffuse and a diffusetransmission
    // one (pdf ½ cos/π on the same side, and > 0 on the other) tell it by pdf too.
    const auto a = std::make_shared<DiffuseMaterial>(constant_tex(0.2f));
    const auto b = std::make_shared<DiffuseMaterial>(constant_tex(0.8f));
    const auto dt =
        std::make_shared<DiffuseTransmissionMaterial>(constant_tex(0.5f), constant_tex(0.5f), 1.0f);
    const MixMaterial ab(a, b, constant_tex(0.4f)), adt(a, dt, constant_tex(0.6f));
    std::mt19937 rng(120);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    int seen_a = 0, seen_b = 0, seen_dt = 0;
    for (int i = 0; i < 3000; ++i) {
        const Vertex v = random_vertex(rng);
        const Vec3f up = v.wo.z > 0 ? Vec3f{0, 0, 1} : Vec3f{0, 0, -1};
        const float uc = u01(rng), u0 = u01(rng), u1 = u01(rng);
        const SampledWavelengths wl0 = SampledWavelengths::sample_uniform(u01(rng));

        const float r = diffuse_reflectance_seen(ab, v, up);
        const Material& chosen = r < 0.5f ? static_cast<const Material&>(*a) : *b;
        (r < 0.5f ? seen_a : seen_b) += 1;
        SampledWavelengths w1 = wl0, w2 = wl0;
        BsdfSample sm, sc;
        ASSERT_EQ(ab.sample(v.sp, v.wo, uc, u0, u1, w1, sm),
                  chosen.sample(v.sp, v.wo, uc, u0, u1, w2, sc));
        EXPECT_EQ(sm.f[0], sc.f[0]);
        EXPECT_EQ(sm.wi.x, sc.wi.x);
        EXPECT_EQ(sm.pdf, sc.pdf);
        // And sample()'s f is what f() says for that direction at this vertex.
        EXPECT_FLOAT_EQ(sm.f[0], ab.f(v.sp, v.wo, sm.wi, wl0)[0]);
        EXPECT_EQ(ab.pdf(v.sp, v.wo, sm.wi), chosen.pdf(v.sp, v.wo, sm.wi));

        // f says which one (the diffuse's 0.2 or the sheet's 0.5); pdf and sample must agree.
        const float r2 = diffuse_reflectance_seen(adt, v, up);
        const bool is_dt = r2 > 0.35f;
        seen_dt += is_dt;
        const Material& c2 = is_dt ? static_cast<const Material&>(*dt) : *a;
        EXPECT_EQ(adt.pdf(v.sp, v.wo, up), c2.pdf(v.sp, v.wo, up));
        EXPECT_EQ(adt.pdf(v.sp, v.wo, -up), is_dt ? dt->pdf(v.sp, v.wo, -up) : 0.0f);
        SampledWavelengths w3 = wl0;
        BsdfSample s2;
        ASSERT_TRUE(adt.sample(v.sp, v.wo, uc, u0, u1, w3, s2));
        EXPECT_EQ(s2.pdf, [&] {
            SampledWavelengths w4 = wl0;
            BsdfSample s;
            c2.sample(v.sp, v.wo, uc, u0, u1, w4, s);
            return s.pdf;
        }());
        if (!is_dt) {
            EXPECT_FALSE(s2.transmission);
        }
    }
    EXPECT_GT(seen_a, 500);
    EXPECT_GT(seen_b, 500);
    EXPECT_GT(seen_dt, 1000);
}

TEST(MaterialsMore, MixSpecularAlbedoAndDeterminism) {
    const auto glass = std::make_shared<ThinDielectricMaterial>(nullptr);
    const auto d = std::make_shared<DiffuseMaterial>(constant_tex(0.4f));
    EXPECT_TRUE(MixMaterial(glass, glass, constant_tex(0.5f)).is_specular());
    EXPECT_FALSE(MixMaterial(glass, d, constant_tex(0.5f)).is_specular());
    EXPECT_FALSE(MixMaterial(d, glass, constant_tex(0.5f)).is_specular());
    EXPECT_EQ(MixMaterial(d, glass, nullptr).amount(flat_point()), 0.5f);  // pbrt's default

    // albedo: the expectation of the choice (thin glass's albedo is 1).
    const SurfacePoint sp = flat_point();
    const SampledWavelengths wl = SampledWavelengths::sample_uniform(0.3f);
    EXPECT_NEAR(MixMaterial(d, glass, constant_tex(0.25f)).albedo(sp, wl)[0], 0.75f * 0.4f + 0.25f,
                1e-6f);
    EXPECT_EQ(MixMaterial(d, glass, constant_tex(0.0f)).albedo(sp, wl)[0], 0.4f);

    // The choice is a pure function of (p, wo): repeatable, and it does depend on wo.
    const MixMaterial m(d, glass, constant_tex(0.5f));
    const Vec3f wo1 = spherical(0.5, 0.5);
    const float u1 = m.hash_u(sp, wo1);
    EXPECT_EQ(u1, MixMaterial(d, glass, constant_tex(0.5f)).hash_u(sp, wo1));
    int differs = 0;
    for (int i = 1; i < 20; ++i) differs += m.hash_u(sp, spherical(0.5, 0.5 + 0.1 * i)) != u1;
    EXPECT_GT(differs, 15);
    EXPECT_GE(u1, 0.0f);
    EXPECT_LT(u1, 1.0f);
}



TEST(MaterialsMore, FactoryBuildsTheThreeMaterialsAndChecksMix) {
    const std::string named =
        "MakeNamedMaterial \"a\" \"string type\" \"diffuse\"\n"
        "MakeNamedMaterial \"b\" \"string type\" \"thindielectric\" \"float eta\" [1.4]\n";
    EXPECT_EQ(scene_build_error(named + "MakeNamedMaterial \"m\" \"string type\" \"mix\" \"string materials\" [\"a\" \"b\"] \"float amount\" [0.3]\n"
                                  "NamedMaterial \"m\"\nShape \"sphere\"\n"
                                  "Material \"diffusetransmission\" \"rgb transmittance\" [0.2 0.3 0.4] \"float scale\" [0.9]\n"
                                  "Shape \"sphere\"\n"),
              "");
    auto expect_error = [&](const std::string& world, const std::string& want) {
        const std::string e = scene_build_error(named + world);
        EXPECT_NE(e.find(want), std::string::npos) << "got: " << e;
        EXPECT_NE(e.find("t.pbrt:"), std::string::npos) << e;
    };
    expect_error("Material \"mix\" \"string materials\" [\"a\" \"nope\"]\nShape \"sphere\"\n",
                 "no named material \"nope\"");
    expect_error("Material \"mix\" \"string materials\" [\"a\"]\nShape \"sphere\"\n",
                 "needs exactly two material names, got 1");
    expect_error("Material \"mix\"\nShape \"sphere\"\n", "\"string materials\" (two named materials) is required");
    expect_error("Material \"diffusetransmission\" \"float scale\" [-1]\nShape \"sphere\"\n", "must be ≥ 0");
    // A mix of mixes that refers back to itself is caught, not a stack overflow.
    expect_error("MakeNamedMaterial \"x\" \"string type\" \"mix\" \"string materials\" [\"a\" \"x\"]\n"
                 "NamedMaterial \"x\"\nShape \"sphere\"\n",
                 "nest more than 32 deep");
}

}  // namespace
}  // namespace tessera
