// Two-sided Lambertian BSDF: evaluation and lobe-then-cosine sampling in the frame of ns.
#include "materials/diffuse_transmission.h"

#include <algorithm>

#include "materials/diffuse.h"

namespace tessera {

namespace {
SpectrumTexturePtr or_default(SpectrumTexturePtr t) {
    if (t) return t;
    return std::make_shared<ConstantSpectrumTexture>(std::make_shared<ConstantSpectrum>(0.25f));
}

SampledSpectrum scaled_clamped(const SpectrumTexture& t, float scale, const SurfacePoint& sp,
                               const SampledWavelengths& wl) {
    SampledSpectrum v = t.eval(sp, wl) * scale;
    for (auto& x : v.v) x = std::clamp(x, 0.0f, 1.0f);
    return v;
}

/// The wavelengths pdf() reads the textures at (it is given none).
const SampledWavelengths kPdfWavelengths = [] {
    SampledWavelengths wl;
    wl.lambda.fill(550.0f);
    wl.pdf.fill(1.0f);
    return wl;
}();
}  // namespace

DiffuseTransmissionMaterial::DiffuseTransmissionMaterial(SpectrumTexturePtr r, SpectrumTexturePtr t,
                                                         float scale)
    : r_(or_default(std::move(r))), t_(or_default(std::move(t))), scale_(scale) {}

SampledSpectrum DiffuseTransmissionMaterial::reflectance(const SurfacePoint& sp,
                                                         const SampledWavelengths& wl) const {
    return scaled_clamped(*r_, scale_, sp, wl);
}

SampledSpectrum DiffuseTransmissionMaterial::transmittance(const SurfacePoint& sp,
                                                           const SampledWavelengths& wl) const {
    return scaled_clamped(*t_, scale_, sp, wl);
}

SampledSpectrum DiffuseTransmissionMaterial::f(const SurfacePoint& sp, const Vec3f& wo,
                                               const Vec3f& wi,
                                               const SampledWavelengths& wl) const {
    const float co = dot(wo, sp.ns);
    if (co == 0) return SampledSpectrum(0.0f);  // pbrt-v4's BSDF::f
    // pbrt's SameHemisphere: strictly the same side; wi in the plane counts as transmission.
    return (co * dot(wi, sp.ns) > 0 ? reflectance(sp, wl) : transmittance(sp, wl)) * kInvPi;
}

bool DiffuseTransmissionMaterial::lobe_probabilities(const SurfacePoint& sp,
                                                     const SampledWavelengths& wl,
                                                     LobeProbabilities& p) const {
    const float pr = reflectance(sp, wl).max_value(), pt = transmittance(sp, wl).max_value();
    if (pr == 0 && pt == 0) return false;
    p = {pr / (pr + pt), pt / (pr + pt)};
    return true;
}

float DiffuseTransmissionMaterial::pdf_with(const LobeProbabilities& p, const SurfacePoint& sp,
                                            const Vec3f& wo, const Vec3f& wi) const {
    const float co = dot(wo, sp.ns), ci = dot(wi, sp.ns);
    if (co == 0) return 0;
    return (co * ci > 0 ? p.reflect : p.transmit) * (std::abs(ci) * kInvPi);
}

float DiffuseTransmissionMaterial::pdf(const SurfacePoint& sp, const Vec3f& wo,
                                       const Vec3f& wi) const {
    return pdf_at(sp, wo, wi, kPdfWavelengths);
}

float DiffuseTransmissionMaterial::pdf_at(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                                          const SampledWavelengths& wl) const {
    LobeProbabilities p;
    return lobe_probabilities(sp, wl, p) ? pdf_with(p, sp, wo, wi) : 0.0f;
}

bool DiffuseTransmissionMaterial::sample(const SurfacePoint& sp, const Vec3f& wo, float uc,
                                         float u0, float u1, SampledWavelengths& wl,
                                         BsdfSample& out) const {
    const float co = dot(wo, sp.ns);
    LobeProbabilities p;
    if (co == 0 || !lobe_probabilities(sp, wl, p)) return false;
    const bool reflect = uc < p.reflect;
    const Vec3f local = sample_cosine_hemisphere(u0, u1);
    if (local.z <= 0) return false;  // pbrt-v4's BSDF::Sample_f drops wi.z == 0
    // The frame's z on the side wi goes to: wo's side for reflection, the other for transmission.
    const Frame fr = shading_frame(sp);
    const float side = (co > 0) == reflect ? 1.0f : -1.0f;
    out.wi = normalize(fr.to_world(Vec3f{local.x, local.y, side * local.z}));
    out.pdf = (reflect ? p.reflect : p.transmit) * (local.z * kInvPi);
    out.f = (reflect ? reflectance(sp, wl) : transmittance(sp, wl)) * kInvPi;
    out.specular = false;
    out.eta = 1;
    out.transmission = !reflect;
    // pdf() reads the lobe probabilities at 550 nm: if that is not this sample's density, MIS
    // must take both of its densities from pdf().
    LobeProbabilities p_ref;
    out.pdf_is_proportional = !lobe_probabilities(sp, kPdfWavelengths, p_ref) ||
                              p_ref.reflect != p.reflect || p_ref.transmit != p.transmit;
    return out.pdf > 0;
}

SampledSpectrum DiffuseTransmissionMaterial::albedo(const SurfacePoint& sp,
                                                    const SampledWavelengths& wl) const {
    return reflectance(sp, wl) + transmittance(sp, wl);
}

}  // namespace tessera
