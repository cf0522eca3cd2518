// Which channels the film accumulates and how a FilmSample turns into per-channel values.
// Spectral films: B bands of spectral radiance + CIE XYZ + the filter weight. AOV films: 3
// values + the weight. Presets named after ART's (v = visible, e = extended).
#pragma once

#include <string>
#include <vector>

#include "film/film_sample.h"

namespace tessera {

struct FilmLayout {
    enum class Mode { kSpectral, kAov };
    Mode mode = Mode::kSpectral;
    float lambda_min = 380, lambda_max = 700;  ///< band edges span [lambda_min, lambda_max]
    int bands = 8;
    std::string preset = "s8v";

    /// s8v: 380–700 / 40 nm; s11e: 340–780 / 40 nm; s18v: 380–740 / 20 nm; s46e: 360–820 / 10 nm.
    /// Throws std::invalid_argument naming the preset when unknown.
    static FilmLayout from_preset(const std::string& name);
    static FilmLayout custom(int bands, float lambda_min, float lambda_max);
    static FilmLayout aov();

    float band_width() const { return (lambda_max - lambda_min) / bands; }
    float band_center(int b) const { return lambda_min + (b + 0.5f) * band_width(); }
    /// Number of value channels before the weight channel.
    int value_channels() const { return mode == Mode::kSpectral ? bands + 3 : 3; }
    /// All channels: values followed by the weight (last).
    int channels() const { return value_channels() + 1; }
    int weight_channel() const { return value_channels(); }
    /// Index of X (Y, Z follow) in spectral mode.
    int xyz_channel() const { return bands; }

    /// Per-channel values of one sample (weight channel excluded), written to
    /// out[0..value_channels). Spectral: band b gets Σ_i [λ_i in b] L_i / (pdf_i · 4 · Δλ_b) (an
    /// estimate of the band's mean spectral radiance); X,Y,Z get Σ_i x̄ȳz̄(λ_i)·L_i / (pdf_i · 4) as
    /// pbrt-v4's film. Wavelengths with pdf 0 (terminated secondaries) contribute nothing.
    void sample_values(const FilmSample& s, double* out) const;
};

}  // namespace tessera
