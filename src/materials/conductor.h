// pbrt-v4 "conductor": metal reflection with a complex IOR η + iκ per wavelength; a perfect
// mirror when smooth, a Trowbridge–Reitz microfacet BRDF (visible-normal sampling) when rough
// (decided per hit when the roughness is a texture).
#pragma once

#include "materials/material.h"
#include "materials/microfacet.h"
#include "materials/texture.h"

namespace tessera {

/// pbrt-v4's ConductorBxDF in a local frame (z = normal; both sides reflect): a mirror when the
/// distribution is smooth, Trowbridge–Reitz microfacet reflection otherwise, with the complex
/// relative IOR η + iκ per wavelength. Shared by ConductorMaterial and the coated conductor.
struct ConductorLobe {
    TrowbridgeReitz distrib{0, 0};
    SampledSpectrum eta, k;

    bool specular() const { return distrib.effectively_smooth(); }
    /// D·F·G / (4 |cos θo| |cos θi|) for wo, wi on the same side; 0 otherwise and when smooth.
    SampledSpectrum f(const Vec3f& wo, const Vec3f& wi) const;
    /// Visible-normal density converted to wi; 0 when smooth or on opposite sides.
    float pdf(const Vec3f& wo, const Vec3f& wi) const;
    /// Mirror (pdf 1, specular) or a reflection about a visible normal from (u0, u1); local wi.
    bool sample(const Vec3f& wo, float u0, float u1, BsdfSample& out) const;
};

class ConductorMaterial final : public Material {
  public:
    /// Complex IOR from eta (η) and k (κ) textures (dimensionless, per wavelength).
    ConductorMaterial(SpectrumTexturePtr eta, SpectrumTexturePtr k, SurfaceRoughness roughness);
    /// pbrt-v4's "reflectance" form: η = 1 and κ = 2√r / √(1 − r), r clamped to [0, 0.9999], so
    /// that the normal-incidence reflectance equals r.
    static std::shared_ptr<ConductorMaterial> from_reflectance(SpectrumTexturePtr reflectance,
                                                               SurfaceRoughness roughness);

    /// Rough at sp: D·F·G / (4 |cos θo| |cos θi|) for wo, wi on the same side of ns (either
    /// side); 0 otherwise and where the surface is smooth (delta).
    SampledSpectrum f(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                      const SampledWavelengths& wl) const override;
    /// Visible-normal density converted to wi: D_wo(wm) / (4 |wo·wm|); 0 where smooth.
    float pdf(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi) const override;
    /// Smooth at sp: the mirror direction, f = F/|cos θ|, pdf 1, specular. Rough: reflect wo
    /// about a visible normal drawn from (u0, u1); uc unused.
    bool sample(const SurfacePoint& sp, const Vec3f& wo, float uc, float u0, float u1,
                SampledWavelengths& wl, BsdfSample& out) const override;
    /// Smooth everywhere (a textured roughness is not, even where it is 0 at some hits).
    bool is_specular() const override { return roughness_.smooth_everywhere(); }
    /// Normal-incidence Fresnel reflectance.
    SampledSpectrum albedo(const SurfacePoint& sp, const SampledWavelengths& wl) const override;
    std::string name() const override { return "conductor"; }

    /// Complex IOR (η, κ) at sp and wl (from the reflectance form when given).
    void ior(const SurfacePoint& sp, const SampledWavelengths& wl, SampledSpectrum& eta,
             SampledSpectrum& k) const;
    /// Per-wavelength Fresnel reflectance at |cos θ| = cos_theta for surface point sp.
    SampledSpectrum fresnel(const SurfacePoint& sp, float cos_theta,
                            const SampledWavelengths& wl) const;
    const SurfaceRoughness& roughness() const { return roughness_; }
    /// The local-frame lobe at sp (its distribution there) with η, κ evaluated at wl.
    ConductorLobe lobe(const SurfacePoint& sp, const SampledWavelengths& wl) const {
        return lobe(sp, wl, roughness_.at(sp));
    }

  private:
    ConductorMaterial(SpectrumTexturePtr eta, SpectrumTexturePtr k, SpectrumTexturePtr reflectance,
                      SurfaceRoughness roughness);
    ConductorLobe lobe(const SurfacePoint& sp, const SampledWavelengths& wl,
                       const TrowbridgeReitz& distrib) const;

    SpectrumTexturePtr eta_, k_, reflectance_;  // reflectance_ set ⇔ the "reflectance" form
    SurfaceRoughness roughness_;
};

}  // namespace tessera
