// RGB → spectrum as pbrt-v4 (Jakob & Hanika 2019): ρ(λ) = s(c0 λ² + c1 λ + c2) with the
// coefficients looked up in the colour space's build-time table (RgbToSpectrumTable), wrapped as
// pbrt's RGBAlbedoSpectrum, RGBUnboundedSpectrum (2m·ρ_{rgb/2m}) and RGBIlluminantSpectrum
// (2m·ρ_{rgb/2m}·illuminant). Lookups are a few dozen float operations; nothing is fitted.
#pragma once

#include "core/math.h"
#include "spectral/color.h"
#include "spectral/rgb_spectrum_table.h"
#include "spectral/sampled.h"
#include "spectral/spectrum.h"

namespace tessera {

/// eval = scale · ρ(λ) · illuminant(λ) (illuminant factor 1 when absent), in float as pbrt-v4.
/// Immutable, thread-safe.
class SigmoidPolynomialSpectrum final : public Spectrum {
  public:
    explicit SigmoidPolynomialSpectrum(SigmoidPolynomial p, float scale = 1.0f,
                                       SpectrumPtr illuminant = nullptr)
        : p_(p), scale_(scale), illum_(std::move(illuminant)) {}
    float eval(float lambda) const override;
    SampledSpectrum sample(const SampledWavelengths& wl) const override;
    float max_value() const override;
    const SigmoidPolynomial& polynomial() const { return p_; }
    float scale() const { return scale_; }
    /// The illuminant factor (RGB illuminant spectra) or nullptr.
    const SpectrumPtr& illuminant() const { return illum_; }
    /// pbrt-v4 measures an RGB illuminant spectrum's luminance by its illuminant alone.
    const Spectrum& photometric_basis() const override { return illum_ ? *illum_ : *this; }

  private:
    SigmoidPolynomial p_;
    float scale_;
    SpectrumPtr illum_;
};

/// pbrt-v4 RGBAlbedoSpectrum: cs.table()(rgb); rgb components in [0, 1] (std::invalid_argument
/// otherwise, also for NaN). r = g = b is the exact constant (up to float rounding of s).
SpectrumPtr rgb_albedo_spectrum(const Vec3d& rgb, const RgbColorSpace& cs = RgbColorSpace::srgb());
/// pbrt-v4 RGBUnboundedSpectrum: 2m·ρ_{rgb/2m}, m = max component; components finite and ≥ 0.
SpectrumPtr rgb_unbounded_spectrum(const Vec3d& rgb,
                                   const RgbColorSpace& cs = RgbColorSpace::srgb());
/// pbrt-v4 RGBIlluminantSpectrum: 2m·ρ_{rgb/2m}(λ)·cs.illuminant()(λ); components finite, ≥ 0.
SpectrumPtr rgb_illuminant_spectrum(const Vec3d& rgb,
                                    const RgbColorSpace& cs = RgbColorSpace::srgb());

/// Allocation-free forms for per-hit use (image textures, image lights). rgb is used as given
/// (callers clamp/validate): albedo needs [0, 1], the others ≥ 0. Same values as the above.
SampledSpectrum sample_rgb_albedo(const RgbColorSpace& cs, const Vec3f& rgb,
                                  const SampledWavelengths& wl);
SampledSpectrum sample_rgb_unbounded(const RgbColorSpace& cs, const Vec3f& rgb,
                                     const SampledWavelengths& wl);
SampledSpectrum sample_rgb_illuminant(const RgbColorSpace& cs, const Vec3f& rgb,
                                      const SampledWavelengths& wl);

}  // namespace tessera
