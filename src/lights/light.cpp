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

SpotLight::SpotLight(const Vec3f& position, const Vec3f& axis, SpectrumPtr intensity,
                     float cone_angle_deg, float cone_delta_deg)
    : p_(position), axis_(normalize(axis)), intensity_(std::move(intensity)) {
    cos_falloff_end_ = std::cos(cone_angle_deg * kPi / 180);
    cos_falloff_start_ = std::cos((cone_angle_deg - cone_delta_deg) * kPi / 180);
}

float SpotLight::falloff(const Vec3f& w) const {
    const float c = dot(w, axis_);
    if (c >= cos_falloff_start_) return 1;
    if (c <= cos_falloff_end_) return 0;
    const float t = (c - cos_falloff_end_) / (cos_falloff_start_ - cos_falloff_end_);
    return t * t * (3 - 2 * t);  // pbrt-v4's SmoothStep
}

bool SpotLight::sample_li(const Vec3f& ref, float, float, const SampledWavelengths& wl,
                          LightSample& out) const {
    const Vec3f d = p_ - ref;
    const float dist2 = length_squared(d);
    if (dist2 == 0) return false;
    out.wi = d / std::sqrt(dist2);
    const float f = falloff(-out.wi);
    if (f == 0) return false;
    out.p_light = p_;
    out.L = intensity_->sample(wl) * (f / dist2);
    out.pdf = 1;
    out.delta = true;
    return true;
}

float SpotLight::power() const {
    // pbrt-v4's Phi: 2π·I·((1 − cos_start) + (cos_start − cos_end)/2).
    return 2 * kPi * spectrum_mean(*intensity_) *
           ((1 - cos_falloff_start_) + (cos_falloff_start_ - cos_falloff_end_) / 2);
}

DistantLight::DistantLight(const Vec3f& dir, SpectrumPtr irradiance, float scene_radius)
    : dir_(normalize(dir)), irradiance_(std::move(irradiance)), scene_radius_(scene_radius) {}

bool DistantLight::sample_li(const Vec3f&, float, float, const SampledWavelengths& wl,
                             LightSample& out) const {
    out.wi = -dir_;
    out.L = irradiance_->sample(wl);
    out.pdf = 1;
    out.delta = true;
    out.at_infinity = true;
    return true;
}

float DistantLight::power() const {
    return kPi * scene_radius_ * scene_radius_ * spectrum_mean(*irradiance_);
}

DiffuseAreaLight::DiffuseAreaLight(const Shape* shape, SpectrumPtr radiance, bool two_sided,
                                   AlphaMaskPtr alpha)
    : shape_(shape), radiance_(std::move(radiance)), two_sided_(two_sided) {
    invisible_ = alpha && alpha->cuts_everything();
    if (!invisible_) alpha_ = std::move(alpha);
}

SampledSpectrum DiffuseAreaLight::L(const SurfacePoint& sp, const Vec3f& w,
                                    const SampledWavelengths& wl) const {
    if (!two_sided_ && dot(sp.ng, w) < 0) return SampledSpectrum(0.0f);
    if (alpha_ && !alpha_->emits_at(sp)) return SampledSpectrum(0.0f);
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
    out.delta = invisible_;  // never hit by a ray, so BSDF sampling cannot share the estimate
    return !out.L.is_black();
}

float DiffuseAreaLight::pdf_li(const Vec3f& ref, const SurfacePoint& on) const {
    return shape_->pdf_solid_angle(ref, on);
}

float DiffuseAreaLight::power() const {
    return (two_sided_ ? 2 : 1) * kPi * shape_->area() * spectrum_mean(*radiance_);
}

}  // namespace tessera
