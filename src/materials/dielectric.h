// pbrt-v4 "dielectric": a glass-like interface, smooth (Fresnel-weighted specular reflection and
// refraction) or rough (Trowbridge–Reitz with the generalised half vector; decided per hit when
// the roughness is a texture), optional dispersion and Tessera's Beer–Lambert absorption for
// tinted glass.
#pragma once

#include "materials/material.h"
#include "materials/microfacet.h"
#include "spectral/spectrum.h"

namespace tessera {

/// pbrt-v4's DielectricBxDF in a local frame (z = the interface normal, on the side of η = 1):
/// the lobes of DielectricMaterial and of the coating of the layered materials. eta = η_below /
/// η_above. `radiance` divides transmission by η² (camera paths; false for importance, the
/// adjoint direction); reflect/transmit restrict which lobes sample() and pdf() may choose
/// (pbrt's BxDFReflTransFlags): with one of them only, that lobe is chosen with probability 1.
struct DielectricLobe {
    float eta = 1.5f;
    TrowbridgeReitz distrib{0, 0};

    /// pbrt's flags: a delta interface when smooth (eta = 1 included); glossy otherwise.
    bool specular() const { return distrib.effectively_smooth(); }
    /// Rough lobes (0 when smooth or eta = 1), no cosine.
    float f(const Vec3f& wo, const Vec3f& wi, bool radiance) const;
    /// Solid-angle density of sample() with the same lobe restriction (0 when smooth).
    float pdf(const Vec3f& wo, const Vec3f& wi, bool reflect, bool transmit) const;
    /// Fresnel-weighted choice between the allowed lobes; `out` gets f, local wi, pdf, specular,
    /// eta (crossed ratio) and transmission. False when nothing is produced.
    bool sample(const Vec3f& wo, float uc, float u0, float u1, bool radiance, bool reflect,
                bool transmit, BsdfSample& out) const;
};

/// The shading normal ns points to the outside: eta = η_inside / η_outside. Transmission values
/// are divided by η² (radiance transport for camera paths, pbrt's TransportMode::Radiance).
/// A non-constant eta spectrum is dispersive: sample() terminates the secondary wavelengths and
/// all lobes use eta(λ0), the hero wavelength.
class DielectricMaterial final : public Material {
  public:
    /// eta: relative IOR spectrum (nullptr → 1.5). absorption: σ_a per scene unit or nullptr.
    DielectricMaterial(SpectrumPtr eta, SurfaceRoughness roughness,
                       SpectrumPtr absorption = nullptr);

    /// Rough at sp only (smooth lobes are deltas → 0): reflection D·F·G/(4|cos θo cos θi|) on
    /// the side of wo, transmission through the generalised half vector on the other side.
    SampledSpectrum f(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                      const SampledWavelengths& wl) const override;
    /// Solid-angle density of sample() where rough (0 where smooth). The interface gives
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
    /// Smooth everywhere (constant roughness), or a constant eta of 1 (a pass-through).
    bool is_specular() const override;
    /// 1: the interface itself absorbs nothing (the AOV shows clear glass as white).
    SampledSpectrum albedo(const SurfacePoint& sp, const SampledWavelengths& wl) const override;
    std::string name() const override { return "dielectric"; }
    bool absorbs() const override { return absorption_ != nullptr; }
    /// σ_a(λ) per scene unit (0 when no absorption was given).
    SampledSpectrum absorption(const SampledWavelengths& wl) const override;

    bool dispersive() const { return !eta_->is_constant(); }
    const SurfaceRoughness& roughness() const { return roughness_; }

  private:
    float eta_at(float lambda) const;
    DielectricLobe lobe(float eta, const SurfacePoint& sp) const {
        return {eta, roughness_.at(sp)};
    }

    SpectrumPtr eta_;
    SurfaceRoughness roughness_;
    SpectrumPtr absorption_;
};

}  // namespace tessera
