// Colorimetry: CIE 1931 2° colour matching functions, XYZ ↔ linear sRGB (D65) and the sRGB
// transfer function. Tables from data/cie (see data/PROVENANCE.md).
#pragma once

#include "core/math.h"
#include "spectral/spectrum.h"

namespace tessera {

/// Σ_{360..830} ȳ (pbrt-v4's CIE_Y_integral constant; the table sum is 106.856917).
inline constexpr double kCieYIntegral = 106.856895;

/// CMFs at wavelength λ (nm), linear interpolation of the 1 nm table, 0 outside 360–830.
Vec3d cie_xyz_bar(double lambda);
/// CMFs read at lround(λ), as pbrt-v4's film does.
Vec3f cie_xyz_bar_rounded(float lambda);

/// XYZ of a spectrum as a 1 nm sum over 360–830 (pbrt's InnerProduct, not divided by anything).
Vec3d spectrum_to_xyz_sum(const Spectrum& s);

/// Linear sRGB from XYZ with the matrix pbrt-v4 builds from BT.709 primaries and the white of
/// the 1 nm D65 table (0.950471, 1, 1.088828).
Vec3d xyz_to_linear_srgb(const Vec3d& xyz);
Vec3d linear_srgb_to_xyz(const Vec3d& rgb);
/// sRGB transfer function (IEC 61966-2-1) for display encoding, input clamped to [0, 1].
float srgb_encode(float linear);
float srgb_decode(float encoded);

/// The CIE D65 illuminant table (relative, 100 at 560 nm), 1 nm, 300–830.
const PiecewiseLinearSpectrum& cie_d65();

}  // namespace tessera
