// Spectral distributions as they appear in scenes: constant, piecewise linear (tabulated),
// densely sampled (1 nm), blackbody, and RGB-derived. Immutable after construction; all methods
// are const and thread-safe.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "spectral/sampled.h"

namespace tessera {

class Spectrum {
public:
    virtual ~Spectrum() = default;
    /// Value at wavelength `lambda` in nm (units depend on the quantity: W·m⁻²·sr⁻¹·nm⁻¹ for
    /// radiance, dimensionless for reflectance or IOR).
    virtual float eval(float lambda) const = 0;
    /// An upper bound of eval over [kLambdaMin, kLambdaMax].
    virtual float max_value() const = 0;
    /// eval at each of the path's wavelengths (virtual, so a spectrum evaluated at every hit
    /// can do it in one call; an override must give exactly eval's values).
    virtual SampledSpectrum sample(const SampledWavelengths& wl) const {
        SampledSpectrum r;
        for (int i = 0; i < kSpectrumSamples; ++i) r[i] = eval(wl.lambda[i]);
        return r;
    }
    /// True when eval is the same for every wavelength (e.g. a constant IOR: no dispersion).
    virtual bool is_constant() const { return false; }
    /// The spectrum spectrum_to_photometric measures: itself, except an RGB illuminant
    /// spectrum, whose RGB factor pbrt-v4 ignores there (only its illuminant counts).
    virtual const Spectrum& photometric_basis() const { return *this; }
};

using SpectrumPtr = std::shared_ptr<const Spectrum>;

class ConstantSpectrum final : public Spectrum {
public:
    explicit ConstantSpectrum(float c) : c_(c) {}
    float eval(float) const override { return c_; }
    float max_value() const override { return c_; }
    bool is_constant() const override { return true; }

private:
    float c_;
};

/// Linear between samples; pbrt-v4 semantics: 0 outside [λ_first, λ_last].
class PiecewiseLinearSpectrum final : public Spectrum {
public:
    /// lambdas strictly increasing (throws std::invalid_argument otherwise).
    PiecewiseLinearSpectrum(std::vector<float> lambdas, std::vector<float> values);
    float eval(float lambda) const override;
    float max_value() const override;
    const std::vector<float>& lambdas() const { return lambda_; }
    const std::vector<float>& values() const { return value_; }
    /// Same as pbrt's FromInterleaved for named spectra: the end values are repeated at 359 nm
    /// and 831 nm (pbrt's Lambda_min − 1, Lambda_max + 1) when the table does not reach them.
    static std::shared_ptr<PiecewiseLinearSpectrum> extended(std::vector<float> lambdas,
                                                             std::vector<float> values);

private:
    std::vector<float> lambda_, value_;
};

/// 1 nm table over [360, 830], read at lround(λ) as pbrt-v4's DenselySampledSpectrum (lights).
class DenselySampledSpectrum final : public Spectrum {
public:
    explicit DenselySampledSpectrum(const Spectrum& s, float scale = 1.0f);
    float eval(float lambda) const override;
    SampledSpectrum sample(const SampledWavelengths& wl) const override;  ///< eval's values
    float max_value() const override;

private:
    std::vector<float> v_;
};

/// Planck's law normalised to peak 1 (pbrt-v4's BlackbodySpectrum).
class BlackbodySpectrum final : public Spectrum {
public:
    explicit BlackbodySpectrum(float temperature_k);
    float eval(float lambda) const override;
    float max_value() const override { return 1.0f; }
    /// Unnormalised Planck radiance B(λ, T) in W·m⁻²·sr⁻¹·m⁻¹ (λ in nm).
    static double planck(double lambda_nm, double t);

private:
    float t_, norm_;
};

/// Scaled view of another spectrum.
class ScaledSpectrum final : public Spectrum {
public:
    ScaledSpectrum(SpectrumPtr s, float scale) : s_(std::move(s)), scale_(scale) {}
    float eval(float lambda) const override { return scale_ * s_->eval(lambda); }
    float max_value() const override { return scale_ * s_->max_value(); }
    bool is_constant() const override { return s_->is_constant(); }

private:
    SpectrumPtr s_;
    float scale_;
};

/// Σ_{λ=360..830, 1 nm} ȳ(λ)·s(λ): pbrt-v4's SpectrumToPhotometric (no 683, no normalisation).
double spectrum_to_photometric(const Spectrum& s);

/// Named spectra of pbrt-v4 ("stdillum-D65", "glass-BK7", "metal-Cu-eta", ...); nullptr if unknown.
/// Illuminants are normalised to luminance Y = CIE_Y_integral as pbrt does.
SpectrumPtr named_spectrum(const std::string& name);
/// All names named_spectrum knows (for error messages).
std::vector<std::string> named_spectrum_names();

}  // namespace tessera
