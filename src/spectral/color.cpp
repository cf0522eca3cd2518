// Colorimetry: CIE 1931 CMF lookups, 1 nm XYZ sums, pbrt-v4's four RGB colour spaces (matrices
// derived in double from the primaries and the illuminant's white) and the sRGB transfer curve.
#include "spectral/color.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "tessera_tables.inc"

namespace tessera {

namespace {

constexpr int kCmfMin = 360;
constexpr int kCmfMax = 830;
constexpr int kCmfCount = kCmfMax - kCmfMin + 1;

Vec3d cmf_row(int i) {
    const double* row = &tables::k_cie_xyz_1931[i * tables::k_cie_xyz_1931_columns];
    return {row[1], row[2], row[3]};
}

using Mat3 = std::array<std::array<double, 3>, 3>;

Vec3d mul(const Mat3& m, const Vec3d& v) {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

Vec3d apply(const double (&m)[3][3], const Vec3d& v) {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

Mat3 inverse(const Mat3& m) {
    // Adjugate over determinant; the matrices here are well conditioned (cond ≈ 10).
    Mat3 r{};
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            // cofactor of m[j][i] (transposed), cyclic indices avoid explicit signs
            const int r0 = (j + 1) % 3, r1 = (j + 2) % 3, c0 = (i + 1) % 3, c1 = (i + 2) % 3;
            r[i][j] = (m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]) / det;
        }
    return r;
}

// The illuminant tables as published (unnormalised): the white's chromaticity comes from them in
// double, so that the D65 white maps to rgb (1, 1, 1) to rounding.
const PiecewiseLinearSpectrum& raw_illuminant(const std::string& name) {
    static const PiecewiseLinearSpectrum aces = [] {
        const size_t rows = std::size(tables::k_illum_aces_d60) / tables::k_illum_aces_d60_columns;
        std::vector<float> l(rows), v(rows);
        for (size_t r = 0; r < rows; ++r) {
            l[r] = float(tables::k_illum_aces_d60[r * tables::k_illum_aces_d60_columns]);
            v[r] = float(tables::k_illum_aces_d60[r * tables::k_illum_aces_d60_columns + 1]);
        }
        return PiecewiseLinearSpectrum(std::move(l), std::move(v));
    }();
    return name == "illum-acesD60" ? aces : cie_d65();
}

}  // namespace

RgbColorSpace::RgbColorSpace(std::string name, const double (&xy)[3][2],
                             const char* illuminant_name)
    : name_(std::move(name)) {
    const SpectrumPtr named = named_spectrum(illuminant_name);
    if (!named)
        throw std::logic_error(std::string("colour space illuminant missing: ") + illuminant_name);
    illuminant_ = std::make_shared<DenselySampledSpectrum>(*named);
    table_ = RgbToSpectrumTable::named(name_.c_str());
    if (!table_) throw std::logic_error("no RGB-to-spectrum table for colour space " + name_);

    const PiecewiseLinearSpectrum& raw = raw_illuminant(illuminant_name);
    Vec3d w_sum;
    for (int i = 0; i < kCmfCount; ++i) w_sum += cmf_row(i) * double(raw.eval(float(kCmfMin + i)));
    white_ = w_sum / w_sum.y;  // D65: (0.950471, 1, 1.088828)

    Mat3 p{};
    for (int c = 0; c < 3; ++c) {
        const double x = xy[c][0], y = xy[c][1];
        p[0][c] = x / y;
        p[1][c] = 1.0;
        p[2][c] = (1.0 - x - y) / y;
    }
    const Vec3d scale = mul(inverse(p), white_);
    Mat3 m{};
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[r][c] = p[r][c] * scale[c];
    const Mat3 inv = inverse(m);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            xyz_from_rgb_[r][c] = m[r][c];
            rgb_from_xyz_[r][c] = inv[r][c];
        }
}

const RgbColorSpace& RgbColorSpace::srgb() {
    static const RgbColorSpace cs("srgb", {{0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}},
                                  "stdillum-D65");
    return cs;
}

