// RGB → spectrum upsampling (Jakob & Hanika 2019 sigmoid-polynomial model, as pbrt-v4):
// ρ(λ) = s(c0 λ² + c1 λ + c2), s(x) = ½ + x / (2√(1+x²)), fitted per colour to the sRGB value.
#pragma once

#include <array>

#include "core/math.h"
#include "spectral/spectrum.h"

namespace tessera {

/// The sigmoid-polynomial spectrum itself: eval = scale · s(c0 λ² + c1 λ + c2) · illuminant(λ)
/// (the illuminant factor is 1 when absent); s has values in [0, 1]. Immutable, thread-safe.
class SigmoidPolynomialSpectrum final : public Spectrum {
public:
    explicit SigmoidPolynomialSpectrum(std::array<double, 3> c, float scale = 1.0f,
                                       SpectrumPtr illuminant = nullptr)
        : c_(c), scale_(scale), illum_(std::move(illuminant)) {}
    float eval(float lambda) const override;
    float max_value() const override;
    /// Polynomial coefficients (c0, c1, c2) in ρ(λ) = s(c0 λ² + c1 λ + c2), λ in nm (pbrt-v4's
    /// convention; the fit works in a normalised variable internally and converts).
    const std::array<double, 3>& coefficients() const { return c_; }
    float scale() const { return scale_; }
    /// The illuminant factor (RGB illuminant spectra) or nullptr.
    const SpectrumPtr& illuminant() const { return illum_; }
    /// pbrt-v4 measures an RGB illuminant spectrum's luminance by its illuminant alone.
    const Spectrum& photometric_basis() const override { return illum_ ? *illum_ : *this; }

private:
    std::array<double, 3> c_;
    float scale_;
    SpectrumPtr illum_;
};

/// Coefficients whose spectrum, under D65 and the 1931 observer, has linear sRGB `rgb`
/// (components in [0, 1]). Grey r=g=b gives the exact constant.
std::array<double, 3> fit_rgb_sigmoid(const Vec3d& rgb);

/// pbrt-v4 RGBAlbedoSpectrum: rgb components in [0, 1] (throws std::invalid_argument otherwise).
SpectrumPtr rgb_albedo_spectrum(const Vec3d& rgb);
/// pbrt-v4 RGBUnboundedSpectrum: 2m·ρ_{rgb/2m}, m = max component, components ≥ 0.
SpectrumPtr rgb_unbounded_spectrum(const Vec3d& rgb);
/// pbrt-v4 RGBIlluminantSpectrum: 2m·ρ_{rgb/2m}(λ)·D65n(λ), D65n normalised to Y = CIE_Y_integral.
SpectrumPtr rgb_illuminant_spectrum(const Vec3d& rgb);

}  // namespace tessera
