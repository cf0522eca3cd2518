// Thin dielectric slab: Fresnel reflectance of the two faces summed over internal bounces,
// mirror reflection or undeviated transmission.
#include "materials/thin_dielectric.h"

#include "materials/fresnel.h"

namespace tessera {

ThinDielectricMaterial::ThinDielectricMaterial(SpectrumPtr eta)
    : eta_(eta ? std::move(eta) : std::make_shared<ConstantSpectrum>(1.5f)) {}

float ThinDielectricMaterial::eta_at(float lambda) const {
    const float e = eta_->eval(lambda);
    return e != 0 ? e : 1.0f;  // a tabulated spectrum is 0 outside its range (pbrt-v4: η = 1)
}

float ThinDielectricMaterial::reflectance(float cos_theta, float lambda) const {
    float R = fresnel_dielectric(std::abs(cos_theta), eta_at(lambda));
    if (R < 1) {
        // Geometric series of the bounces between the two faces: T0² R0 (1 + R0² + R0⁴ + …).
        const float T = 1 - R;
        R += sqr(T) * R / (1 - sqr(R));
    }
    return R;
}

bool ThinDielectricMaterial::sample(const SurfacePoint& sp, const Vec3f& wo_w, float uc, float,
                                    float, SampledWavelengths& wl, BsdfSample& out) const {
    // Before anything can fail: the lobe weights depend on λ (pbrt-v4 terminates in GetBxDF).
    if (dispersive()) wl.terminate_secondary();
    const Frame fr = shading_frame(sp);
    const Vec3f wo = fr.to_local(wo_w);
    if (wo.z == 0) return false;  // pbrt-v4's BSDF::Sample_f refuses grazing wo
    const float R = reflectance(wo.z, wl.lambda[0]), T = 1 - R;
    const float p_r = R / (R + T);
    out.specular = true;
    out.eta = 1;
    out.pdf_is_proportional = false;
    if (uc < p_r) {
        out.wi = fr.to_world(Vec3f{-wo.x, -wo.y, wo.z});
        out.f = SampledSpectrum(R / std::abs(wo.z));
        out.pdf = p_r;
        out.transmission = false;
    } else {
        out.wi = -wo_w;  // straight through, exact in the world frame
        out.f = SampledSpectrum(T / std::abs(wo.z));
        out.pdf = T / (R + T);
        out.transmission = true;
    }
    return out.pdf > 0;
}

}  // namespace tessera
