// RGB → spectrum upsampling (Jakob & Hanika 2019 sigmoid-polynomial model, as pbrt-v4):
// ρ(λ) = s(c0 λ² + c1 λ + c2), s(x) = ½ + x / (2√(1+x²)), fitted per colour to the sRGB value.
#pragma once

#include <array>

#include "core/math.h"
#include "spectral/spectrum.h"

namespace tessera {

/// The sigmoid-polynomial spectrum itself (values in (0, 1)).
class SigmoidPolynomialSpectrum final : public Spectrum {
public:
    explicit SigmoidPolynomialSpectrum(std::array<double, 3> c, float scale = 1.0f,
                                       SpectrumPtr illuminant = nullptr)
        : c_(c), scale_(scale), illum_(std::move(illuminant)) {}
    float eval(float lambda) const override;
    float max_value() const override;
    const std::array<double, 3>& coefficients() const { return c_; }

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
