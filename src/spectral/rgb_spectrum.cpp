// RGB → spectrum: a Levenberg–Marquardt fit of the Jakob–Hanika sigmoid polynomial to a linear
// sRGB colour under D65 (our own solver; no precomputed table), cached per colour.
//
// Method. With t = (λ − 360)/470 ∈ [0, 1], the fit finds (a, b, c) such that
//   Σ_{λ=360..830} w(λ) · s(a t² + b t + c) = rgb,   w(λ) = M · x̄ȳz̄(λ) · D65(λ) / Σ ȳ·D65,
// M the XYZ → linear sRGB matrix, so the constant 1 maps to (1, 1, 1). Three equations, three
// unknowns: LM is damped Newton here. It starts from the exact grey solution of the mean level
// and, when the direct solve does not converge, follows the straight path grey → target in small
// steps (continuation, as rgb2spec_opt walks its table outwards). The result is converted to
// coefficients of λ in nm (pbrt-v4's convention). Grey r = g = b uses the closed form
// c = (r − ½)/√(r(1 − r)); 0 and 1 give ∓∞, which s maps to 0 and 1 exactly.
#include "spectral/rgb_spectrum.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>

#include "spectral/color.h"
#include "tessera_tables.inc"

namespace tessera {

namespace {

constexpr int kFitMin = 360;
constexpr int kFitCount = 471;
constexpr double kFitWidth = 470.0;

// s(x) = ½ + x / (2√(1+x²)), written so that huge |x| (and ±∞) saturate to 1 / 0 instead of
// overflowing x² into ∞/∞.
double sigmoid(double x) {
    if (std::abs(x) <= 1.0) return 0.5 + x / (2.0 * std::sqrt(1.0 + x * x));
    return 0.5 + std::copysign(0.5 / std::sqrt(1.0 + 1.0 / (x * x)), x);
}

// ds/dx = 1 / (2 (1 + x²)^{3/2}), likewise overflow-safe.
double sigmoid_derivative(double x) {
    const double ax = std::abs(x);
    if (ax <= 1.0) return 0.5 / std::pow(1.0 + x * x, 1.5);
    return 0.5 / (ax * ax * ax * std::pow(1.0 + 1.0 / (x * x), 1.5));
}

struct FitBasis {
    std::array<Vec3d, kFitCount> w;
    std::array<double, kFitCount> t;
};

const FitBasis& fit_basis() {
    static const FitBasis basis = [] {
        FitBasis b;
        const auto& d65 = cie_d65();
        double y_sum = 0.0;
        for (int i = 0; i < kFitCount; ++i) {
            const double* row = &tables::k_cie_xyz_1931[i * tables::k_cie_xyz_1931_columns];
            const double e = d65.eval(float(kFitMin + i));
            b.w[size_t(i)] = xyz_to_linear_srgb(Vec3d(row[1], row[2], row[3]) * e);
            b.t[size_t(i)] = i / kFitWidth;
            y_sum += row[2] * e;
        }
        for (auto& w : b.w) w = w / y_sum;
        return b;
    }();
    return basis;
}

using Coeffs = std::array<double, 3>;  // (a, b, c) of the normalised variable t

struct Residual {
    Vec3d r;         // rgb(c) − target
    double j[3][3];  // ∂rgb_k / ∂c_m
    double cost() const { return dot(r, r); }
    double max_abs() const { return max_component(abs(r)); }
};

Residual residual(const Coeffs& c, const Vec3d& target, bool with_jacobian) {
    const FitBasis& b = fit_basis();
    Residual res{};
    Vec3d rgb;
    Vec3d jc[3];
    for (int i = 0; i < kFitCount; ++i) {
        const double t = b.t[size_t(i)];
        const double x = (c[0] * t + c[1]) * t + c[2];
        const Vec3d& w = b.w[size_t(i)];
        rgb += w * sigmoid(x);
        if (with_jacobian) {
            const Vec3d dw = w * sigmoid_derivative(x);
            jc[0] += dw * (t * t);
            jc[1] += dw * t;
            jc[2] += dw;
        }
    }
    res.r = rgb - target;
    for (int k = 0; k < 3; ++k)
        for (int m = 0; m < 3; ++m) res.j[k][m] = jc[m][k];
    return res;
}

// Solves the 3×3 system a·x = y by Gaussian elimination with partial pivoting; false if singular.
bool solve3(double a[3][3], double y[3], double x[3]) {
    for (int col = 0; col < 3; ++col) {
        int piv = col;
        for (int r = col + 1; r < 3; ++r)
            if (std::abs(a[r][col]) > std::abs(a[piv][col])) piv = r;
        if (!(std::abs(a[piv][col]) > 0)) return false;
        if (piv != col) {
            for (int k = 0; k < 3; ++k) std::swap(a[col][k], a[piv][k]);
            std::swap(y[col], y[piv]);
        }
        for (int r = col + 1; r < 3; ++r) {
            const double f = a[r][col] / a[col][col];
            for (int k = col; k < 3; ++k) a[r][k] -= f * a[col][k];
            y[r] -= f * y[col];
        }
    }
    for (int r = 2; r >= 0; --r) {
        double s = y[r];
        for (int k = r + 1; k < 3; ++k) s -= a[r][k] * x[k];
        x[r] = s / a[r][r];
    }
    return std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]);
}

