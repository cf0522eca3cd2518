// Conductor BRDF in the shading frame of ns. Both sides of the surface reflect (the formulas use
// |cos θ|), as pbrt-v4's ConductorBxDF: a metal sheet is a mirror from either side.
#include "materials/conductor.h"

#include "materials/fresnel.h"

namespace tessera {

ConductorMaterial::ConductorMaterial(SpectrumTexturePtr eta, SpectrumTexturePtr k,
                                     SurfaceRoughness roughness)
    : ConductorMaterial(std::move(eta), std::move(k), nullptr, std::move(roughness)) {}

ConductorMaterial::ConductorMaterial(SpectrumTexturePtr eta, SpectrumTexturePtr k,
                                     SpectrumTexturePtr reflectance, SurfaceRoughness roughness)
    : eta_(std::move(eta)),
      k_(std::move(k)),
      reflectance_(std::move(reflectance)),
      roughness_(std::move(roughness)) {}

std::shared_ptr<ConductorMaterial> ConductorMaterial::from_reflectance(
    SpectrumTexturePtr reflectance, SurfaceRoughness roughness) {
    return std::shared_ptr<ConductorMaterial>(
        new ConductorMaterial(nullptr, nullptr, std::move(reflectance), std::move(roughness)));
}

void ConductorMaterial::ior(const SurfacePoint& sp, const SampledWavelengths& wl,
                            SampledSpectrum& eta, SampledSpectrum& k) const {
    if (reflectance_) {
        const SampledSpectrum r = reflectance_->eval(sp, wl);
        eta = SampledSpectrum(1.0f);
        for (int i = 0; i < kSpectrumSamples; ++i) {
            const float ri = std::clamp(r[i], 0.0f, 0.9999f);
            k[i] = 2 * std::sqrt(ri) / std::sqrt(1 - ri);
        }
    } else {
        eta = eta_->eval(sp, wl);
        k = k_->eval(sp, wl);
    }
}

SampledSpectrum ConductorMaterial::fresnel(const SurfacePoint& sp, float cos_theta,
                                           const SampledWavelengths& wl) const {
    SampledSpectrum eta, k;
    ior(sp, wl, eta, k);
    return fresnel_conductor(std::abs(cos_theta), eta, k);
}

ConductorLobe ConductorMaterial::lobe(const SurfacePoint& sp, const SampledWavelengths& wl,
                                      const TrowbridgeReitz& distrib) const {
    ConductorLobe l{distrib, {}, {}};
    ior(sp, wl, l.eta, l.k);
    return l;
}

SampledSpectrum ConductorLobe::f(const Vec3f& wo, const Vec3f& wi) const {
    if (specular() || wo.z * wi.z <= 0) return SampledSpectrum(0.0f);
    const float cos_o = std::abs(wo.z), cos_i = std::abs(wi.z);
    Vec3f wm = wi + wo;
    if (length_squared(wm) == 0) return SampledSpectrum(0.0f);
    wm = normalize(wm);
    const SampledSpectrum F = fresnel_conductor(std::abs(dot(wo, wm)), eta, k);
    return F * (distrib.D(wm) * distrib.G(wo, wi) / (4 * cos_i * cos_o));
}

float ConductorLobe::pdf(const Vec3f& wo, const Vec3f& wi) const {
    if (specular() || wo.z * wi.z <= 0) return 0;
    Vec3f wm = wo + wi;
    if (length_squared(wm) == 0) return 0;
    wm = face_forward(normalize(wm), Vec3f{0, 0, 1});
    return distrib.pdf(wo, wm) / (4 * std::abs(dot(wo, wm)));
}

bool ConductorLobe::sample(const Vec3f& wo, float u0, float u1, BsdfSample& out) const {
    out.eta = 1;
    out.transmission = false;
    if (specular()) {
        out.wi = {-wo.x, -wo.y, wo.z};
        out.f = fresnel_conductor(std::abs(out.wi.z), eta, k) * (1 / std::abs(out.wi.z));
        out.pdf = 1;
        out.specular = true;
        return true;
    }
    if (wo.z == 0) return false;
    const Vec3f wm = distrib.sample_wm(wo, u0, u1);
    const Vec3f wi = reflect(wo, wm);
    if (wo.z * wi.z <= 0) return false;
    out.pdf = distrib.pdf(wo, wm) / (4 * std::abs(dot(wo, wm)));
    if (!(out.pdf > 0)) return false;
    out.wi = wi;
    out.f = f(wo, wi);
    out.specular = false;
    return true;
}

SampledSpectrum ConductorMaterial::f(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                                     const SampledWavelengths& wl) const {
    const TrowbridgeReitz d = roughness_.at(sp);
    if (d.effectively_smooth()) return SampledSpectrum(0.0f);
    const Frame fr = shading_frame(sp);
    return lobe(sp, wl, d).f(fr.to_local(wo), fr.to_local(wi));
}

float ConductorMaterial::pdf(const SurfacePoint& sp, const Vec3f& wo_w, const Vec3f& wi_w) const {
    const TrowbridgeReitz d = roughness_.at(sp);
    if (d.effectively_smooth()) return 0;
    const Frame fr = shading_frame(sp);
    return ConductorLobe{d, {}, {}}.pdf(fr.to_local(wo_w), fr.to_local(wi_w));
}

bool ConductorMaterial::sample(const SurfacePoint& sp, const Vec3f& wo_w, float, float u0, float u1,
                               SampledWavelengths& wl, BsdfSample& out) const {
    const Frame fr = shading_frame(sp);
    const Vec3f wo = fr.to_local(wo_w);
    if (wo.z == 0) return false;
    if (!lobe(sp, wl).sample(wo, u0, u1, out)) return false;
    // The mirror direction is exact in the world; a microfacet reflection is renormalised.
    out.wi = out.specular ? fr.to_world(out.wi) : normalize(fr.to_world(out.wi));
    return true;
}

SampledSpectrum ConductorMaterial::albedo(const SurfacePoint& sp,
                                          const SampledWavelengths& wl) const {
    return fresnel(sp, 1.0f, wl);
}

}  // namespace tessera
