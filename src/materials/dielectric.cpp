// Dielectric BSDF in the shading frame of ns (z > 0 outside). The rough lobes follow Walter et
// al. 2007 with the generalised half vector wm ∝ η·wi + wo and Heitz's visible-normal sampling.
#include "materials/dielectric.h"

#include "materials/fresnel.h"

namespace tessera {

DielectricMaterial::DielectricMaterial(SpectrumPtr eta, TrowbridgeReitz distrib,
                                       SpectrumPtr absorption)
    : eta_(eta ? std::move(eta) : std::make_shared<ConstantSpectrum>(1.5f)),
      distrib_(distrib),
      absorption_(std::move(absorption)) {}

float DielectricMaterial::eta_at(float lambda) const {
    const float e = eta_->eval(lambda);
    return e > 0 ? e : 1.0f;  // a tabulated spectrum is 0 outside its range: treat as vacuum
}

bool DielectricMaterial::is_specular() const {
    return smooth() || (eta_->is_constant() && eta_at(550.0f) == 1.0f);
}

SampledSpectrum DielectricMaterial::f_local(const Vec3f& wo, const Vec3f& wi, float eta) const {
    if (eta == 1 || smooth()) return SampledSpectrum(0.0f);
    const float cos_o = wo.z, cos_i = wi.z;
    if (cos_i == 0 || cos_o == 0) return SampledSpectrum(0.0f);
    const bool reflect = cos_i * cos_o > 0;
    const float etap = reflect ? 1.0f : (cos_o > 0 ? eta : 1 / eta);
    Vec3f wm = wi * etap + wo;
    if (length_squared(wm) == 0) return SampledSpectrum(0.0f);
    wm = face_forward(normalize(wm), Vec3f{0, 0, 1});
    // Microfacets seen from behind by either direction cannot connect them.
    if (dot(wm, wi) * cos_i < 0 || dot(wm, wo) * cos_o < 0) return SampledSpectrum(0.0f);
    const float F = fresnel_dielectric(dot(wo, wm), eta);
    const float dg = distrib_.D(wm) * distrib_.G(wo, wi);
    if (reflect) return SampledSpectrum(dg * F / std::abs(4 * cos_i * cos_o));
    const float denom = sqr(dot(wi, wm) + dot(wo, wm) / etap) * cos_i * cos_o;
    const float ft = dg * (1 - F) * std::abs(dot(wi, wm) * dot(wo, wm) / denom);
    return SampledSpectrum(ft / sqr(etap));
}

float DielectricMaterial::pdf_local(const Vec3f& wo, const Vec3f& wi, float eta) const {
    if (eta == 1 || smooth()) return 0;
    const float cos_o = wo.z, cos_i = wi.z;
    if (cos_i == 0 || cos_o == 0) return 0;
    const bool reflect = cos_i * cos_o > 0;
    const float etap = reflect ? 1.0f : (cos_o > 0 ? eta : 1 / eta);
    Vec3f wm = wi * etap + wo;
    if (length_squared(wm) == 0) return 0;
    wm = face_forward(normalize(wm), Vec3f{0, 0, 1});
    if (dot(wm, wi) * cos_i < 0 || dot(wm, wo) * cos_o < 0) return 0;
    const float R = fresnel_dielectric(dot(wo, wm), eta), T = 1 - R;
    if (reflect) return distrib_.pdf(wo, wm) / (4 * std::abs(dot(wo, wm))) * R;
    const float denom = sqr(dot(wi, wm) + dot(wo, wm) / etap);
    return distrib_.pdf(wo, wm) * std::abs(dot(wi, wm)) / denom * T;
}

SampledSpectrum DielectricMaterial::f(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                                      const SampledWavelengths& wl) const {
    const Frame fr = shading_frame(sp);
    return f_local(fr.to_local(wo), fr.to_local(wi), eta_at(wl.lambda[0]));
}

float DielectricMaterial::pdf(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi) const {
    const Frame fr = shading_frame(sp);
    return pdf_local(fr.to_local(wo), fr.to_local(wi), eta_at(550.0f));
}

float DielectricMaterial::pdf_at(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                                 const SampledWavelengths& wl) const {
    const Frame fr = shading_frame(sp);
    return pdf_local(fr.to_local(wo), fr.to_local(wi), eta_at(wl.lambda[0]));
}

bool DielectricMaterial::sample(const SurfacePoint& sp, const Vec3f& wo_w, float uc, float u0,
                                float u1, SampledWavelengths& wl, BsdfSample& out) const {
    // Before anything can fail: every lobe of a dispersive interface depends on λ.
    if (dispersive()) wl.terminate_secondary();
    const float eta = eta_at(wl.lambda[0]);
    const Frame fr = shading_frame(sp);
    const Vec3f wo = fr.to_local(wo_w);
    if (wo.z == 0) return false;

    if (eta == 1 || smooth()) {
        const float R = fresnel_dielectric(wo.z, eta), T = 1 - R;
        if (uc < R) {
            const Vec3f wi{-wo.x, -wo.y, wo.z};
            out.wi = fr.to_world(wi);
            out.f = SampledSpectrum(R / std::abs(wi.z));
            out.pdf = R;
            out.eta = 1;
            out.transmission = false;
        } else {
            Vec3f wi;
            float etap = 1;
            if (!refract(wo, Vec3f{0, 0, 1}, eta, etap, wi) || wi.z == 0) return false;
            out.wi = normalize(fr.to_world(wi));
            out.f = SampledSpectrum(T / std::abs(wi.z) / sqr(etap));
            out.pdf = T;
            out.eta = etap;
            out.transmission = true;
        }
        out.specular = true;
        return out.pdf > 0;
    }

    const Vec3f wm = distrib_.sample_wm(wo, u0, u1);
    const float R = fresnel_dielectric(dot(wo, wm), eta), T = 1 - R;
    Vec3f wi;
    if (uc < R) {
        wi = reflect(wo, wm);
        if (wo.z * wi.z <= 0) return false;
        out.pdf = distrib_.pdf(wo, wm) / (4 * std::abs(dot(wo, wm))) * R;
        out.f =
            SampledSpectrum(distrib_.D(wm) * distrib_.G(wo, wi) * R / std::abs(4 * wi.z * wo.z));
        out.eta = 1;
        out.transmission = false;
    } else {
        float etap = 1;
        if (!refract(wo, wm, eta, etap, wi) || wo.z * wi.z >= 0 || wi.z == 0) return false;
        const float denom = sqr(dot(wi, wm) + dot(wo, wm) / etap);
        out.pdf = distrib_.pdf(wo, wm) * std::abs(dot(wi, wm)) / denom * T;
        const float ft = T * distrib_.D(wm) * distrib_.G(wo, wi) *
                         std::abs(dot(wi, wm) * dot(wo, wm) / (wi.z * wo.z * denom));
        out.f = SampledSpectrum(ft / sqr(etap));
        out.eta = etap;
        out.transmission = true;
    }
    if (!(out.pdf > 0)) return false;
    out.wi = normalize(fr.to_world(wi));
    out.specular = false;
    return true;
}

SampledSpectrum DielectricMaterial::albedo(const SurfacePoint&, const SampledWavelengths&) const {
    return SampledSpectrum(1.0f);
}

SampledSpectrum DielectricMaterial::absorption(const SampledWavelengths& wl) const {
    return absorption_ ? absorption_->sample(wl) : SampledSpectrum(0.0f);
}

}  // namespace tessera