// Levenberg–Marquardt (Marquardt's diagonal scaling) on ‖rgb(c) − target‖²; updates c in place
// and returns the final max-abs residual. Stops at `tol` or when no step reduces the cost.
double levenberg_marquardt(Coeffs& c, const Vec3d& target, int max_iter, double tol) {
    Residual cur = residual(c, target, true);
    double mu = 1e-8;
    for (int it = 0; it < max_iter && cur.max_abs() > tol; ++it) {
        double jtj[3][3], jtr[3];
        for (int m = 0; m < 3; ++m) {
            jtr[m] = 0;
            for (int k = 0; k < 3; ++k) jtr[m] += cur.j[k][m] * cur.r[k];
            for (int n = 0; n < 3; ++n) {
                jtj[m][n] = 0;
                for (int k = 0; k < 3; ++k) jtj[m][n] += cur.j[k][m] * cur.j[k][n];
            }
        }
        bool accepted = false;
        while (mu < 1e16) {
            double a[3][3], y[3], d[3];
            for (int m = 0; m < 3; ++m) {
                for (int n = 0; n < 3; ++n) a[m][n] = jtj[m][n];
                a[m][m] += mu * jtj[m][m] + 1e-300;
                y[m] = -jtr[m];
            }
            if (solve3(a, y, d)) {
                const Coeffs trial = {c[0] + d[0], c[1] + d[1], c[2] + d[2]};
                const Residual next = residual(trial, target, false);
                if (next.cost() < cur.cost()) {
                    c = trial;
                    cur = residual(c, target, true);
                    mu = std::max(mu * 0.1, 1e-12);
                    accepted = true;
                    break;
                }
            }
            mu *= 10.0;
        }
        if (!accepted) break;  // no descent left: the best fit the model allows
    }
    return cur.max_abs();
}

Coeffs grey_coefficients(double v) {
    // s(c) = v ⇔ c = (v − ½)/√(v(1 − v)); at v = 0 or 1 this is ∓∞ (IEEE division), which
    // sigmoid() maps to exactly 0 or 1.
    return {0.0, 0.0, (v - 0.5) / std::sqrt(v * (1.0 - v))};
}

// Converts p(t) = a t² + b t + c, t = (λ − 360)/470, to coefficients of λ in nm.
std::array<double, 3> to_wavelength_coefficients(const Coeffs& n) {
    const double w = kFitWidth, l0 = kFitMin;
    const double c0 = n[0] / (w * w);
    const double c1 = n[1] / w - 2.0 * l0 * c0;
    const double c2 = n[2] + (c0 * l0 - n[1] / w) * l0;
    return {c0, c1, c2};
}

constexpr double kConvergedTol = 1e-12;  // well below the 1e-6 contract; Newton is cheap

Coeffs fit_normalised(const Vec3d& target) {
    const double mean = (target.x + target.y + target.z) / 3.0;
    const Coeffs start = grey_coefficients(std::clamp(mean, 0.02, 0.98));

    Coeffs direct = start;
    const double direct_err = levenberg_marquardt(direct, target, 60, kConvergedTol);
    if (direct_err <= kConvergedTol) return direct;

    // Continuation from the grey start: each intermediate solve starts next to its solution.
    const Vec3d grey(sigmoid(start[2]), sigmoid(start[2]), sigmoid(start[2]));
    constexpr int kSteps = 32;
    Coeffs c = start;
    for (int k = 1; k < kSteps; ++k) {
        const double alpha = double(k) / kSteps;
        levenberg_marquardt(c, grey + (target - grey) * alpha, 40, 1e-10);
    }
    const double err = levenberg_marquardt(c, target, 400, kConvergedTol);
    return err <= direct_err ? c : direct;
}

