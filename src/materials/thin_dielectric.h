// pbrt-v4 "thindielectric": a thin slab of glass (a window pane, a soap film) whose two parallel
// interfaces are collapsed into one surface. Light is either mirrored or passes straight through
// undeviated; the reflectance sums the infinite series of internal bounces between the faces.
//
// pbrt parameters: "float eta" or "spectrum eta" (default 1.5). Smooth only (pbrt-v4 has no
// rough thin dielectric).
#pragma once

#include "materials/material.h"
#include "spectral/spectrum.h"

namespace tessera {

/// pbrt-v4's ThinDielectricBxDF. With R0 the single-interface Fresnel reflectance at |cos θo|,
/// the slab reflects R = R0 + T0²R0/(1 − R0²) = 2R0/(1 + R0) and transmits T = 1 − R (nothing
/// is absorbed). Both lobes are deltas: f() and pdf() are 0, sample() picks the mirror direction
/// with probability R/(R + T) from uc, otherwise wi = −wo; the delta weights are R/|cos θi| and
/// T/|cos θi| (no η² scaling: the ray leaves into the medium it came from, so eta = 1).
/// A non-constant eta spectrum keeps only the hero wavelength (sample() terminates the secondary
/// ones, as pbrt-v4's GetBxDF does) and uses eta(λ0).
class ThinDielectricMaterial final : public Material {
  public:
    /// eta: relative IOR spectrum (nullptr → 1.5).
    explicit ThinDielectricMaterial(SpectrumPtr eta);

    SampledSpectrum f(const SurfacePoint&, const Vec3f&, const Vec3f&,
                      const SampledWavelengths&) const override {
        return SampledSpectrum(0.0f);
    }
    float pdf(const SurfacePoint&, const Vec3f&, const Vec3f&) const override { return 0; }
    bool sample(const SurfacePoint& sp, const Vec3f& wo, float uc, float u0, float u1,
                SampledWavelengths& wl, BsdfSample& out) const override;
    bool is_specular() const override { return true; }
    /// 1: the slab absorbs nothing (as DielectricMaterial's AOV).
    SampledSpectrum albedo(const SurfacePoint&, const SampledWavelengths&) const override {
        return SampledSpectrum(1.0f);
    }
    std::string name() const override { return "thindielectric"; }

    bool dispersive() const { return !eta_->is_constant(); }
    /// The slab's reflectance 2R0/(1 + R0) at cos θ (either side), for eta at λ.
    float reflectance(float cos_theta, float lambda) const;

  private:
    float eta_at(float lambda) const;

    SpectrumPtr eta_;
};

}  // namespace tessera
