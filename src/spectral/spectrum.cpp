// Scene spectra: tabulated, densely sampled and blackbody distributions, the photometric sum
// lights normalise by, and pbrt-v4's named spectra (CIE illuminants, glasses, metals).
#include "spectral/spectrum.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "spectral/color.h"
#include "tessera_tables.inc"

namespace tessera {

PiecewiseLinearSpectrum::PiecewiseLinearSpectrum(std::vector<float> lambdas,
                                                 std::vector<float> values)
    : lambda_(std::move(lambdas)), value_(std::move(values)) {
    if (lambda_.empty()) throw std::invalid_argument("piecewise linear spectrum: no samples");
    if (lambda_.size() != value_.size())
        throw std::invalid_argument("piecewise linear spectrum: " + std::to_string(lambda_.size()) +
                                    " wavelengths but " + std::to_string(value_.size()) +
                                    " values");
    for (size_t i = 0; i < lambda_.size(); ++i) {
        if (!std::isfinite(lambda_[i]) || !std::isfinite(value_[i]))
            throw std::invalid_argument("piecewise linear spectrum: non-finite sample " +
                                        std::to_string(i));
        if (i > 0 && !(lambda_[i] > lambda_[i - 1]))
            throw std::invalid_argument(
                "piecewise linear spectrum: wavelengths not strictly increasing at " +
                std::to_string(lambda_[i]) + " nm");
    }
}

float PiecewiseLinearSpectrum::eval(float lambda) const {
    // pbrt-v4: no extension for inline/file spectra, zero outside the sampled range (also NaN)
    if (!(lambda >= lambda_.front() && lambda <= lambda_.back())) return 0.0f;
    const auto it = std::upper_bound(lambda_.begin(), lambda_.end(), lambda);
    if (it == lambda_.end()) return value_.back();  // lambda == last sample
    const size_t i = size_t(it - lambda_.begin()) - 1;
    const float t = (lambda - lambda_[i]) / (lambda_[i + 1] - lambda_[i]);
    return lerp(t, value_[i], value_[i + 1]);
}

float PiecewiseLinearSpectrum::max_value() const {
    return *std::max_element(value_.begin(), value_.end());
}

std::shared_ptr<PiecewiseLinearSpectrum> PiecewiseLinearSpectrum::extended(
    std::vector<float> lambdas, std::vector<float> values) {
    // Validate first so the extension below can rely on non-empty, equal-length vectors.
    PiecewiseLinearSpectrum checked(std::move(lambdas), std::move(values));
    std::vector<float> l = std::move(checked.lambda_), v = std::move(checked.value_);
    if (l.front() > kLambdaMin) {
        l.insert(l.begin(), kLambdaMin - 1.0f);
        v.insert(v.begin(), v.front());
    }
    if (l.back() < kLambdaMax) {
        l.push_back(kLambdaMax + 1.0f);
        v.push_back(v.back());
    }
    return std::make_shared<PiecewiseLinearSpectrum>(std::move(l), std::move(v));
}

namespace {
constexpr int kDenseMin = 360;
constexpr int kDenseMax = 830;
constexpr int kDenseCount = kDenseMax - kDenseMin + 1;
}  // namespace

DenselySampledSpectrum::DenselySampledSpectrum(const Spectrum& s, float scale) : v_(kDenseCount) {
    for (int i = 0; i < kDenseCount; ++i) v_[size_t(i)] = scale * s.eval(float(kDenseMin + i));
}

float DenselySampledSpectrum::eval(float lambda) const {
    if (!(lambda >= kDenseMin - 0.5f && lambda < kDenseMax + 0.5f)) return 0.0f;
    const long i = lround_nonnegative(lambda) - kDenseMin;
    if (i < 0 || i >= kDenseCount) return 0.0f;
    return v_[size_t(i)];
}

SampledSpectrum DenselySampledSpectrum::sample(const SampledWavelengths& wl) const {
    SampledSpectrum r;  // eval per wavelength without a virtual call each (emitters: every hit)
    for (int i = 0; i < kSpectrumSamples; ++i) r[i] = DenselySampledSpectrum::eval(wl.lambda[i]);
    return r;
}

float DenselySampledSpectrum::max_value() const { return *std::max_element(v_.begin(), v_.end()); }

double BlackbodySpectrum::planck(double lambda_nm, double t) {
    if (!(t > 0)) return 0.0;
    // pbrt-v4's constants (CODATA 2010), so normalised values match it to float precision
    constexpr double c = 299792458.0;
    constexpr double h = 6.62606957e-34;
    constexpr double kb = 1.3806488e-23;
    const double l = lambda_nm * 1e-9;
    const double l5 = (l * l) * (l * l) * l;
    return (2.0 * h * c * c) / (l5 * std::expm1((h * c) / (l * kb * t)));
}

BlackbodySpectrum::BlackbodySpectrum(float temperature_k) : t_(temperature_k), norm_(0.0f) {
    if (!(temperature_k > 0) || !std::isfinite(temperature_k))
        throw std::invalid_argument("blackbody: temperature must be positive, got " +
                                    std::to_string(temperature_k));
    // Wien's displacement law gives the peak, so the normalised spectrum has maximum 1.
    const double lambda_max_nm = 2.8977721e-3 / double(t_) * 1e9;
    norm_ = float(1.0 / planck(lambda_max_nm, t_));
}

float BlackbodySpectrum::eval(float lambda) const { return float(planck(lambda, t_) * norm_); }

double spectrum_to_photometric(const Spectrum& s) {
    const Spectrum& base = s.photometric_basis();
    double sum = 0.0;
    for (int i = 0; i < kDenseCount; ++i) {
        const double ybar = tables::k_cie_xyz_1931[i * tables::k_cie_xyz_1931_columns + 2];
        sum += ybar * double(base.eval(float(kDenseMin + i)));
    }
    return sum;
}

namespace {

// Splits column `col` of an interleaved generated table into (λ, value) vectors.
template <size_t N>
void table_column(const double (&table)[N], int columns, int col, std::vector<float>& lambdas,
                  std::vector<float>& values) {
    const size_t rows = N / size_t(columns);
    lambdas.resize(rows);
    values.resize(rows);
    for (size_t r = 0; r < rows; ++r) {
        lambdas[r] = float(table[r * size_t(columns)]);
        values[r] = float(table[r * size_t(columns) + size_t(col)]);
    }
}

template <size_t N>
SpectrumPtr from_table(const double (&table)[N], int columns, int col) {
    std::vector<float> l, v;
    table_column(table, columns, col, l, v);
    return PiecewiseLinearSpectrum::extended(std::move(l), std::move(v));
}

// pbrt-v4 normalises named illuminants to luminance Y = 1, i.e. Σȳ·S = CIE_Y_integral.
template <size_t N>
SpectrumPtr illuminant_from_table(const double (&table)[N], int columns) {
    std::vector<float> l, v;
    table_column(table, columns, 1, l, v);
    const auto raw = PiecewiseLinearSpectrum::extended(l, v);
    const double scale = kCieYIntegral / spectrum_to_photometric(*raw);
    for (float& x : v) x = float(x * scale);
    return PiecewiseLinearSpectrum::extended(std::move(l), std::move(v));
}

// Malitson (1965) Sellmeier fit of fused silica, λ in µm; tabulated at 1 nm, which is far
// finer than its curvature (linear interpolation error < 1e-8).
SpectrumPtr fused_silica() {
    constexpr double b[3] = {0.6961663, 0.4079426, 0.8974794};
    constexpr double c[3] = {0.0684043 * 0.0684043, 0.1162414 * 0.1162414, 9.896161 * 9.896161};
    std::vector<float> l, v;
    for (int nm = 300; nm <= 900; ++nm) {
        const double um = nm * 1e-3, um2 = um * um;
        double n2 = 1.0;
        for (int i = 0; i < 3; ++i) n2 += b[i] * um2 / (um2 - c[i]);
        l.push_back(float(nm));
        v.push_back(float(std::sqrt(n2)));
    }
    return PiecewiseLinearSpectrum::extended(std::move(l), std::move(v));
}

const std::map<std::string, SpectrumPtr>& named_spectra() {
    // Built once on first use; C++ guarantees thread-safe initialisation of this static.
    static const std::map<std::string, SpectrumPtr> spectra = [] {
        using namespace tables;
        std::map<std::string, SpectrumPtr> m;
        m["stdillum-D65"] = illuminant_from_table(k_cie_d65, k_cie_d65_columns);
        m["stdillum-A"] = illuminant_from_table(k_cie_a, k_cie_a_columns);
        m["stdillum-D50"] = illuminant_from_table(k_cie_d50, k_cie_d50_columns);
        m["illum-acesD60"] = illuminant_from_table(k_illum_aces_d60, k_illum_aces_d60_columns);
        m["glass-BK7"] = from_table(k_glass_bk7, k_glass_bk7_columns, 1);
        m["glass-fused-silica"] = fused_silica();
        m["metal-Ag-eta"] = from_table(k_metal_ag, k_metal_ag_columns, 1);
        m["metal-Ag-k"] = from_table(k_metal_ag, k_metal_ag_columns, 2);
        m["metal-Al-eta"] = from_table(k_metal_al, k_metal_al_columns, 1);
        m["metal-Al-k"] = from_table(k_metal_al, k_metal_al_columns, 2);
        m["metal-Au-eta"] = from_table(k_metal_au, k_metal_au_columns, 1);
        m["metal-Au-k"] = from_table(k_metal_au, k_metal_au_columns, 2);
        m["metal-Cu-eta"] = from_table(k_metal_cu, k_metal_cu_columns, 1);
        m["metal-Cu-k"] = from_table(k_metal_cu, k_metal_cu_columns, 2);
        return m;
    }();
    return spectra;
}

}  // namespace

SpectrumPtr named_spectrum(const std::string& name) {
    const auto& m = named_spectra();
    const auto it = m.find(name);
    return it == m.end() ? nullptr : it->second;
}

std::vector<std::string> named_spectrum_names() {
    std::vector<std::string> names;
    for (const auto& [name, s] : named_spectra()) names.push_back(name);
    return names;
}

}  // namespace tessera