using CacheKey = std::array<std::uint64_t, 3>;

std::mutex& cache_mutex() {
    static std::mutex m;
    return m;
}

std::map<CacheKey, std::array<double, 3>>& cache() {
    static std::map<CacheKey, std::array<double, 3>> c;
    return c;
}

void check_components(const Vec3d& rgb, double max, const char* what) {
    for (int i = 0; i < 3; ++i)
        if (!(std::isfinite(rgb[i]) && rgb[i] >= 0.0 && rgb[i] <= max))
            throw std::invalid_argument(std::string(what) + ": rgb component " +
                                        std::to_string(rgb[i]) + " outside [0, " +
                                        (max == 1.0 ? "1" : "inf") + "]");
}

// The colour space's illuminant as pbrt-v4 stores it: normalised D65, densely sampled at 1 nm.
const SpectrumPtr& srgb_illuminant() {
    static const SpectrumPtr d65n =
        std::make_shared<DenselySampledSpectrum>(*named_spectrum("stdillum-D65"));
    return d65n;
}

// Shared by unbounded and illuminant: scale 2m and the fit of rgb/(2m) (max component ½).
std::pair<std::array<double, 3>, float> scaled_fit(const Vec3d& rgb) {
    const double m = max_component(rgb);
    const double scale = 2.0 * m;
    const Vec3d rsp = scale > 0 ? rgb / scale : Vec3d(0, 0, 0);
    return {fit_rgb_sigmoid(rsp), float(scale)};
}

}  // namespace

float SigmoidPolynomialSpectrum::eval(float lambda) const {
    const double l = lambda;
    const double s = sigmoid((c_[0] * l + c_[1]) * l + c_[2]);
    const double e = illum_ ? double(illum_->eval(lambda)) : 1.0;
    return float(double(scale_) * s * e);
}

float SigmoidPolynomialSpectrum::max_value() const {
    // s is monotonic, so the maximum of the quadratic over the range gives the bound.
    auto poly = [&](double l) { return (c_[0] * l + c_[1]) * l + c_[2]; };
    double x = std::max(poly(kLambdaMin), poly(kLambdaMax));
    if (c_[0] != 0) {
        const double vertex = -c_[1] / (2.0 * c_[0]);
        if (vertex >= kLambdaMin && vertex <= kLambdaMax) x = std::max(x, poly(vertex));
    }
    const double illum_max = illum_ ? double(illum_->max_value()) : 1.0;
    return float(double(scale_) * sigmoid(x) * illum_max);
}

std::array<double, 3> fit_rgb_sigmoid(const Vec3d& rgb) {
    check_components(rgb, 1.0, "fit_rgb_sigmoid");
    if (rgb.x == rgb.y && rgb.y == rgb.z) return grey_coefficients(rgb.x);

    const CacheKey key = {std::bit_cast<std::uint64_t>(rgb.x), std::bit_cast<std::uint64_t>(rgb.y),
                          std::bit_cast<std::uint64_t>(rgb.z)};
    {
        std::lock_guard lock(cache_mutex());
        const auto it = cache().find(key);
        if (it != cache().end()) return it->second;
    }
    // Fit outside the lock: two threads may fit the same colour, both get the same result.
    const auto c = to_wavelength_coefficients(fit_normalised(rgb));
    {
        std::lock_guard lock(cache_mutex());
        // Bound memory if a caller feeds a stream of distinct colours (e.g. texels).
        if (cache().size() >= (std::size_t(1) << 20)) cache().clear();
        cache().emplace(key, c);
    }
    return c;
}

SpectrumPtr rgb_albedo_spectrum(const Vec3d& rgb) {
    check_components(rgb, 1.0, "rgb albedo spectrum");
    return std::make_shared<SigmoidPolynomialSpectrum>(fit_rgb_sigmoid(rgb));
}

SpectrumPtr rgb_unbounded_spectrum(const Vec3d& rgb) {
    check_components(rgb, kInfinity, "rgb unbounded spectrum");
    const auto [c, scale] = scaled_fit(rgb);
    return std::make_shared<SigmoidPolynomialSpectrum>(c, scale);
}

SpectrumPtr rgb_illuminant_spectrum(const Vec3d& rgb) {
    check_components(rgb, kInfinity, "rgb illuminant spectrum");
    const auto [c, scale] = scaled_fit(rgb);
    return std::make_shared<SigmoidPolynomialSpectrum>(c, scale, srgb_illuminant());
}

}  // namespace tessera
