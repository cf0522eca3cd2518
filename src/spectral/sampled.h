// Hero-wavelength sampling (Wilkie et al. 2014): the four wavelengths a camera path carries and
// the spectral values at them. kSpectrumSamples wavelengths, one sampled, the rest rotated.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

namespace tessera {

inline constexpr int kSpectrumSamples = 4;
inline constexpr float kLambdaMin = 360.0f;  ///< nm, range of sampled wavelengths (pbrt-v4's)
inline constexpr float kLambdaMax = 830.0f;

/// Values of a spectral quantity at the path's wavelengths.
struct SampledSpectrum {
    std::array<float, kSpectrumSamples> v{};
    SampledSpectrum() = default;
    explicit SampledSpectrum(float c) { v.fill(c); }
    float operator[](int i) const { return v[i]; }
    float& operator[](int i) { return v[i]; }
#define TESSERA_SS_OP(op)                                                             \
    SampledSpectrum operator op(const SampledSpectrum& o) const {                     \
        SampledSpectrum r;                                                            \
        for (int i = 0; i < kSpectrumSamples; ++i) r.v[i] = v[i] op o.v[i];           \
        return r;                                                                     \
    }                                                                                 \
    SampledSpectrum& operator op##=(const SampledSpectrum& o) {                       \
        for (int i = 0; i < kSpectrumSamples; ++i) v[i] op## = o.v[i];                \
        return *this;                                                                 \
    }
    TESSERA_SS_OP(+)
    TESSERA_SS_OP(-)
    TESSERA_SS_OP(*)
#undef TESSERA_SS_OP
    SampledSpectrum operator*(float s) const {
        SampledSpectrum r;
        for (int i = 0; i < kSpectrumSamples; ++i) r.v[i] = v[i] * s;
        return r;
    }
    SampledSpectrum& operator*=(float s) {
        for (auto& x : v) x *= s;
        return *this;
    }
    /// Component-wise division; 0 where the divisor is 0.
    SampledSpectrum safe_div(const SampledSpectrum& o) const {
        SampledSpectrum r;
        for (int i = 0; i < kSpectrumSamples; ++i) r.v[i] = o.v[i] != 0 ? v[i] / o.v[i] : 0.0f;
        return r;
    }
    float max_value() const { return *std::max_element(v.begin(), v.end()); }
    float average() const {
        float s = 0;
        for (float x : v) s += x;
        return s / kSpectrumSamples;
    }
    bool is_black() const {
        for (float x : v)
            if (x != 0) return false;
        return true;
    }
    bool has_non_finite() const {
        for (float x : v)
            if (!std::isfinite(x)) return true;
        return false;
    }
};
inline SampledSpectrum operator*(float s, const SampledSpectrum& a) { return a * s; }

/// The wavelengths of one camera path and their sampling densities (per nm).
struct SampledWavelengths {
    std::array<float, kSpectrumSamples> lambda{};
    std::array<float, kSpectrumSamples> pdf{};

    /// pbrt-v4's SampleVisible: λ0 from u with density ∝ 1/cosh²(0.0072(λ−538)) on [360, 830],
    /// the others from u + i/4 (mod 1), so all four share one stratified density.
    static SampledWavelengths sample_visible(float u);
    /// Uniform over [lmin, lmax] with rotation (used by tests and the furnace checks).
    static SampledWavelengths sample_uniform(float u, float lmin = kLambdaMin, float lmax = kLambdaMax);

    /// Dispersion: only the hero wavelength continues; its pdf becomes pdf/4 (as pbrt-v4).
    void terminate_secondary() {
        if (secondary_terminated()) return;
        for (int i = 1; i < kSpectrumSamples; ++i) pdf[i] = 0;
        pdf[0] /= kSpectrumSamples;
    }
    bool secondary_terminated() const {
        for (int i = 1; i < kSpectrumSamples; ++i)
            if (pdf[i] != 0) return false;
        return true;
    }
};

float visible_wavelength_pdf(float lambda);

}  // namespace tessera
