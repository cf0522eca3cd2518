// pbrt-v4 "diffusetransmission": a Lambertian sheet that scatters diffusely to both sides —
// f = R/π on the side of wo, T/π on the other (leaves, paper, lampshades).
//
// pbrt parameters: "spectrum|rgb|texture reflectance" (default 0.25), "spectrum|rgb|texture
// transmittance" (default 0.25), "float scale" (default 1) multiplying both; scale·R and scale·T
// are clamped to [0, 1] per wavelength as pbrt-v4 does.
#pragma once

#include "materials/material.h"
#include "materials/texture.h"

namespace tessera {

/// pbrt-v4's DiffuseTransmissionBxDF. sample() chooses reflection with probability
/// pr/(pr + pt), pr = max over the path's wavelengths of R, pt the same of T (pbrt's
/// MaxComponentValue), and cosine-samples the chosen hemisphere; pdf accordingly.
/// pdf() gets no wavelengths: it evaluates pr and pt at 550 nm, which is exact for grey
/// (constant) R and T; where the two may differ sample() sets pdf_is_proportional, so that the
/// path integrator takes both MIS densities from pdf() (its weights still sum to 1) while the
/// throughput keeps the exact f/pdf of the sample.
class DiffuseTransmissionMaterial final : public Material {
  public:
    /// r, t: nullptr → pbrt-v4's default 0.25.
    DiffuseTransmissionMaterial(SpectrumTexturePtr r, SpectrumTexturePtr t, float scale = 1);

    SampledSpectrum f(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                      const SampledWavelengths& wl) const override;
    float pdf(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi) const override;
    /// pdf with the lobe probabilities taken at wl (what sample() uses).
    float pdf_at(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                 const SampledWavelengths& wl) const;
    bool sample(const SurfacePoint& sp, const Vec3f& wo, float uc, float u0, float u1,
                SampledWavelengths& wl, BsdfSample& out) const override;
    /// R + T: the directional albedo ∫ f |cos θi| dωi over the whole sphere (pbrt-v4's rho()).
    SampledSpectrum albedo(const SurfacePoint& sp, const SampledWavelengths& wl) const override;
    std::string name() const override { return "diffusetransmission"; }

    /// Clamped scale·R and scale·T at sp.
    SampledSpectrum reflectance(const SurfacePoint& sp, const SampledWavelengths& wl) const;
    SampledSpectrum transmittance(const SurfacePoint& sp, const SampledWavelengths& wl) const;

  private:
    struct LobeProbabilities {
        float reflect = 0, transmit = 0;
    };
    /// pr/(pr + pt) and pt/(pr + pt) at wl; false when both lobes are black there.
    bool lobe_probabilities(const SurfacePoint& sp, const SampledWavelengths& wl,
                            LobeProbabilities& p) const;
    float pdf_with(const LobeProbabilities& p, const SurfacePoint& sp, const Vec3f& wo,
                   const Vec3f& wi) const;

    SpectrumTexturePtr r_, t_;
    float scale_;
};

}  // namespace tessera
