// Fresnel equations for unpolarised light: the mean of the s- and p-polarised reflectances, with
// complex arithmetic for conductors (η + iκ).
#include "materials/fresnel.h"

#include <complex>

namespace tessera {

float fresnel_dielectric(float cos_theta_i, float eta) {
    cos_theta_i = std::clamp(cos_theta_i, -1.0f, 1.0f);
    if (cos_theta_i < 0) {  // arriving from inside: the ratio seen by the ray is the inverse
        eta = 1 / eta;
        cos_theta_i = -cos_theta_i;
    }
    const float sin2_i = 1 - sqr(cos_theta_i);
    const float sin2_t = sin2_i / sqr(eta);
    if (sin2_t >= 1) return 1;
    const float cos_t = safe_sqrt(1 - sin2_t);
    const float r_parl = (eta * cos_theta_i - cos_t) / (eta * cos_theta_i + cos_t);
    const float r_perp = (cos_theta_i - eta * cos_t) / (cos_theta_i + eta * cos_t);
    return (sqr(r_parl) + sqr(r_perp)) / 2;
}

float fresnel_conductor(float cos_theta_i, float eta, float k) {
    using C = std::complex<float>;
    cos_theta_i = std::clamp(cos_theta_i, 0.0f, 1.0f);
    const C n(eta, k);
    const float sin2_i = 1 - sqr(cos_theta_i);
    const C sin2_t = C(sin2_i) / (n * n);
    const C cos_t = std::sqrt(C(1) - sin2_t);
    const C r_parl = (n * cos_theta_i - cos_t) / (n * cos_theta_i + cos_t);
    const C r_perp = (C(cos_theta_i) - n * cos_t) / (C(cos_theta_i) + n * cos_t);
    return (std::norm(r_parl) + std::norm(r_perp)) / 2;
}

SampledSpectrum fresnel_conductor(float cos_theta_i, const SampledSpectrum& eta,
                                  const SampledSpectrum& k) {
    SampledSpectrum r;
    for (int i = 0; i < kSpectrumSamples; ++i) r[i] = fresnel_conductor(cos_theta_i, eta[i], k[i]);
    return r;
}

bool refract(const Vec3f& wi, Vec3f n, float eta, float& etap, Vec3f& wt) {
    float cos_i = dot(n, wi);
    if (cos_i < 0) {
        eta = 1 / eta;
        cos_i = -cos_i;
        n = -n;
    }
    const float sin2_i = std::max(0.0f, 1 - sqr(cos_i));
    const float sin2_t = sin2_i / sqr(eta);
    if (sin2_t >= 1) return false;
    const float cos_t = safe_sqrt(1 - sin2_t);
    wt = -wi / eta + n * (cos_i / eta - cos_t);
    etap = eta;
    return true;
}

}  // namespace tessera
