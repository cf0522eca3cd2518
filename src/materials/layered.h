// pbrt-v4's layered materials "coateddiffuse" and "coatedconductor": a dielectric coating over a
// diffuse or conductor base, with an optional scattering medium in the slab between them,
// evaluated by pbrt-v4's stochastic random walk (LayeredBxDF, two-sided).
#pragma once

#include <memory>

#include "materials/conductor.h"
#include "materials/material.h"
#include "materials/microfacet.h"
#include "materials/texture.h"
#include "spectral/spectrum.h"

namespace tessera {

struct LayerBase;  // the opaque base layer in the walk (layered.cpp)

/// The slab between the coating and the base (pbrt-v4's LayeredBxDF parameters).
struct LayerSettings {
    float thickness = 0.01f;  ///< slab thickness; extinction is σ_t = 1 per unit (pbrt-v4)
    float g = 0;  ///< Henyey–Greenstein asymmetry, [−1, 1] (evaluated at ±0.99 max)
    /// Float textures for thickness / g, evaluated per hit (nullptr: the value above). Per-hit
    /// values are clamped as the values are: thickness ≥ 0 (NaN → 0), g to [−1, 1] (NaN → 0).
    SpectrumTexturePtr thickness_texture, g_texture;
    SpectrumTexturePtr albedo;  ///< single-scattering albedo of the slab, clamped to [0, 1];
                                ///< nullptr (or constant 0): a purely absorbing slab
    int max_depth = 10;         ///< scattering events per random walk
    int nsamples = 1;           ///< random walks averaged per f() / pdf() evaluation
};

/// What both coated materials share. f() and pdf() are unbiased stochastic estimates (pbrt-v4's
/// LayeredBxDF), each a pure function of its arguments: the walk's random numbers come from a
/// counter-based generator keyed by the bit patterns of the local directions (and, in sample(),
/// of uc, u0, u1), so renders stay bit-reproducible at any thread count. Both sides of the
/// surface see the coating (twoSided). sample() always sets pdf_is_proportional: the integrator
/// must ask pdf() for the MIS density. A non-constant coating eta keeps only the hero
/// wavelength (sample() terminates the secondary ones; f() uses eta(λ0); pdf(), which gets no
/// wavelengths, evaluates eta and the base at 550 nm). Textured roughness, thickness and g are
/// evaluated at the hit; the walk's random numbers stay keyed by the directions alone.
class LayeredMaterial : public Material {
  public:
    bool sample(const SurfacePoint& sp, const Vec3f& wo, float uc, float u0, float u1,
                SampledWavelengths& wl, BsdfSample& out) const override;
    SampledSpectrum f(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                      const SampledWavelengths& wl) const override;
    /// Solid-angle density: pbrt-v4's stochastic estimate mixed with the uniform sphere,
    /// 0.1/(4π) + 0.9·estimate, so it is never 0.
    float pdf(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi) const override;

    const SurfaceRoughness& interface_roughness() const { return interface_; }
    const LayerSettings& settings() const { return layer_; }
    bool dispersive() const { return !eta_->is_constant(); }

  protected:
    /// eta: coating IOR (coating / outside; nullptr → 1.5; a value 0 means 1, as pbrt-v4).
    LayeredMaterial(SurfaceRoughness interface, SpectrumPtr eta, LayerSettings layer);
    float eta_at(float lambda) const;
    /// True when the slab cannot scatter (no albedo, or a constant 0).
    bool clear_slab() const { return layer_.albedo == nullptr; }

    /// The base at sp, evaluated at wl (eta_coat: the coating IOR the walk uses).
    virtual LayerBase base_at(const SurfacePoint& sp, const SampledWavelengths& wl,
                              float eta_coat) const = 0;

    SurfaceRoughness interface_;
    SpectrumPtr eta_;
    LayerSettings layer_;
};

/// pbrt-v4 "coateddiffuse": a Lambertian base of reflectance R (clamped to [0, 1]) under the
/// coating. Never specular (the base is diffuse).
class CoatedDiffuseMaterial final : public LayeredMaterial {
  public:
    CoatedDiffuseMaterial(SpectrumTexturePtr reflectance, SurfaceRoughness interface,
                          SpectrumPtr eta, LayerSettings layer);
    /// The base reflectance R (clamped), what the coating lets show through at normal view.
    SampledSpectrum albedo(const SurfacePoint& sp, const SampledWavelengths& wl) const override;
    std::string name() const override { return "coateddiffuse"; }

  private:
    LayerBase base_at(const SurfacePoint& sp, const SampledWavelengths& wl,
                      float eta_coat) const override;
    SpectrumTexturePtr reflectance_;
};

/// pbrt-v4 "coatedconductor": a conductor base (η + iκ, or the "reflectance" form) under the
/// coating; the base's IOR is taken relative to the coating (η/η_coat, κ/η_coat), as pbrt-v4.
class CoatedConductorMaterial final : public LayeredMaterial {
  public:
    /// base: the conductor as if uncoated (its IOR and roughness).
    CoatedConductorMaterial(std::shared_ptr<const ConductorMaterial> base,
                            SurfaceRoughness interface, SpectrumPtr eta, LayerSettings layer);
    /// Only when the coating and the base are both smooth everywhere (constant roughness) and
    /// the slab does not scatter.
    bool is_specular() const override;
    /// The uncoated base's normal-incidence Fresnel reflectance.
    SampledSpectrum albedo(const SurfacePoint& sp, const SampledWavelengths& wl) const override;
    std::string name() const override { return "coatedconductor"; }
    const ConductorMaterial& base() const { return *base_; }

  private:
    LayerBase base_at(const SurfacePoint& sp, const SampledWavelengths& wl,
                      float eta_coat) const override;
    std::shared_ptr<const ConductorMaterial> base_;
};

}  // namespace tessera
