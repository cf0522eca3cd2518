// pbrt-v4's RGB → sigmoid-polynomial lookup: the 3×64×64×64 coefficient table of one colour
// space (generated at build time by tools/make_rgb_spectrum_table.cpp and embedded in the
// binary) and its trilinear interpolation, in float with the fused multiply-adds of pbrt-v4's
// default build, so coefficients and spectra equal pbrt-v4's bit for bit on the test grid.
#pragma once

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "core/math.h"

namespace tessera {

namespace detail {
// a·b + c rounded once to float, without an FMA instruction: a·b is exact in double, and the
// double sum rounded to odd, then to float, is the correctly rounded result (Boldo & Melquiond,
// "Emulation of FMA and correctly rounded sums", 2008); the error term is Knuth's TwoSum. Equal
// to std::fma(a, b, c) for all finite inputs and results, and cheap enough per lookup.
inline float fma_float(float a, float b, float c) {
    const double p = double(a) * double(b), dc = double(c);
    double s = p + dc;
    const double v = s - p;
    const double err = (p - (s - v)) + (dc - v);
    if (err != 0 && std::isfinite(s)) {
        auto bits = std::bit_cast<std::uint64_t>(s);
        if ((bits & 1) == 0) {  // even: one ulp towards the exact sum makes it odd
            bits = (err > 0) == (s > 0) ? bits + 1 : bits - 1;
            s = std::bit_cast<double>(bits);
        }
    }
    return float(s);
}

inline float sigmoid(float x) {
    if (std::isinf(x)) return x > 0 ? 1.0f : 0.0f;
    return 0.5f + x / (2 * std::sqrt(fma_float(x, x, 1.0f)));
}
}  // namespace detail

/// ρ(λ) = s(c0 λ² + c1 λ + c2), λ in nm, s(x) = ½ + x / (2√(1+x²)) (pbrt-v4's
/// RGBSigmoidPolynomial). Plain value; ±∞ in c2 (black and white greys) gives exactly 0 / 1.
struct SigmoidPolynomial {
    float c0 = 0, c1 = 0, c2 = 0;
    /// ρ(λ) ∈ [0, 1] in float as pbrt-v4: x = fma(λ, fma(λ, c0, c1), c2), √(fma(x, x, 1)).
    /// Thread-safe, no allocation.
    float operator()(float lambda) const {  // inline: evaluated per wavelength at every hit
        return detail::sigmoid(detail::fma_float(lambda, detail::fma_float(lambda, c0, c1), c2));
    }
    /// max ρ over [360, 830] nm: the larger end value, or the vertex when it lies inside.
    float max_value() const;
};

/// One colour space's table. Immutable static data; thread-safe.
class RgbToSpectrumTable {
  public:
    static constexpr int kRes = 64;

    /// The table of a colour space by pbrt-v4 name ("srgb", "dci-p3", "rec2020", "aces2065-1",
    /// exact lower case); nullptr if there is none. The first call validates the embedded data.
    static const RgbToSpectrumTable* named(const char* name);

    /// Coefficients for rgb with components in [0, 1] (not checked: callers validate). r = g = b
    /// uses the exact closed form c2 = (r − ½)/√(r(1 − r)); otherwise the largest component z
    /// selects the table slice and brightness node (pbrt's z nodes), the other two divided by
    /// z (× 63) the cell, and the coefficients are interpolated trilinearly, each lerp
    /// (1 − t)·a + t·b with its first product fused. Roughly 50–100 ns; thread-safe.
    SigmoidPolynomial operator()(const Vec3f& rgb) const;

    /// Brightness nodes: float(smoothstep(smoothstep(k / 63))), k = 0..63.
    const float* z_nodes() const { return nodes_; }
    /// Raw coefficients [maxc][k][j][i][3] (λ in nm).
    const float* coefficients() const { return coeffs_; }

  private:
    RgbToSpectrumTable(const float* nodes, const float* coeffs) : nodes_(nodes), coeffs_(coeffs) {}
    const float* nodes_;
    const float* coeffs_;
};

}  // namespace tessera
