// Unit tests of the layered materials (coateddiffuse, coatedconductor): limits with a closed form
// (an invisible coating, a black base, an index-matched coat over a metal), energy bounds and
// consistency of f with sample, reciprocity in expectation, determinism, textured roughness /
// thickness / g (per hit), and the factory.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "materials/conductor.h"
#include "material_test_util.h"
#include "materials/fresnel.h"
#include "materials/layered.h"
#include "scene/material_factory.h"
#include "scene/parser.h"
#include "scene/scene_builder.h"

namespace tessera {
namespace {

constexpr double kPiD = 3.14159265358979323846;

/// The material of a one-directive scene fragment, e.g. `Material "coateddiffuse" ...`. Fails
/// the test when the factory leaves a parameter unused.
MaterialPtr material(const std::string& directive) {
    SceneDesc d = parse_scene_string("WorldBegin\n" + directive + "\n", "t.pbrt",
                                     {[](const std::string&) {}});
    const MaterialEntity& m = d.materials.back();
    MaterialPtr mat = make_material(m.type, m.params, {}, m.loc);
    EXPECT_TRUE(m.params.unused().empty()) << directive;
    return mat;
}

/// SceneError message of a fragment's material, "" when it builds.
std::string material_error(const std::string& directive) {
    try {
        material(directive);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

/// Running mean and standard error of the mean.
struct Mean {
    double sum = 0, sum2 = 0;
    long n = 0;
    void add(double x) {
        sum += x;
        sum2 += x * x;
        ++n;
    }
    double mean() const { return sum / double(n); }
    double se() const {
        const double m = mean();
        return std::sqrt(std::max(0.0, sum2 / double(n) - m * m) / double(n - 1));
    }
};

/// |a − b| within 4 combined standard errors (plus a float-rounding floor).
void expect_same_mean(const Mean& a, const Mean& b, const std::string& what) {
    const double se = std::sqrt(sqr(a.se()) + sqr(b.se()));
    EXPECT_LT(std::abs(a.mean() - b.mean()), 4 * se + 1e-6)
        << what << ": " << a.mean() << " ± " << a.se() << " vs " << b.mean() << " ± " << b.se();
}

const SampledWavelengths kWl = SampledWavelengths::sample_uniform(0.3f);

/// Uniform direction on the hemisphere of sign `side` (pdf 1/(2π)).
Vec3f uniform_hemisphere(std::mt19937& g, float side = 1) {
    std::uniform_real_distribution<double> u(0, 1);
    const double z = u(g), phi = 2 * kPiD * u(g);
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    return {float(r * std::cos(phi)), float(r * std::sin(phi)), float(side * z)};
}

/// Directional albedo at wo by sample(): all weights, and the non-specular ones only.
struct SampleAlbedo {
    Mean all, non_specular;
};
SampleAlbedo sample_albedo(const Material& m, const Vec3f& wo, int n, uint32_t seed, int ch = 0) {
    const bool layered = dynamic_cast<const LayeredMaterial*>(&m) != nullptr;
    std::mt19937 g(seed);
    std::uniform_real_distribution<float> u(0, 1);
    SampleAlbedo a;
    const SurfacePoint sp = flat_point();
    for (int i = 0; i < n; ++i) {
        SampledWavelengths wl = kWl;
        BsdfSample bs;
        const float uc = u(g), u0 = u(g), u1 = u(g);
        double w = 0;
        bool spec = false;
        if (m.sample(sp, wo, uc, u0, u1, wl, bs)) {
            EXPECT_EQ(bs.pdf_is_proportional, layered);
            w = bs.f[ch] * std::abs(bs.wi.z) / bs.pdf;
            EXPECT_TRUE(std::isfinite(w));
            spec = bs.specular;
        }
        a.all.add(w);
        a.non_specular.add(spec ? 0.0 : w);
    }
    return a;
}

/// Directional albedo at wo by uniform-hemisphere Monte Carlo of f·cos.
Mean eval_albedo(const Material& m, const Vec3f& wo, int n, uint32_t seed, int ch = 0) {
    std::mt19937 g(seed);
    Mean a;
    for (int i = 0; i < n; ++i) {
        const Vec3f wi = uniform_hemisphere(g);
        a.add(m.f(flat_point(), wo, wi, kWl)[ch] * wi.z * 2 * kPiD);
    }
    return a;
}

TEST(MaterialsLayered, InvisibleCoatingIsTheLambertianBase) {
    // eta 1, no slab (thickness 0 → pbrt's minimum, transmittance 1), albedo 0: f = R/π.
    const auto m = material(
        "Material \"coateddiffuse\" \"float eta\" [1] \"float thickness\" [0] "
        "\"rgb reflectance\" [0.2 0.5 0.8]");
    const SampledSpectrum R = m->albedo(flat_point(), kWl);
    std::mt19937 g(7);
    Mean ratio;
    for (int i = 0; i < 2000; ++i) {
        const float side = i % 2 ? 1.0f : -1.0f;  // two-sided
        const Vec3f wo = uniform_hemisphere(g, side), wi = uniform_hemisphere(g, side);
        const SampledSpectrum f = m->f(flat_point(), wo, wi, kWl);
        for (int c = 0; c < kSpectrumSamples; ++c) ratio.add(f[c] / (R[c] * kInvPi));
        // Opposite sides: the base is opaque.
        EXPECT_TRUE(m->f(flat_point(), wo, -wi, kWl).is_black());
    }
    EXPECT_NEAR(ratio.mean(), 1.0, 4 * ratio.se() + 1e-5) << "mean f / (R/π)";
    for (double theta : {0.2, 0.8, 1.3}) {
        const SampleAlbedo a = sample_albedo(*m, spherical(theta, 0.4), 4000, 11, 1);
        EXPECT_NEAR(a.all.mean(), R[1], 4 * a.all.se() + 1e-5) << "theta " << theta;
    }

    // The default slab (thickness 0.01, σ_t = 1) only attenuates: R/π·exp(−t/cos θo − t/cos θi).
    const auto slab =
        material("Material \"coateddiffuse\" \"float eta\" [1] \"rgb reflectance\" [0.2 0.5 0.8]");
    for (double to : {0.1, 0.7, 1.4})
        for (double ti : {0.3, 1.2}) {
            const Vec3f wo = spherical(to, 0.3), wi = spherical(ti, 2.0);
            const double expect = R[2] * kInvPi * std::exp(-0.01 / wo.z - 0.01 / wi.z);
            EXPECT_NEAR(slab->f(flat_point(), wo, wi, kWl)[2], expect, 1e-5 * expect);
        }
}

TEST(MaterialsLayered, BlackBaseShowsOnlyTheCoatingsSpecularReflection) {
    const auto m = material("Material \"coateddiffuse\" \"rgb reflectance\" [0 0 0]");
    std::mt19937 g(3);
    for (int i = 0; i < 500; ++i) {
        const Vec3f wo = uniform_hemisphere(g), wi = uniform_hemisphere(g);
        EXPECT_TRUE(m->f(flat_point(), wo, wi, kWl).is_black());
    }
    std::uniform_real_distribution<float> u(0, 1);
    for (double theta : {0.0, 0.6, 1.2, 1.5}) {
        const Vec3f wo = spherical(theta, 1.1);
        const float Fr = fresnel_dielectric(wo.z, 1.5f);
        Mean returned;
        const int n = 20000;
        for (int i = 0; i < n; ++i) {
            SampledWavelengths wl = kWl;
            BsdfSample bs;
            const bool ok = m->sample(flat_point(), wo, u(g), u(g), u(g), wl, bs);
            returned.add(ok ? 1.0 : 0.0);
            if (!ok) continue;
            ASSERT_TRUE(bs.specular);
            EXPECT_FALSE(bs.transmission);
            EXPECT_NEAR(bs.wi.x, -wo.x, 1e-6f);
            EXPECT_NEAR(bs.wi.y, -wo.y, 1e-6f);
            EXPECT_NEAR(bs.wi.z, wo.z, 1e-6f);
            // The delta's weight f·|cos| is the Fresnel reflectance; pdf is its probability.
            EXPECT_NEAR(bs.f[0] * std::abs(bs.wi.z), Fr, 1e-5f);
            EXPECT_NEAR(bs.f[0] * std::abs(bs.wi.z) / bs.pdf, 1.0f, 1e-5f);
        }
        // Reflection is chosen with probability F; transmission dies on the black base.
        EXPECT_NEAR(returned.mean(), Fr, 4 * std::sqrt(Fr * (1 - Fr) / n) + 1e-6)
            << "theta " << theta;
    }
}

TEST(MaterialsLayered, WhiteBaseNeverGainsAndSampleAgreesWithEval) {
    for (const char* rough : {"0", "0.05", "0.4"}) {
        const auto m = material(std::string("Material \"coateddiffuse\" \"rgb reflectance\" "
                                            "[1 1 1] \"float roughness\" [") +
                                rough + "]");
        for (double theta : {0.15, 0.8, 1.3}) {
            const Vec3f wo = spherical(theta, 0.7);
            const SampleAlbedo s = sample_albedo(*m, wo, 40000, 21);
            const Mean e = eval_albedo(*m, wo, 40000, 22);
            const std::string what =
                std::string("roughness ") + rough + " theta " + std::to_string(theta);
            std::cout << what << ": albedo by sample " << s.all.mean() << " ± " << s.all.se()
                      << " (non-specular " << s.non_specular.mean() << "), by f " << e.mean()
                      << " ± " << e.se() << "\n";
            EXPECT_LT(s.all.mean(), 1 + 4 * s.all.se()) << what << ": energy gain";
            // Single-scattering GGX at the coat and the walk's truncation lose energy (pbrt-v4
            // too): 0.87 smooth, ~0.7 at roughness 0.05, ~0.45 at 0.4.
            EXPECT_GT(s.all.mean(), 0.35) << what << ": far more loss than expected";
            expect_same_mean(s.non_specular, e, what);
        }
    }
}

TEST(MaterialsLayered, SmoothCoatOverWhiteBaseConservesEnergyWithoutTruncation) {
    // No slab, a walk long enough never to be cut: nothing is lost (sample() and f() alike).
    const auto m = material(
        "Material \"coateddiffuse\" \"rgb reflectance\" [1 1 1] \"float thickness\" [0] "
        "\"integer maxdepth\" [200]");
    for (double theta : {0.1, 0.9, 1.4}) {
        const Vec3f wo = spherical(theta, 0.2);
        const SampleAlbedo s = sample_albedo(*m, wo, 40000, 41);
        std::cout << "theta " << theta << ": albedo " << s.all.mean() << " ± " << s.all.se()
                  << "\n";
        // Each weight is 1 up to rounding (a smooth coat over a white Lambertian base).
        EXPECT_NEAR(s.all.mean(), 1.0, 4 * s.all.se() + 1e-5) << "theta " << theta;
        const double spec = fresnel_dielectric(wo.z, 1.5f);
        expect_same_mean(eval_albedo(*m, wo, 40000, 42), s.non_specular,
                         "f vs sample, theta " + std::to_string(theta));
        // The coat's own mirror reflection is chosen with probability F (binomial error).
        EXPECT_NEAR(s.all.mean() - s.non_specular.mean(), spec,
                    4 * std::sqrt(spec * (1 - spec) / 40000));
    }
}

TEST(MaterialsLayered, ReciprocalInExpectation) {
    // Rough coating over a rough metal with a scattering slab: every estimator branch is used.
    const auto layered = {
        material("Material \"coateddiffuse\" \"rgb reflectance\" [0.7 0.7 0.7] "
                 "\"float roughness\" [0.2] \"float thickness\" [0.2] \"rgb albedo\" [0.6 0.6 0.6] "
                 "\"float g\" [0.4]"),
        material("Material \"coatedconductor\" \"float interface.roughness\" [0.1] "
                 "\"float conductor.roughness\" [0.3] \"float thickness\" [0.1] "
                 "\"rgb albedo\" [0.5 0.5 0.5]"),
    };
    for (const auto& m : layered) {
        std::mt19937 g(5);
        std::uniform_real_distribution<double> u(0, 2 * kPiD);
        for (auto [to, ti] : {std::pair{0.3, 1.0}, std::pair{0.9, 1.3}}) {
            Mean fwd, bwd;
            for (int i = 0; i < 20000; ++i) {  // rotations about the (isotropic) normal
                const double phi = u(g);
                const Vec3f wo = spherical(to, phi), wi = spherical(ti, phi + 2.0);
                fwd.add(m->f(flat_point(), wo, wi, kWl)[0]);
                bwd.add(m->f(flat_point(), wi, wo, kWl)[0]);
            }
            expect_same_mean(fwd, bwd, m->name() + " theta_o " + std::to_string(to));
        }
    }
}

TEST(MaterialsLayered, BitIdenticalForIdenticalInputs) {
    const std::string d =
        "Material \"coateddiffuse\" \"float roughness\" [0.3] \"rgb albedo\" [0.4 0.4 0.4] "
        "\"float thickness\" [0.3]";
    const auto a = material(d), b = material(d);
    std::mt19937 g(9);
    std::uniform_real_distribution<float> u(0, 1);
    for (int i = 0; i < 200; ++i) {
        const Vec3f wo = uniform_hemisphere(g), wi = uniform_hemisphere(g);
        const SampledSpectrum f1 = a->f(flat_point(), wo, wi, kWl),
                              f2 = b->f(flat_point(), wo, wi, kWl);
        EXPECT_EQ(std::memcmp(&f1, &f2, sizeof f1), 0);
        const float p1 = a->pdf(flat_point(), wo, wi), p2 = b->pdf(flat_point(), wo, wi);
        EXPECT_EQ(std::memcmp(&p1, &p2, sizeof p1), 0);
        const float uc = u(g), u0 = u(g), u1 = u(g);
        SampledWavelengths w1 = kWl, w2 = kWl;
        BsdfSample s1, s2;
        const bool ok1 = a->sample(flat_point(), wo, uc, u0, u1, w1, s1);
        const bool ok2 = b->sample(flat_point(), wo, uc, u0, u1, w2, s2);
        ASSERT_EQ(ok1, ok2);
        if (!ok1) continue;
        EXPECT_EQ(std::memcmp(&s1.f, &s2.f, sizeof s1.f), 0);
        EXPECT_EQ(std::memcmp(&s1.wi, &s2.wi, sizeof s1.wi), 0);
        EXPECT_EQ(std::memcmp(&s1.pdf, &s2.pdf, sizeof s1.pdf), 0);
        EXPECT_EQ(s1.specular, s2.specular);
    }
}

TEST(MaterialsLayered, IndexMatchedCoatingOverMetalIsTheBareConductor) {
    const std::string base =
        "\"spectrum conductor.eta\" \"metal-Au-eta\" "
        "\"spectrum conductor.k\" \"metal-Au-k\"";
    // Rough base: f equals the bare conductor's; the sampled albedo too.
    const auto coated = material(
        "Material \"coatedconductor\" \"float interface.eta\" [1] "
        "\"float thickness\" [0] \"float conductor.roughness\" [0.2] " +
        base);
    const auto bare = material(
        "Material \"conductor\" \"spectrum eta\" \"metal-Au-eta\" "
        "\"spectrum k\" \"metal-Au-k\" \"float roughness\" [0.2]");
    std::mt19937 g(13);
    for (int i = 0; i < 300; ++i) {
        const Vec3f wo = uniform_hemisphere(g), wi = uniform_hemisphere(g);
        const SampledSpectrum fc = coated->f(flat_point(), wo, wi, kWl),
                              fb = bare->f(flat_point(), wo, wi, kWl);
        for (int c = 0; c < kSpectrumSamples; ++c) EXPECT_NEAR(fc[c], fb[c], 2e-3f * fb[c] + 1e-6f);
    }
    for (double theta : {0.2, 1.0}) {
        const Vec3f wo = spherical(theta, 0.5);
        expect_same_mean(sample_albedo(*coated, wo, 20000, 31).all,
                         sample_albedo(*bare, wo, 20000, 32).all,
                         "sampled albedo, theta " + std::to_string(theta));
    }
    // Smooth base: every sample is the mirror with the conductor's Fresnel weight.
    const auto mirror = material(
        "Material \"coatedconductor\" \"float interface.eta\" [1] \"float thickness\" [0] " + base);
    const auto bare_mirror = material(
        "Material \"conductor\" \"spectrum eta\" \"metal-Au-eta\" \"spectrum k\" \"metal-Au-k\"");
    EXPECT_TRUE(mirror->is_specular());
    for (double theta : {0.0, 0.7, 1.4}) {
        const Vec3f wo = spherical(theta, 2.5);
        SampledWavelengths wl = kWl;
        BsdfSample sc, sb;
        ASSERT_TRUE(mirror->sample(flat_point(), wo, 0.5f, 0.5f, 0.5f, wl, sc));
        ASSERT_TRUE(bare_mirror->sample(flat_point(), wo, 0.5f, 0.5f, 0.5f, wl, sb));
        EXPECT_TRUE(sc.specular);
        for (int c = 0; c < kSpectrumSamples; ++c)
            EXPECT_NEAR(sc.f[c] * sc.wi.z / sc.pdf, sb.f[c] * sb.wi.z / sb.pdf, 1e-4f);
    }
}

TEST(MaterialsLayered, FactoryParametersAndErrors) {
    const auto cd = material(
        "Material \"coateddiffuse\" \"rgb reflectance\" [0.2 0.4 0.6] \"float roughness\" [0.04] "
        "\"float thickness\" [0.05] \"float eta\" [1.33] \"rgb albedo\" [0.5 0.5 0.5] "
        "\"float g\" [0.2] \"integer maxdepth\" [5] \"integer nsamples\" [2] "
        "\"bool remaproughness\" false");
    const auto& c = dynamic_cast<const CoatedDiffuseMaterial&>(*cd);
    EXPECT_NEAR(c.interface_roughness().constant().alpha_x(), 0.04f, 1e-7f);
    const LayerSettings& l = c.settings();  // the values are exact in float
    EXPECT_EQ(std::tuple(l.thickness, l.g, l.max_depth, l.nsamples), std::tuple(0.05f, 0.2f, 5, 2));
    EXPECT_TRUE(l.albedo && !c.is_specular() && !c.dispersive());

    const std::string coat = "\"float interface.roughness\" [0.04] \"float interface.eta\" [1.2] ";
    const std::string metal =
        "\"float conductor.uroughness\" [0.09] "
        "\"float conductor.vroughness\" [0.16] "
        "\"spectrum conductor.eta\" \"metal-Ag-eta\" "
        "\"spectrum conductor.k\" \"metal-Ag-k\"";
    const auto cc = material("Material \"coatedconductor\" " + coat + metal);
    const auto& k = dynamic_cast<const CoatedConductorMaterial&>(*cc);
    // Coat α = √0.04, base (αx, αy) = (√0.09, √0.16): the prefixes select the layer.
    const float alphas[] = {k.interface_roughness().constant().alpha_x(),
                            k.base().roughness().constant().alpha_x(),
                            k.base().roughness().constant().alpha_y()};
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(alphas[i], 0.2f + 0.1f * i, 1e-6f);
    EXPECT_FALSE(k.is_specular());
    const auto refl = material(
        "Material \"coatedconductor\" \"rgb reflectance\" [0.9 0.6 0.3] \"spectrum albedo\" "
        "[360 0 830 0]");
    EXPECT_TRUE(refl->is_specular()) << "smooth coat, smooth metal, albedo 0: all deltas";
    EXPECT_NEAR(refl->albedo(flat_point(), kWl).average(),
                material("Material \"conductor\" \"rgb reflectance\" [0.9 0.6 0.3]")
                    ->albedo(flat_point(), kWl)
                    .average(),
                1e-6);

    // A dispersive coating keeps only the hero wavelength.
    const auto bk7 = material("Material \"coateddiffuse\" \"spectrum eta\" \"glass-BK7\"");
    SampledWavelengths wl = kWl;
    BsdfSample bs;
    bk7->sample(flat_point(), Vec3f{0, 0, 1}, 0.9f, 0.3f, 0.3f, wl, bs);
    EXPECT_TRUE(wl.secondary_terminated());

    struct Bad {
        const char* params;
        const char* names;
    };
    for (const Bad& b :
         {Bad{"\"float thickness\" [-0.1]", "thickness"},
          Bad{"\"integer maxdepth\" [0]", "maxdepth"}, Bad{"\"integer nsamples\" [0]", "nsamples"},
          Bad{"\"float eta\" [-1]", "eta"}, Bad{"\"texture thickness\" \"t\"", "thickness"},
          Bad{"\"float roughness\" [-1]", "roughness"}}) {
        const std::string e = material_error(std::string("Material \"coateddiffuse\" ") + b.params);
        EXPECT_NE(e.find(std::string(" ") + b.names + "\""), std::string::npos)
            << b.params << ": " << e;
        EXPECT_NE(e.find("t.pbrt:2:"), std::string::npos) << e;
    }
    const std::string both = material_error(
        "Material \"coatedconductor\" \"rgb reflectance\" [0.5 0.5 0.5] "
        "\"spectrum conductor.eta\" \"metal-Ag-eta\"");
    EXPECT_NE(both.find("conductor.eta"), std::string::npos) << both;
    EXPECT_NE(material_error("Material \"coatedconductor\" \"float interface.roughness\" [-2]")
                  .find("interface.roughness"),
              std::string::npos);
}

// --- float textures: roughness, thickness and g per hit --------------------------------------

/// The last material of a scene fragment (Texture and Material directives), its "texture"
/// parameters resolved by name in the float or the spectrum namespace (pbrt-v4's two).
MaterialPtr textured_material(const std::string& fragment) {
    SceneDesc d =
        parse_scene_string("WorldBegin\n" + fragment + "\n", "t.pbrt", {[](const std::string&) {}});
    TextureLookup lookup;
    lookup = [&](const std::string& name, const FileLoc&, TextureKind kind) {
        const auto& names = kind == TextureKind::kFloat ? d.float_textures : d.spectrum_textures;
        const auto it = names.find(name);
        return it == names.end() ? nullptr
                                 : make_spectrum_texture(d.textures[size_t(it->second)], lookup);
    };
    const MaterialEntity& m = d.materials.back();
    MaterialPtr mat = make_material(m.type, m.params, lookup, m.loc);
    EXPECT_TRUE(m.params.unused().empty()) << fragment;
    return mat;
}

/// Float checkerboards: 0 (smooth) where ⌊u⌋ + ⌊v⌋ is even, 0.3 where odd; a spectrum texture
/// "paint" (another namespace).
const std::string kChecks =
    "Texture \"checks\" \"float\" \"checkerboard\" \"float tex1\" [0] \"float tex2\" [0.3]\n"
    "Texture \"paint\" \"spectrum\" \"constant\" \"rgb value\" [0.3 0.3 0.3]\n";
const SurfacePoint kSmoothCheck{{0, 0, 0}, {0, 0, 1}, {0, 0, 1}, {0.5f, 0.5f}};
const SurfacePoint kRoughCheck{{0, 0, 0}, {0, 0, 1}, {0, 0, 1}, {1.5f, 0.5f}};

/// f, pdf and sample() of `a` at sp equal `b`'s bit for bit (the walk's random numbers are keyed
/// by the directions only, so the same distribution gives the same estimate).
void expect_identical_at(const SurfacePoint& sp, const Material& a, const Material& b,
                         uint32_t seed, const std::string& what) {
    std::mt19937 g(seed);
    std::uniform_real_distribution<float> u(0, 1);
    int nonzero = 0;
    for (int i = 0; i < 100; ++i) {
        const Vec3f wo = uniform_hemisphere(g), wi = uniform_hemisphere(g);
        const SampledSpectrum fa = a.f(sp, wo, wi, kWl), fb = b.f(sp, wo, wi, kWl);
        EXPECT_EQ(std::memcmp(&fa, &fb, sizeof fa), 0) << what << ": f " << fa[0] << " " << fb[0];
        nonzero += fb[0] > 0;
        const float pa = a.pdf(sp, wo, wi), pb = b.pdf(sp, wo, wi);
        EXPECT_EQ(std::memcmp(&pa, &pb, sizeof pa), 0) << what << ": pdf " << pa << " " << pb;
        const float uc = u(g), u0 = u(g), u1 = u(g);
        SampledWavelengths w1 = kWl, w2 = kWl;
        BsdfSample s1, s2;
        const bool ok = a.sample(sp, wo, uc, u0, u1, w1, s1);
        ASSERT_EQ(ok, b.sample(sp, wo, uc, u0, u1, w2, s2)) << what;
        if (!ok) continue;
        EXPECT_EQ(std::memcmp(&s1.f, &s2.f, sizeof s1.f), 0) << what;
        EXPECT_EQ(std::memcmp(&s1.wi, &s2.wi, sizeof s1.wi), 0) << what;
        EXPECT_EQ(std::memcmp(&s1.pdf, &s2.pdf, sizeof s1.pdf), 0) << what;
        EXPECT_EQ(s1.specular, s2.specular) << what;
    }
    EXPECT_GT(nonzero, 10) << what << ": the comparison must see nonzero f";
}

TEST(MaterialsLayered, TexturedCoatRoughnessIsPerHit) {
    const std::string rgb = "\"rgb reflectance\" [0.2 0.5 0.8] ";
    const auto textured = textured_material(kChecks + "Material \"coateddiffuse\" " + rgb +
                                            "\"texture roughness\" \"checks\"");
    EXPECT_TRUE(dynamic_cast<const LayeredMaterial&>(*textured).interface_roughness().textured());
    const auto rough = material("Material \"coateddiffuse\" " + rgb + "\"float roughness\" [0.3]");
    const auto smooth = material("Material \"coateddiffuse\" " + rgb);
    expect_identical_at(kRoughCheck, *textured, *rough, 71, "rough check");
    expect_identical_at(kSmoothCheck, *textured, *smooth, 72, "smooth check");
    // remaproughness false: the texture value is α.
    const std::string off = "\"bool remaproughness\" false ";
    expect_identical_at(
        kRoughCheck,
        *textured_material(kChecks + "Material \"coateddiffuse\" " + rgb + off +
                           "\"texture roughness\" \"checks\""),
        *material("Material \"coateddiffuse\" " + rgb + off + "\"float roughness\" [0.3]"), 73,
        "unmapped");
}

TEST(MaterialsLayered, TexturedCoatedConductorRoughnessIsPerHit) {
    const std::string metal =
        "\"spectrum conductor.eta\" \"metal-Au-eta\" \"spectrum conductor.k\" \"metal-Au-k\" ";
    const auto textured = textured_material(
        kChecks + "Material \"coatedconductor\" " + metal +
        "\"texture interface.roughness\" \"checks\" \"texture conductor.roughness\" \"checks\"");
    const auto rough = material("Material \"coatedconductor\" " + metal +
                                "\"float interface.roughness\" [0.3] "
                                "\"float conductor.roughness\" [0.3]");
    const auto smooth = material("Material \"coatedconductor\" " + metal);
    ASSERT_TRUE(smooth->is_specular());
    EXPECT_FALSE(textured->is_specular()) << "smooth at some hits only: NEE must stay on";
    expect_identical_at(kRoughCheck, *textured, *rough, 74, "rough check");
    // The smooth check is all deltas: every sample specular, f = 0 for every pair.
    std::mt19937 g(75);
    std::uniform_real_distribution<float> u(0, 1);
    for (int i = 0; i < 100; ++i) {
        const Vec3f wo = uniform_hemisphere(g), wi = uniform_hemisphere(g);
        EXPECT_TRUE(textured->f(kSmoothCheck, wo, wi, kWl).is_black());
        const float pt = textured->pdf(kSmoothCheck, wo, wi),
                    ps = smooth->pdf(kSmoothCheck, wo, wi);
        EXPECT_EQ(pt, ps);
        SampledWavelengths w1 = kWl, w2 = kWl;
        BsdfSample s1, s2;
        const float uc = u(g), u0 = u(g), u1 = u(g);
        const bool ok = textured->sample(kSmoothCheck, wo, uc, u0, u1, w1, s1);
        ASSERT_EQ(ok, smooth->sample(kSmoothCheck, wo, uc, u0, u1, w2, s2));
        if (!ok) continue;
        EXPECT_TRUE(s1.specular);
        EXPECT_EQ(std::memcmp(&s1.f, &s2.f, sizeof s1.f), 0);
        EXPECT_EQ(std::memcmp(&s1.wi, &s2.wi, sizeof s1.wi), 0);
    }
    // Only the base textured: the coat stays rough everywhere, the base is per hit.
    const auto base_only = textured_material(kChecks + "Material \"coatedconductor\" " + metal +
                                             "\"float interface.roughness\" [0.3] "
                                             "\"texture conductor.roughness\" \"checks\"");
    expect_identical_at(
        kSmoothCheck, *base_only,
        *material("Material \"coatedconductor\" " + metal + "\"float interface.roughness\" [0.3]"),
        76, "smooth base under a rough coat");
}

TEST(MaterialsLayered, TexturedThicknessAndG) {
    const std::string tex =
        "Texture \"thick\" \"float\" \"checkerboard\" \"float tex1\" [0.05] \"float tex2\" [0.5]\n"
        "Texture \"aniso\" \"float\" \"checkerboard\" \"float tex1\" [0.3] \"float tex2\" [-0.4]\n";
    const std::string common =
        "Material \"coateddiffuse\" \"float roughness\" [0.1] \"rgb albedo\" [0.6 0.6 0.6] ";
    const auto textured =
        textured_material(tex + common + "\"texture thickness\" \"thick\" \"texture g\" \"aniso\"");
    expect_identical_at(kSmoothCheck, *textured,
                        *material(common + "\"float thickness\" [0.05] \"float g\" [0.3]"), 77,
                        "even check");
    expect_identical_at(kRoughCheck, *textured,
                        *material(common + "\"float thickness\" [0.5] \"float g\" [-0.4]"), 78,
                        "odd check");
    const auto& l = dynamic_cast<const LayeredMaterial&>(*textured).settings();
    EXPECT_TRUE(l.thickness_texture && l.g_texture);
}

TEST(MaterialsLayered, TexturedParametersErrorsNameTheParameter) {
    struct Bad {
        const char* material;
        const char* param;
        const char* texture;
    };
    for (const Bad& b :
         {Bad{"coateddiffuse", "roughness", "missing"},
          Bad{"coateddiffuse", "roughness", "paint"},  // a spectrum texture
          Bad{"coateddiffuse", "thickness", "paint"}, Bad{"coateddiffuse", "g", "missing"},
          Bad{"coatedconductor", "interface.uroughness", "paint"},
          Bad{"coatedconductor", "conductor.vroughness", "missing"}}) {
        // Through the scene builder, whose lookup throws its own error at the parameter.
        std::string e;
        try {
            SceneDesc d = parse_scene_string("WorldBegin\n" + kChecks + "Material \"" + b.material +
                                                 "\" \"texture " + b.param + "\" \"" + b.texture +
                                                 "\"\nShape \"sphere\"\n",
                                             "t.pbrt", {[](const std::string&) {}});
            BuildOptions o;
            o.warnings = [](const std::string&) {};
            build_scene(d, o);
        } catch (const SceneError& err) {
            e = err.what();
        }
        EXPECT_NE(e.find("\"texture " + std::string(b.param) + "\""), std::string::npos)
            << b.param << ": " << e;
        EXPECT_NE(e.find("no float texture named \"" + std::string(b.texture) + "\""),
                  std::string::npos)
            << e;
        EXPECT_NE(e.find("t.pbrt:4:"), std::string::npos) << e;
    }
}

}  // namespace
}  // namespace tessera
