// RGB → spectrum: pbrt-v4's three RGB spectrum kinds over the colour space's coefficient table.
//
// Arithmetic follows pbrt-v4 in float: the rgb triple is rounded to float (pbrt parses scene
// numbers as float); the unbounded/illuminant kinds use m = max component, scale = 2m and the
// table entry of rgb/scale (max component ½; all zero when m = 0); the spectrum's value is
// scale · ρ(λ) (· illuminant(λ), the colour space's 1 nm DenselySampledSpectrum).
#include "spectral/rgb_spectrum.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tessera {

namespace {

Vec3f checked_float_rgb(const Vec3d& rgb, bool bounded, const char* what) {
    for (int i = 0; i < 3; ++i)
        if (!(std::isfinite(rgb[i]) && rgb[i] >= 0.0 && (!bounded || rgb[i] <= 1.0)))
            throw std::invalid_argument(std::string(what) + ": rgb component " +
                                        std::to_string(rgb[i]) + " outside [0, " +
                                        (bounded ? "1" : "inf") + ")");
    return Vec3f(float(rgb.x), float(rgb.y), float(rgb.z));
}

struct Scaled {
    SigmoidPolynomial p;
    float scale;
};

// pbrt-v4's RGBUnboundedSpectrum / RGBIlluminantSpectrum constructor.
Scaled scaled_lookup(const RgbColorSpace& cs, const Vec3f& rgb) {
    const float m = std::max({rgb.x, rgb.y, rgb.z});
    const float scale = 2 * m;
    const Vec3f r =
        scale != 0 ? Vec3f(rgb.x / scale, rgb.y / scale, rgb.z / scale) : Vec3f(0.0f, 0.0f, 0.0f);
    return {cs.table()(r), scale};
}

}  // namespace

float SigmoidPolynomialSpectrum::eval(float lambda) const {
    const float v = scale_ * p_(lambda);
    return illum_ ? v * illum_->eval(lambda) : v;
}

namespace {

#if defined(__x86_64__) && defined(__GNUC__)
// The same ρ(λ) with the CPU's FMA instruction where it has one (every CPU with AVX2, which is
// what Embree's kernels are capped at): an FMA instruction and detail::fma_float both round
// a·b + c once, correctly, so the values are the same bits; this is only faster (the sigmoid
// spectra are evaluated at every hit, twice per bounce for a diffuse surface).
__attribute__((target("fma"))) void sigmoid_sample_fma(const SigmoidPolynomial& p, float scale,
                                                       const SampledWavelengths& wl,
                                                       SampledSpectrum& r) {
    for (int i = 0; i < kSpectrumSamples; ++i) {
        const float l = wl.lambda[i];
        const float x = std::fma(l, std::fma(l, p.c0, p.c1), p.c2);
        const float s = std::isinf(x) ? (x > 0 ? 1.0f : 0.0f)
                                      : 0.5f + x / (2 * std::sqrt(std::fma(x, x, 1.0f)));
        r[i] = scale * s;
    }
}
// __builtin_cpu_init first: this initialiser may run before libgcc's own constructor.
const bool kCpuHasFma = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("fma") != 0;
}();
#endif

}  // namespace

SampledSpectrum SigmoidPolynomialSpectrum::sample(const SampledWavelengths& wl) const {
    SampledSpectrum r;
#if defined(__x86_64__) && defined(__GNUC__)
    if (kCpuHasFma)
        sigmoid_sample_fma(p_, scale_, wl, r);
    else
#endif
        for (int i = 0; i < kSpectrumSamples; ++i) r[i] = scale_ * p_(wl.lambda[i]);
    if (illum_) r *= illum_->sample(wl);
    return r;
}

float SigmoidPolynomialSpectrum::max_value() const {
    const float v = scale_ * p_.max_value();
    return illum_ ? v * illum_->max_value() : v;
}

SpectrumPtr rgb_albedo_spectrum(const Vec3d& rgb, const RgbColorSpace& cs) {
    const Vec3f c = checked_float_rgb(rgb, true, "rgb albedo spectrum");
    return std::make_shared<SigmoidPolynomialSpectrum>(cs.table()(c));
}

SpectrumPtr rgb_unbounded_spectrum(const Vec3d& rgb, const RgbColorSpace& cs) {
    const Scaled s = scaled_lookup(cs, checked_float_rgb(rgb, false, "rgb unbounded spectrum"));
    return std::make_shared<SigmoidPolynomialSpectrum>(s.p, s.scale);
}

SpectrumPtr rgb_illuminant_spectrum(const Vec3d& rgb, const RgbColorSpace& cs) {
    const Scaled s = scaled_lookup(cs, checked_float_rgb(rgb, false, "rgb illuminant spectrum"));
    return std::make_shared<SigmoidPolynomialSpectrum>(s.p, s.scale, cs.illuminant());
}

SampledSpectrum sample_rgb_albedo(const RgbColorSpace& cs, const Vec3f& rgb,
                                  const SampledWavelengths& wl) {
    const SigmoidPolynomial p = cs.table()(rgb);
    SampledSpectrum r;
    for (int i = 0; i < kSpectrumSamples; ++i) r[i] = p(wl.lambda[size_t(i)]);
    return r;
}

SampledSpectrum sample_rgb_unbounded(const RgbColorSpace& cs, const Vec3f& rgb,
                                     const SampledWavelengths& wl) {
    const Scaled s = scaled_lookup(cs, rgb);
    SampledSpectrum r;
    for (int i = 0; i < kSpectrumSamples; ++i) r[i] = s.scale * s.p(wl.lambda[size_t(i)]);
    return r;
}

SampledSpectrum sample_rgb_illuminant(const RgbColorSpace& cs, const Vec3f& rgb,
                                      const SampledWavelengths& wl) {
    const Scaled s = scaled_lookup(cs, rgb);
    const Spectrum& illum = *cs.illuminant();
    SampledSpectrum r;
    for (int i = 0; i < kSpectrumSamples; ++i) {
        const float l = wl.lambda[size_t(i)];
        r[i] = s.scale * s.p(l) * illum.eval(l);
    }
    return r;
}

}  // namespace tessera
