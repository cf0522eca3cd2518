// Point and diffuse area light sampling.
#include "lights/light.h"

#include <cmath>

namespace tessera {

float spectrum_mean(const Spectrum& s) {
    double sum = 0;
    int n = 0;
    for (int l = int(kLambdaMin); l <= int(kLambdaMax); ++l, ++n) sum += s.eval(float(l));
    return float(sum / n);
}

PointLight::PointLight(const Vec3f& position, SpectrumPtr intensity)
    : p_(position), intensity_(std::move(intensity)) {}

bool PointLight::sample_li(const Vec3f& ref, float, float, const SampledWavelengths& wl,
                           LightSample& out) const {
    const Vec3f d = p_ - ref;
    const float dist2 = length_squared(d);
    if (dist2 == 0) return false;
    out.wi = d / std::sqrt(dist2);
    out.p_light = p_;
    out.L = intensity_->sample(wl) * (1 / dist2);
    out.pdf = 1;
    out.delta = true;
    return true;
}

float PointLight::power() const { return 4 * kPi * spectrum_mean(*intensity_); }

DiffuseAreaLight::DiffuseAreaLight(const Shape* shape, SpectrumPtr radiance, bool two_sided)
    : shape_(shape), radiance_(std::move(radiance)), two_sided_(two_sided) {}

SampledSpectrum DiffuseAreaLight::L(const SurfacePoint& sp, const Vec3f& w,
                                    const SampledWavelengths& wl) const {
    if (!two_sided_ && dot(sp.ng, w) < 0) return SampledSpectrum(0.0f);
    return radiance_->sample(wl);
}

bool DiffuseAreaLight::sample_li(const Vec3f& ref, float u0, float u1,
                                 const SampledWavelengths& wl, LightSample& out) const {
    ShapeSample ss;
    if (!shape_->sample_solid_angle(ref, u0, u1, ss) || ss.pdf <= 0) return false;
    const Vec3f d = ss.sp.p - ref;
    const float dist = length(d);
    if (dist == 0) return false;
    out.wi = d / dist;
    out.p_light = ss.sp.p;
    out.L = L(ss.sp, -out.wi, wl);
    out.pdf = ss.pdf;
    out.delta = false;
    return !out.L.is_black();
}

float DiffuseAreaLight::pdf_li(const Vec3f& ref, const SurfacePoint& on) const {
    return shape_->pdf_solid_angle(ref, on);
}

float DiffuseAreaLight::power() const {
    return (two_sided_ ? 2 : 1) * kPi * shape_->area() * spectrum_mean(*radiance_);
}

}  // namespace tessera
