// Colorimetry: CIE 1931 2° colour matching functions, pbrt-v4's RGB colour spaces (sRGB,
// DCI-P3, Rec. 2020, ACES2065-1: primaries, illuminant, XYZ ↔ RGB, RGB → spectrum table) and the
// sRGB transfer function. Tables from data/cie and data/color (see data/PROVENANCE.md).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/math.h"
#include "spectral/rgb_spectrum_table.h"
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

/// One of pbrt-v4's RGB colour spaces (util/colorspace.cpp). The XYZ ↔ RGB matrices are pbrt's
/// construction in double: primaries as XYZ with Y = 1, scaled so that rgb (1, 1, 1) maps to the
/// white, the chromaticity of the illuminant under the 1931 observer (1 nm sums). Singletons,
/// built on first use; immutable and thread-safe.
class RgbColorSpace {
  public:
    /// sRGB: BT.709 primaries (0.64, 0.33), (0.30, 0.60), (0.15, 0.06), illuminant D65.
    static const RgbColorSpace& srgb();
    /// DCI-P3 (P3-D65): (0.68, 0.32), (0.265, 0.69), (0.15, 0.06), D65.
    static const RgbColorSpace& dci_p3();
    /// Rec. ITU-R BT.2020: (0.708, 0.292), (0.17, 0.797), (0.131, 0.046), D65.
    static const RgbColorSpace& rec2020();
    /// ACES2065-1: (0.7347, 0.2653), (0, 1), (0.0001, −0.077), illuminant "illum-acesD60".
    static const RgbColorSpace& aces2065_1();
    /// By pbrt-v4's ColorSpace name, case-insensitive as pbrt ("srgb", "dci-p3", "rec2020",
    /// "aces2065-1"); nullptr when unknown.
    static const RgbColorSpace* named(std::string_view name);
    /// The accepted names, in that order (for messages).
    static const std::vector<std::string>& names();

    /// pbrt-v4's name (lower case).
    const std::string& name() const { return name_; }
    /// The space's illuminant as pbrt-v4's RGBColorSpace holds it: the named spectrum
    /// ("stdillum-D65" or "illum-acesD60", normalised to Σȳ·S = CIE_Y_integral) as a 1 nm
    /// DenselySampledSpectrum. RGB illuminant spectra multiply by it; it is the default L/I of
    /// lights declared in this space.
    const SpectrumPtr& illuminant() const { return illuminant_; }
    /// XYZ of the white, Y = 1.
    const Vec3d& white() const { return white_; }
    Vec3d to_rgb(const Vec3d& xyz) const;
    Vec3d to_xyz(const Vec3d& rgb) const;
    /// The build-time RGB → spectrum table of this space.
    const RgbToSpectrumTable& table() const { return *table_; }

  private:
    RgbColorSpace(std::string name, const double (&xy)[3][2], const char* illuminant_name);
    std::string name_;
    SpectrumPtr illuminant_;
    Vec3d white_;
    double rgb_from_xyz_[3][3], xyz_from_rgb_[3][3];
    const RgbToSpectrumTable* table_;
};

/// Linear sRGB from XYZ: RgbColorSpace::srgb().to_rgb (white of the 1 nm D65 table
/// (0.950471, 1, 1.088828)).
Vec3d xyz_to_linear_srgb(const Vec3d& xyz);
Vec3d linear_srgb_to_xyz(const Vec3d& rgb);
/// sRGB transfer function (IEC 61966-2-1) for display encoding, input clamped to [0, 1].
float srgb_encode(float linear);
float srgb_decode(float encoded);

/// The CIE D65 illuminant table (relative, 100 at 560 nm), 1 nm, 300–830.
const PiecewiseLinearSpectrum& cie_d65();

}  // namespace tessera