const RgbColorSpace& RgbColorSpace::dci_p3() {
    static const RgbColorSpace cs("dci-p3", {{0.68, 0.32}, {0.265, 0.690}, {0.15, 0.06}},
                                  "stdillum-D65");
    return cs;
}

const RgbColorSpace& RgbColorSpace::rec2020() {
    static const RgbColorSpace cs("rec2020", {{0.708, 0.292}, {0.170, 0.797}, {0.131, 0.046}},
                                  "stdillum-D65");
    return cs;
}

const RgbColorSpace& RgbColorSpace::aces2065_1() {
    static const RgbColorSpace cs("aces2065-1", {{0.7347, 0.2653}, {0.0, 1.0}, {0.0001, -0.077}},
                                  "illum-acesD60");
    return cs;
}

const RgbColorSpace* RgbColorSpace::named(std::string_view name) {
    std::string lower(name);
    for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (lower == "srgb") return &srgb();
    if (lower == "dci-p3") return &dci_p3();
    if (lower == "rec2020") return &rec2020();
    if (lower == "aces2065-1") return &aces2065_1();
    return nullptr;
}

const std::vector<std::string>& RgbColorSpace::names() {
    static const std::vector<std::string> n = {"srgb", "dci-p3", "rec2020", "aces2065-1"};
    return n;
}

Vec3d RgbColorSpace::to_rgb(const Vec3d& xyz) const { return apply(rgb_from_xyz_, xyz); }

Vec3d RgbColorSpace::to_xyz(const Vec3d& rgb) const { return apply(xyz_from_rgb_, rgb); }

Vec3d cie_xyz_bar(double lambda) {
    if (!(lambda >= kCmfMin && lambda <= kCmfMax)) return {};
    const double f = lambda - kCmfMin;
    const int i = std::min(int(f), kCmfCount - 2);
    const double t = f - i;
    return cmf_row(i) * (1.0 - t) + cmf_row(i + 1) * t;
}

Vec3f cie_xyz_bar_rounded(float lambda) {
    if (!(lambda >= kCmfMin - 0.5f && lambda < kCmfMax + 0.5f)) return {};
    const long i = lround_nonnegative(lambda) - kCmfMin;
    if (i < 0 || i >= kCmfCount) return {};
    return Vec3f(cmf_row(int(i)));
}

Vec3d spectrum_to_xyz_sum(const Spectrum& s) {
    Vec3d sum;
    for (int i = 0; i < kCmfCount; ++i) sum += cmf_row(i) * double(s.eval(float(kCmfMin + i)));
    return sum;
}

Vec3d xyz_to_linear_srgb(const Vec3d& xyz) { return RgbColorSpace::srgb().to_rgb(xyz); }

Vec3d linear_srgb_to_xyz(const Vec3d& rgb) { return RgbColorSpace::srgb().to_xyz(rgb); }

float srgb_encode(float linear) {
    const float x = std::clamp(linear, 0.0f, 1.0f);
    if (x <= 0.0031308f) return 12.92f * x;
    // 1.055f − 0.055f rounds just below 1 in float; white must encode to exactly 1
    if (x >= 1.0f) return 1.0f;
    return 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

float srgb_decode(float encoded) {
    const float x = std::clamp(encoded, 0.0f, 1.0f);
    if (x <= 0.04045f) return x / 12.92f;
    return std::pow((x + 0.055f) / 1.055f, 2.4f);
}

const PiecewiseLinearSpectrum& cie_d65() {
    static const PiecewiseLinearSpectrum d65 = [] {
        const size_t rows = std::size(tables::k_cie_d65) / tables::k_cie_d65_columns;
        std::vector<float> l(rows), v(rows);
        for (size_t r = 0; r < rows; ++r) {
            l[r] = float(tables::k_cie_d65[r * tables::k_cie_d65_columns]);
            v[r] = float(tables::k_cie_d65[r * tables::k_cie_d65_columns + 1]);
        }
        return PiecewiseLinearSpectrum(std::move(l), std::move(v));
    }();
    return d65;
}

}  // namespace tessera
