// pbrt-v4 "dielectric": a glass-like interface, smooth (Fresnel-weighted specular reflection and
// refraction) or rough (Trowbridge–Reitz with the generalised half vector), optional dispersion
// and Tessera's Beer–Lambert absorption for tinted glass.
#pragma once

#include "materials/material.h"
#include "materials/microfacet.h"
#include "spectral/spectrum.h"

namespace tessera {

/// The shading normal ns points to the outside: eta = η_inside / η_outside. Transmission values
/// are divided by η² (radiance transport for camera paths, pbrt's TransportMode::Radiance).
/// A non-constant eta spectrum is dispersive: sample() terminates the secondary wavelengths and
/// all lobes use eta(λ0), the hero wavelength.
class DielectricMaterial final : public Material {
  public:
    /// eta: relative IOR spectrum (nullptr → 1.5). absorption: σ_a per scene unit or nullptr.
    DielectricMaterial(SpectrumPtr eta, TrowbridgeReitz distrib, SpectrumPtr absorption = nullptr);

    /// Rough only (smooth lobes are deltas → 0): reflection D·F·G/(4|cos θo cos θi|) on the side
    /// of wo, transmission through the generalised half vector on the other side.
    SampledSpectrum f(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                      const SampledWavelengths& wl) const override;
    /// Solid-angle density of sample() for rough surfaces (0 when smooth). The interface gives
    /// no wavelengths, so a dispersive eta is evaluated at 550 nm here; pdf_at() is exact.
    float pdf(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi) const override;
    /// pdf with eta taken at wl.lambda[0] (what sample() uses).
    float pdf_at(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                 const SampledWavelengths& wl) const;
    /// uc chooses reflection (probability R, the Fresnel reflectance at wo, or at the sampled
    /// microfacet when rough) or transmission (1 − R); (u0, u1) draw the visible normal when
    /// rough. Sets eta (the IOR ratio crossed; 1 for reflection), transmission, specular.
    bool sample(const SurfacePoint& sp, const Vec3f& wo, float uc, float u0, float u1,
                SampledWavelengths& wl, BsdfSample& out) const override;
    bool is_specular() const override;
    /// 1: the interface itself absorbs nothing (the AOV shows clear glass as white).
    SampledSpectrum albedo(const SurfacePoint& sp, const SampledWavelengths& wl) const override;
    std::string name() const override { return "dielectric"; }
    bool absorbs() const override { return absorption_ != nullptr; }
    /// σ_a(λ) per scene unit (0 when no absorption was given).
    SampledSpectrum absorption(const SampledWavelengths& wl) const override;

    bool dispersive() const { return !eta_->is_constant(); }
    const TrowbridgeReitz& distribution() const { return distrib_; }

  private:
    float eta_at(float lambda) const;
    bool smooth() const { return distrib_.effectively_smooth(); }
    SampledSpectrum f_local(const Vec3f& wo, const Vec3f& wi, float eta) const;
    float pdf_local(const Vec3f& wo, const Vec3f& wi, float eta) const;

    SpectrumPtr eta_;
    TrowbridgeReitz distrib_;
    SpectrumPtr absorption_;
};

}  // namespace tessera
