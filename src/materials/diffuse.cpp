// Lambertian BSDF evaluation and cosine-weighted sampling in the shading frame.
#include "materials/diffuse.h"

#include <cmath>

namespace tessera {

Vec3f sample_cosine_hemisphere(float u0, float u1) {
    const float a = 2 * u0 - 1, b = 2 * u1 - 1;
    float r = 0, phi = 0;
    if (a != 0 || b != 0) {
        if (std::abs(a) > std::abs(b)) {
            r = a;
            phi = (kPi / 4) * (b / a);
        } else {
            r = b;
            phi = kPi / 2 - (kPi / 4) * (a / b);
        }
    }
    const float x = r * std::cos(phi), y = r * std::sin(phi);
    return {x, y, safe_sqrt(1 - x * x - y * y)};
}

namespace {
SampledSpectrum clamped_reflectance(const SpectrumTexture& t, const SurfacePoint& sp,
                                    const SampledWavelengths& wl) {
    SampledSpectrum r = t.eval(sp, wl);
    for (auto& v : r.v) v = std::clamp(v, 0.0f, 1.0f);
    return r;
}
}  // namespace

SampledSpectrum DiffuseMaterial::f(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                                   const SampledWavelengths& wl) const {
    if (dot(wo, sp.ns) * dot(wi, sp.ns) <= 0) return SampledSpectrum(0.0f);
    return clamped_reflectance(*r_, sp, wl) * kInvPi;
}

float DiffuseMaterial::pdf(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi) const {
    const float co = dot(wo, sp.ns), ci = dot(wi, sp.ns);
    if (co * ci <= 0) return 0;
    return std::abs(ci) * kInvPi;
}

bool DiffuseMaterial::sample(const SurfacePoint& sp, const Vec3f& wo, float, float u0, float u1,
                             SampledWavelengths& wl, BsdfSample& out) const {
    const Vec3f n = face_forward(sp.ns, wo);
    const Vec3f local = sample_cosine_hemisphere(u0, u1);
    if (local.z <= 0) return false;
    out.wi = normalize(Frame::from_normal(n).to_world(local));
    out.pdf = local.z * kInvPi;
    out.f = clamped_reflectance(*r_, sp, wl) * kInvPi;
    out.specular = false;
    out.eta = 1;
    return out.pdf > 0;
}

SampledSpectrum DiffuseMaterial::albedo(const SurfacePoint& sp, const SampledWavelengths& wl) const {
    return clamped_reflectance(*r_, sp, wl);
}

}  // namespace tessera
