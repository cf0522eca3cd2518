// Dielectric BSDF in the shading frame of ns (z > 0 outside). The rough lobes follow Walter et
// al. 2007 with the generalised half vector wm ∝ η·wi + wo and Heitz's visible-normal sampling.
#include "materials/dielectric.h"

#include "materials/fresnel.h"

namespace tessera {

DielectricMaterial::DielectricMaterial(SpectrumPtr eta, SurfaceRoughness roughness,
                                       SpectrumPtr absorption)
    : eta_(eta ? std::move(eta) : std::make_shared<ConstantSpectrum>(1.5f)),
      roughness_(std::move(roughness)),
      absorption_(std::move(absorption)) {}

float DielectricMaterial::eta_at(float lambda) const {
    const float e = eta_->eval(lambda);
    return e > 0 ? e : 1.0f;  // a tabulated spectrum is 0 outside its range: treat as vacuum
}

bool DielectricMaterial::is_specular() const {
    return roughness_.smooth_everywhere() || (eta_->is_constant() && eta_at(550.0f) == 1.0f);
}

float DielectricLobe::f(const Vec3f& wo, const Vec3f& wi, bool radiance) const {
    if (eta == 1 || specular()) return 0;
    const float cos_o = wo.z, cos_i = wi.z;
    if (cos_i == 0 || cos_o == 0) return 0;
    const bool reflect = cos_i * cos_o > 0;
    const float etap = reflect ? 1.0f : (cos_o > 0 ? eta : 1 / eta);
    Vec3f wm = wi * etap + wo;
    if (length_squared(wm) == 0) return 0;
    wm = face_forward(normalize(wm), Vec3f{0, 0, 1});
    // Microfacets seen from behind by either direction cannot connect them.
    if (dot(wm, wi) * cos_i < 0 || dot(wm, wo) * cos_o < 0) return 0;
    const float F = fresnel_dielectric(dot(wo, wm), eta);
    const float dg = distrib.D(wm) * distrib.G(wo, wi);
    if (reflect) return dg * F / std::abs(4 * cos_i * cos_o);
    const float denom = sqr(dot(wi, wm) + dot(wo, wm) / etap) * cos_i * cos_o;
    const float ft = dg * (1 - F) * std::abs(dot(wi, wm) * dot(wo, wm) / denom);
    return radiance ? ft / sqr(etap) : ft;
}

namespace {
/// Probabilities of choosing reflection / transmission given the Fresnel R and the allowed
/// lobes: pbrt's pr/(pr + pt), written so that the unrestricted case is exactly (R, 1 − R).
/// False when no allowed lobe carries energy.
bool lobe_probabilities(float R, bool reflect, bool transmit, float& p_r, float& p_t) {
    const float pr = reflect ? R : 0, pt = transmit ? 1 - R : 0;
    if (pr == 0 && pt == 0) return false;
    p_r = reflect && transmit ? pr : (pr > 0 ? 1.0f : 0.0f);
    p_t = reflect && transmit ? pt : (pt > 0 ? 1.0f : 0.0f);
    return true;
}
}  // namespace

float DielectricLobe::pdf(const Vec3f& wo, const Vec3f& wi, bool reflect_ok,
                          bool transmit_ok) const {
    if (eta == 1 || specular()) return 0;
    const float cos_o = wo.z, cos_i = wi.z;
    if (cos_i == 0 || cos_o == 0) return 0;
    const bool reflect = cos_i * cos_o > 0;
    const float etap = reflect ? 1.0f : (cos_o > 0 ? eta : 1 / eta);
    Vec3f wm = wi * etap + wo;
    if (length_squared(wm) == 0) return 0;
    wm = face_forward(normalize(wm), Vec3f{0, 0, 1});
    if (dot(wm, wi) * cos_i < 0 || dot(wm, wo) * cos_o < 0) return 0;
    float p_r = 0, p_t = 0;
    if (!lobe_probabilities(fresnel_dielectric(dot(wo, wm), eta), reflect_ok, transmit_ok, p_r,
                            p_t))
        return 0;
    if (reflect) return distrib.pdf(wo, wm) / (4 * std::abs(dot(wo, wm))) * p_r;
    const float denom = sqr(dot(wi, wm) + dot(wo, wm) / etap);
    return distrib.pdf(wo, wm) * std::abs(dot(wi, wm)) / denom * p_t;
}

bool DielectricLobe::sample(const Vec3f& wo, float uc, float u0, float u1, bool radiance,
                            bool reflect_ok, bool transmit_ok, BsdfSample& out) const {
    float p_r = 0, p_t = 0;
    if (eta == 1 || specular()) {
        const float R = fresnel_dielectric(wo.z, eta), T = 1 - R;
        if (!lobe_probabilities(R, reflect_ok, transmit_ok, p_r, p_t)) return false;
        if (uc < p_r) {
            out.wi = {-wo.x, -wo.y, wo.z};
            out.f = SampledSpectrum(R / std::abs(out.wi.z));
            out.pdf = p_r;
            out.eta = 1;
            out.transmission = false;
        } else {
            Vec3f wi;
            float etap = 1;
            if (!refract(wo, Vec3f{0, 0, 1}, eta, etap, wi) || wi.z == 0) return false;
            const float ft = T / std::abs(wi.z);
            out.wi = wi;
            out.f = SampledSpectrum(radiance ? ft / sqr(etap) : ft);
            out.pdf = p_t;
            out.eta = etap;
            out.transmission = true;
        }
        out.specular = true;
        return out.pdf > 0;
    }

    const Vec3f wm = distrib.sample_wm(wo, u0, u1);
    const float R = fresnel_dielectric(dot(wo, wm), eta), T = 1 - R;
    if (!lobe_probabilities(R, reflect_ok, transmit_ok, p_r, p_t)) return false;
    Vec3f wi;
    if (uc < p_r) {
        wi = reflect(wo, wm);
        if (wo.z * wi.z <= 0) return false;
        out.pdf = distrib.pdf(wo, wm) / (4 * std::abs(dot(wo, wm))) * p_r;
        out.f = SampledSpectrum(distrib.D(wm) * distrib.G(wo, wi) * R / std::abs(4 * wi.z * wo.z));
        out.eta = 1;
        out.transmission = false;
    } else {
        float etap = 1;
        if (!refract(wo, wm, eta, etap, wi) || wo.z * wi.z >= 0 || wi.z == 0) return false;
        const float denom = sqr(dot(wi, wm) + dot(wo, wm) / etap);
        out.pdf = distrib.pdf(wo, wm) * std::abs(dot(wi, wm)) / denom * p_t;
        const float ft = T * distrib.D(wm) * distrib.G(wo, wi) *
                         std::abs(dot(wi, wm) * dot(wo, wm) / (wi.z * wo.z * denom));
        out.f = SampledSpectrum(radiance ? ft / sqr(etap) : ft);
        out.eta = etap;
        out.transmission = true;
    }
    if (!(out.pdf > 0)) return false;
    out.wi = wi;
    out.specular = false;
    return true;
}

SampledSpectrum DielectricMaterial::f(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                                      const SampledWavelengths& wl) const {
    const Frame fr = shading_frame(sp);
    return SampledSpectrum(
        lobe(eta_at(wl.lambda[0]), sp).f(fr.to_local(wo), fr.to_local(wi), true));
}

float DielectricMaterial::pdf(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi) const {
    const Frame fr = shading_frame(sp);
    return lobe(eta_at(550.0f), sp).pdf(fr.to_local(wo), fr.to_local(wi), true, true);
}

float DielectricMaterial::pdf_at(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                                 const SampledWavelengths& wl) const {
    const Frame fr = shading_frame(sp);
    return lobe(eta_at(wl.lambda[0]), sp).pdf(fr.to_local(wo), fr.to_local(wi), true, true);
}

bool DielectricMaterial::sample(const SurfacePoint& sp, const Vec3f& wo_w, float uc, float u0,
                                float u1, SampledWavelengths& wl, BsdfSample& out) const {
    // Before anything can fail: every lobe of a dispersive interface depends on λ.
    if (dispersive()) wl.terminate_secondary();
    const float eta = eta_at(wl.lambda[0]);
    const Frame fr = shading_frame(sp);
    const Vec3f wo = fr.to_local(wo_w);
    if (wo.z == 0) return false;

    if (!lobe(eta, sp).sample(wo, uc, u0, u1, true, true, true, out)) return false;
    // A mirror direction is exact in the world; refracted and microfacet ones are renormalised.
    out.wi =
        out.specular && !out.transmission ? fr.to_world(out.wi) : normalize(fr.to_world(out.wi));
    return true;
}

SampledSpectrum DielectricMaterial::albedo(const SurfacePoint&, const SampledWavelengths&) const {
    return SampledSpectrum(1.0f);
}

SampledSpectrum DielectricMaterial::absorption(const SampledWavelengths& wl) const {
    return absorption_ ? absorption_->sample(wl) : SampledSpectrum(0.0f);
}

}  // namespace tessera
