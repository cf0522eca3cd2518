// Wavelength sampling for camera paths: pbrt-v4's visible-range importance density and a
// uniform alternative, both with the hero-wavelength rotation of the remaining samples.
#include "spectral/sampled.h"

#include "core/math.h"

namespace tessera {

namespace {

// Constants of pbrt-v4's SampleVisible (PBRT_SEMANTICS (d)): the density
// 0.0039398042 / cosh²(0.0072 (λ − 538)) is normalised on [360, 830] and its inverse CDF is
// 538 − 138.888889 · atanh(0.85691062 − 1.82750197 u).
constexpr float kVisibleCenter = 538.0f;
constexpr float kVisibleA = 0.0072f;
constexpr float kVisibleNorm = 0.0039398042f;
constexpr float kVisibleInvA = 138.888889f;
constexpr float kVisibleB = 0.85691062f;
constexpr float kVisibleC = 1.82750197f;

float sample_visible_wavelength(float u) {
    const float lambda = kVisibleCenter - kVisibleInvA * std::atanh(kVisibleB - kVisibleC * u);
    // float rounding at u ≈ 0 or 1 can land a hair outside the range the pdf is defined on
    return std::clamp(lambda, kLambdaMin, kLambdaMax);
}

}  // namespace

float visible_wavelength_pdf(float lambda) {
    if (!(lambda >= kLambdaMin && lambda <= kLambdaMax)) return 0.0f;
    const float c = std::cosh(kVisibleA * (lambda - kVisibleCenter));
    return kVisibleNorm / (c * c);
}

SampledWavelengths SampledWavelengths::sample_visible(float u) {
    SampledWavelengths wl;
    for (int i = 0; i < kSpectrumSamples; ++i) {
        // pbrt's stratification: offset u by i/N and wrap into [0, 1)
        float up = u + float(i) / kSpectrumSamples;
        if (up > 1.0f) up -= 1.0f;
        wl.lambda[i] = sample_visible_wavelength(up);
        wl.pdf[i] = visible_wavelength_pdf(wl.lambda[i]);
    }
    return wl;
}

SampledWavelengths SampledWavelengths::sample_uniform(float u, float lmin, float lmax) {
    SampledWavelengths wl;
    const float width = lmax - lmin;
    wl.lambda[0] = lerp(u, lmin, lmax);
    const float delta = width / kSpectrumSamples;
    for (int i = 1; i < kSpectrumSamples; ++i) {
        float l = wl.lambda[i - 1] + delta;
        if (l > lmax) l = lmin + (l - lmax);
        wl.lambda[i] = l;
    }
    for (int i = 0; i < kSpectrumSamples; ++i) wl.pdf[i] = 1.0f / width;
    return wl;
}

}  // namespace tessera
