// The layered random walk of pbrt-v4's LayeredBxDF (two-sided) over an opaque base, in the local
// shading frame (z = ns; the walk always enters through the coating at z = thickness, the base
// lies at z = 0). Written from pbrt-v4's description; the structure follows its estimators so
// that the same scene gives the same expected values.
#include "materials/layered.h"

#include <bit>
#include <cstdint>

#include "core/rng.h"
#include "materials/dielectric.h"
#include "materials/diffuse.h"

namespace tessera {

/// The opaque base: a Lambertian reflector of reflectance r, or a conductor lobe.
struct LayerBase {
    bool conductor = false;
    SampledSpectrum r;    // Lambertian reflectance (when !conductor)
    ConductorLobe metal;  // η, κ relative to the coating (when conductor)

    bool specular() const { return conductor && metal.specular(); }
    SampledSpectrum f(const Vec3f& wo, const Vec3f& wi) const {
        if (conductor) return metal.f(wo, wi);
        return wo.z * wi.z > 0 ? r * kInvPi : SampledSpectrum(0.0f);
    }
    float pdf(const Vec3f& wo, const Vec3f& wi) const {
        if (conductor) return metal.pdf(wo, wi);
        return wo.z * wi.z > 0 ? std::abs(wi.z) * kInvPi : 0.0f;
    }
    bool sample(const Vec3f& wo, float u0, float u1, BsdfSample& out) const {
        if (conductor) return metal.sample(wo, u0, u1, out);
        out.wi = sample_cosine_hemisphere(u0, u1);
        if (wo.z < 0) out.wi.z = -out.wi.z;
        out.pdf = std::abs(out.wi.z) * kInvPi;
        out.f = r * kInvPi;
        out.specular = false;
        out.eta = 1;
        out.transmission = false;
        return true;
    }
};

namespace {

constexpr float kInv4Pi = 0.07957747154594766788f;

/// Counter-based uniforms in [0, 1) for one walk, keyed by the bit patterns of its inputs: the
/// estimate is a pure function of (wo, wi) (or of wo and the sample's uniforms).
class WalkRandom {
  public:
    WalkRandom(uint64_t tag, const Vec3f& a, uint64_t b) : key_(mix64(mix64(tag ^ bits(a)) ^ b)) {}
    float operator()() {
        return float(mix64(key_ ^ (++counter_ * 0xd6e8feb86659fd93ULL)) >> 40) * 0x1p-24f;
    }
    static uint64_t bits(const Vec3f& v) {
        return mix64(
            mix64(std::bit_cast<uint32_t>(v.x) | (uint64_t(std::bit_cast<uint32_t>(v.y)) << 32)) ^
            std::bit_cast<uint32_t>(v.z));
    }

  private:
    uint64_t key_;
    uint64_t counter_ = 0;
};

constexpr uint64_t kTagF = 0x66, kTagPdf = 0x70, kTagSample = 0x73;

float mis_power(float a, float b) {
    const float a2 = a * a, b2 = b * b;
    if (std::isinf(a2)) return 1;
    return a2 + b2 > 0 ? a2 / (a2 + b2) : 0.0f;
}

/// Transmittance of the slab (σ_t = 1) over a vertical distance dz along w.
float slab_tr(float dz, const Vec3f& w) {
    if (std::abs(dz) <= std::numeric_limits<float>::min()) return 1;
    return std::exp(-std::abs(dz / w.z));
}

/// Henyey–Greenstein with pbrt-v4's convention: both directions point away from the scattering
/// point, so forward scattering (wi = −wo) peaks for g > 0.
float hg_phase(float cos_theta, float g) {
    g = std::clamp(g, -0.99f, 0.99f);
    const float denom = 1 + sqr(g) + 2 * g * cos_theta;
    return kInv4Pi * (1 - sqr(g)) / (denom * safe_sqrt(denom));
}

/// Draws wi with density hg_phase(wo·wi) (which is also its value).
Vec3f sample_hg(const Vec3f& wo, float g, float u0, float u1, float& pdf) {
    g = std::clamp(g, -0.99f, 0.99f);
    float cos_theta;
    if (std::abs(g) < 1e-3f) {
        cos_theta = 1 - 2 * u0;
    } else {
        const float s = (1 - sqr(g)) / (1 + g - 2 * g * u0);
        cos_theta = -(1 + sqr(g) - sqr(s)) / (2 * g);
    }
    const float sin_theta = safe_sqrt(1 - sqr(cos_theta)), phi = 2 * kPi * u1;
    const Vec3f local{sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
    pdf = hg_phase(cos_theta, g);
    return Frame::from_normal(wo).to_world(local);
}

/// A usable scattering sample (pbrt's `bs && bs->f && bs->pdf > 0 && bs->wi.z != 0`).
bool usable(bool ok, const BsdfSample& s) {
    return ok && !s.f.is_black() && s.pdf > 0 && s.wi.z != 0;
}

/// One evaluation context: the coating, the base and the slab at one point and wavelength set.
class LayeredWalk {
  public:
    LayeredWalk(DielectricLobe top, LayerBase base, float thickness, SampledSpectrum albedo,
                float g, int max_depth, int nsamples)
        : top_(top),
          base_(base),
          thick_(std::max(thickness, std::numeric_limits<float>::min())),
          albedo_(albedo),
          g_(g),
          max_depth_(max_depth),
          nsamples_(nsamples) {}

    SampledSpectrum f(Vec3f wo, Vec3f wi) const;
    float pdf(Vec3f wo, Vec3f wi) const;
    bool sample(Vec3f wo, float uc, float u0, float u1, BsdfSample& out) const;

  private:
    bool scattering() const { return !albedo_.is_black(); }
    // Transmission through the coating only (pbrt's BxDFReflTransFlags::Transmission), in the
    // radiance (camera) or importance (adjoint, for the light side) mode.
    bool coat_transmit(const Vec3f& w, WalkRandom& r, bool radiance, BsdfSample& s) const {
        const float uc = r(), u0 = r(), u1 = r();
        return usable(top_.sample(w, uc, u0, u1, radiance, false, true, s), s);
    }

    DielectricLobe top_;
    LayerBase base_;
    float thick_;
    SampledSpectrum albedo_;
    float g_;
    int max_depth_, nsamples_;
};

SampledSpectrum LayeredWalk::f(Vec3f wo, Vec3f wi) const {
    if (wo.z < 0) {  // two-sided: both faces carry the coating
        wo = -wo;
        wi = -wi;
    }
    // The base is opaque: nothing gets through the slab to the other side.
    if (wo.z * wi.z <= 0) return SampledSpectrum(0.0f);
    const float exit_z = thick_;  // the walk leaves towards wi through the coating
    SampledSpectrum f = SampledSpectrum(top_.f(wo, wi, true) * float(nsamples_));
    WalkRandom r(kTagF, wo, WalkRandom::bits(wi));
    for (int s = 0; s < nsamples_; ++s) {
        BsdfSample wos, wis;
        if (!coat_transmit(wo, r, true, wos)) continue;
        // The path from wi, traced in the adjoint mode, connects later walk vertices to wi.
        if (!coat_transmit(wi, r, false, wis)) continue;

        SampledSpectrum beta = wos.f * (std::abs(wos.wi.z) / wos.pdf);
        float z = thick_;
        Vec3f w = wos.wi;
        for (int depth = 0; depth < max_depth_; ++depth) {
            if (depth > 3 && beta.max_value() < 0.25f) {  // Russian roulette
                const float q = std::max(0.0f, 1 - beta.max_value());
                if (r() < q) break;
                beta *= 1 / (1 - q);
            }
            if (!scattering()) {
                z = (z == thick_) ? 0 : thick_;
                beta *= slab_tr(thick_, w);
            } else {
                const float dz = -std::log(1 - r()) * std::abs(w.z);  // σ_t = 1 along w
                const float zp = w.z > 0 ? z + dz : z - dz;
                if (zp == z) continue;
                if (0 < zp && zp < thick_) {
                    // Scattering inside: connect to wi along the presampled wis ...
                    float wt = 1;
                    if (!top_.specular()) wt = mis_power(wis.pdf, hg_phase(dot(-w, -wis.wi), g_));
                    f += beta * albedo_ * wis.f *
                         (hg_phase(dot(-w, -wis.wi), g_) * wt * slab_tr(zp - exit_z, wis.wi) /
                          wis.pdf);
                    // ... then continue along a phase-function sample.
                    const float v0 = r(), v1 = r();
                    float ps_pdf = 0;
                    const Vec3f ps_wi = sample_hg(-w, g_, v0, v1, ps_pdf);
                    if (!(ps_pdf > 0) || ps_wi.z == 0) continue;
                    beta *= albedo_;  // phase value / pdf = 1 for HG sampling
                    w = ps_wi;
                    z = zp;
                    if (((z < exit_z && w.z > 0) || (z > exit_z && w.z < 0)) && !top_.specular()) {
                        const float f_exit = top_.f(-w, wi, true);
                        if (f_exit != 0) {
                            // Density of the wis strategy at this direction (see below).
                            const float exit_pdf = top_.pdf(wi, -w, false, true);
                            const float wt2 = mis_power(ps_pdf, exit_pdf);
                            f += beta * (slab_tr(zp - exit_z, ps_wi) * f_exit * wt2);
                        }
                    }
                    continue;
                }
                z = std::clamp(zp, 0.0f, thick_);
            }

            BsdfSample bs;
            if (z == exit_z) {
                // Reflection back down off the underside of the coating.
                const float uc = r(), u0 = r(), u1 = r();
                if (!usable(top_.sample(-w, uc, u0, u1, true, true, false, bs), bs)) break;
                beta *= bs.f * (std::abs(bs.wi.z) / bs.pdf);
                w = bs.wi;
                continue;
            }
            // At the base: next-event connection along wis, then a base sample.
            if (!base_.specular()) {
                float wt = 1;
                if (!top_.specular()) wt = mis_power(wis.pdf, base_.pdf(-w, -wis.wi));
                f += beta * base_.f(-w, -wis.wi) * wis.f *
                     (std::abs(wis.wi.z) * wt * slab_tr(thick_, wis.wi) / wis.pdf);
            }
            const float u0 = r(), u1 = r();
            if (!usable(base_.sample(-w, u0, u1, bs), bs)) break;
            beta *= bs.f * (std::abs(bs.wi.z) / bs.pdf);
            w = bs.wi;
            if (!top_.specular()) {
                const float f_exit = top_.f(-w, wi, true);
                if (f_exit != 0) {
                    // MIS against the wis strategy needs wis's density of this inner direction,
                    // pdf(wi → −w). pbrt-v4 uses pdf(−w → wi), the reverse transmission, which
                    // differs (η², cosines): its f() is then biased against its own sample()
                    // (f ~10 % above the sampled albedo for a roughness-0.4 coat: 0.516 vs 0.468;
                    // mmp/pbrt-v4#187) and not reciprocal.
                    // Tessera takes the consistent density (the expectation of pbrt's sample()).
                    float wt = 1;
                    if (!base_.specular()) wt = mis_power(bs.pdf, top_.pdf(wi, -w, false, true));
                    f += beta * (slab_tr(thick_, bs.wi) * f_exit * wt);
                }
            }
        }
    }
    return f * (1.0f / float(nsamples_));
}

float LayeredWalk::pdf(Vec3f wo, Vec3f wi) const {
    if (wo.z < 0) {
        wo = -wo;
        wi = -wi;
    }
    float sum = 0;
    // Transmission through the opaque base has no density (pbrt's TT estimate is 0 here).
    if (wo.z * wi.z > 0) {
        sum += float(nsamples_) * top_.pdf(wo, wi, true, false);
        WalkRandom r(kTagPdf, wi, WalkRandom::bits(wo));
        for (int s = 0; s < nsamples_; ++s) {
            // Transmission–reflection–transmission: in through the coating, off the base, out.
            BsdfSample wos, wis;
            const bool in = coat_transmit(wo, r, true, wos);
            const bool out = coat_transmit(wi, r, false, wis);
            if (!in || !out) continue;
            if (top_.specular()) {
                sum += base_.pdf(-wos.wi, -wis.wi);
                continue;
            }
            BsdfSample rs;
            const float u0 = r(), u1 = r();
            if (!(base_.sample(-wos.wi, u0, u1, rs) && !rs.f.is_black() && rs.pdf > 0)) continue;
            if (base_.specular()) {
                sum += top_.pdf(-rs.wi, wi, true, true);
            } else {
                // Two estimates of the product of densities, combined by MIS.
                const float r_pdf = base_.pdf(-wos.wi, -wis.wi);
                sum += mis_power(wis.pdf, r_pdf) * r_pdf;
                const float t_pdf = top_.pdf(-rs.wi, wi, true, true);
                sum += mis_power(rs.pdf, t_pdf) * t_pdf;
            }
        }
    }
    return lerp(0.9f, kInv4Pi, sum / float(nsamples_));
}

bool LayeredWalk::sample(Vec3f wo, float uc, float u0, float u1, BsdfSample& out) const {
    const bool flip = wo.z < 0;
    if (flip) wo = -wo;
    BsdfSample bs;
    if (!usable(top_.sample(wo, uc, u0, u1, true, true, true, bs), bs)) return false;
    out.pdf_is_proportional = true;
    out.eta = 1;
    if (!bs.transmission) {  // reflected by the coating itself
        out.f = bs.f;
        out.wi = flip ? -bs.wi : bs.wi;
        out.pdf = bs.pdf;
        out.specular = bs.specular;
        out.transmission = false;
        return true;
    }
    Vec3f w = bs.wi;
    bool specular_path = bs.specular;
    const uint64_t ukey =
        mix64(mix64(std::bit_cast<uint32_t>(uc)) ^
              (std::bit_cast<uint32_t>(u0) | (uint64_t(std::bit_cast<uint32_t>(u1)) << 32)));
    WalkRandom r(kTagSample, wo, ukey);
    SampledSpectrum f = bs.f * std::abs(bs.wi.z);
    float pdf = bs.pdf;
    float z = thick_;
    for (int depth = 0; depth < max_depth_; ++depth) {
        const float rr_beta = f.max_value() / pdf;
        if (depth > 3 && rr_beta < 0.25f) {  // Russian roulette
            const float q = std::max(0.0f, 1 - rr_beta);
            if (r() < q) return false;
            pdf *= 1 - q;
        }
        if (w.z == 0) return false;
        if (scattering()) {
            const float dz = -std::log(1 - r()) * std::abs(w.z);
            const float zp = w.z > 0 ? z + dz : z - dz;
            if (zp == z) return false;
            if (0 < zp && zp < thick_) {
                const float v0 = r(), v1 = r();
                float ps_pdf = 0;
                const Vec3f ps_wi = sample_hg(-w, g_, v0, v1, ps_pdf);
                if (!(ps_pdf > 0) || ps_wi.z == 0) return false;
                f *= albedo_ * ps_pdf;
                pdf *= ps_pdf;
                specular_path = false;
                w = ps_wi;
                z = zp;
                continue;
            }
            z = std::clamp(zp, 0.0f, thick_);
        } else {
            z = (z == thick_) ? 0 : thick_;
            f *= slab_tr(thick_, w);
        }
        const float vc = r(), v0 = r(), v1 = r();
        const bool ok = z == 0 ? base_.sample(-w, v0, v1, bs)
                               : top_.sample(-w, vc, v0, v1, true, true, true, bs);
        if (!usable(ok, bs)) return false;
        f *= bs.f;
        pdf *= bs.pdf;
        specular_path = specular_path && bs.specular;
        w = bs.wi;
        if (bs.transmission) {  // out through the coating
            out.f = f;
            out.wi = flip ? -w : w;
            out.pdf = pdf;
            out.specular = specular_path;
            out.transmission = wo.z * w.z < 0;
            return pdf > 0 && !f.is_black();
        }
        f *= std::abs(bs.wi.z);
    }
    return false;
}

/// Wavelengths pdf() evaluates at (it is given none): 550 nm first, the rest a quarter of the
/// sampled range apart.
SampledWavelengths pdf_wavelengths() {
    SampledWavelengths wl;
    for (int i = 0; i < kSpectrumSamples; ++i) {
        float l = 550.0f + i * (kLambdaMax - kLambdaMin) / kSpectrumSamples;
        if (l > kLambdaMax) l -= kLambdaMax - kLambdaMin;
        wl.lambda[i] = l;
        wl.pdf[i] = 1 / (kLambdaMax - kLambdaMin);
    }
    return wl;
}

SampledSpectrum clamp01(SampledSpectrum s) {
    for (auto& v : s.v) v = std::clamp(v, 0.0f, 1.0f);
    return s;
}

bool constant_zero(const SpectrumTexturePtr& t) {
    const auto* c = dynamic_cast<const ConstantSpectrumTexture*>(t.get());
    return c && c->spectrum()->max_value() <= 0;
}

}  // namespace

LayeredMaterial::LayeredMaterial(SurfaceRoughness interface, SpectrumPtr eta, LayerSettings layer)
    : interface_(std::move(interface)),
      eta_(eta ? std::move(eta) : std::make_shared<ConstantSpectrum>(1.5f)),
      layer_(std::move(layer)) {
    if (constant_zero(layer_.albedo)) layer_.albedo = nullptr;
    layer_.g = std::clamp(layer_.g, -1.0f, 1.0f);
}

float LayeredMaterial::eta_at(float lambda) const {
    const float e = eta_->eval(lambda);
    return e != 0 ? e : 1.0f;
}

namespace {
LayeredWalk make_walk(const DielectricLobe& top, const LayerBase& base, const LayerSettings& l,
                      const SurfacePoint& sp, const SampledWavelengths& wl) {
    const SampledSpectrum a = l.albedo ? clamp01(l.albedo->eval(sp, wl)) : SampledSpectrum(0.0f);
    float thickness = l.thickness, g = l.g;
    if (l.thickness_texture) {
        thickness = eval_float_texture(*l.thickness_texture, sp);
        if (!(thickness > 0)) thickness = 0;
    }
    if (l.g_texture) {
        g = eval_float_texture(*l.g_texture, sp);
        g = std::isnan(g) ? 0.0f : std::clamp(g, -1.0f, 1.0f);
    }
    return LayeredWalk(top, base, thickness, a, g, l.max_depth, l.nsamples);
}
}  // namespace

SampledSpectrum LayeredMaterial::f(const SurfacePoint& sp, const Vec3f& wo_w, const Vec3f& wi_w,
                                   const SampledWavelengths& wl) const {
    const Frame fr = shading_frame(sp);
    const Vec3f wo = fr.to_local(wo_w);
    if (wo.z == 0) return SampledSpectrum(0.0f);
    const float eta = eta_at(wl.lambda[0]);
    return make_walk({eta, interface_.at(sp)}, base_at(sp, wl, eta), layer_, sp, wl)
        .f(wo, fr.to_local(wi_w));
}

float LayeredMaterial::pdf(const SurfacePoint& sp, const Vec3f& wo_w, const Vec3f& wi_w) const {
    const Frame fr = shading_frame(sp);
    const Vec3f wo = fr.to_local(wo_w);
    if (wo.z == 0) return 0;
    const SampledWavelengths wl = pdf_wavelengths();
    const float eta = eta_at(wl.lambda[0]);
    return make_walk({eta, interface_.at(sp)}, base_at(sp, wl, eta), layer_, sp, wl)
        .pdf(wo, fr.to_local(wi_w));
}

bool LayeredMaterial::sample(const SurfacePoint& sp, const Vec3f& wo_w, float uc, float u0,
                             float u1, SampledWavelengths& wl, BsdfSample& out) const {
    // Before anything can fail: every lobe depends on eta(λ0) (pbrt-v4 terminates in GetBxDF).
    if (dispersive()) wl.terminate_secondary();
    const Frame fr = shading_frame(sp);
    const Vec3f wo = fr.to_local(wo_w);
    if (wo.z == 0) return false;
    const float eta = eta_at(wl.lambda[0]);
    if (!make_walk({eta, interface_.at(sp)}, base_at(sp, wl, eta), layer_, sp, wl)
             .sample(wo, uc, u0, u1, out))
        return false;
    out.wi = normalize(fr.to_world(out.wi));
    return true;
}

CoatedDiffuseMaterial::CoatedDiffuseMaterial(SpectrumTexturePtr reflectance,
                                             SurfaceRoughness interface, SpectrumPtr eta,
                                             LayerSettings layer)
    : LayeredMaterial(std::move(interface), std::move(eta), std::move(layer)),
      reflectance_(std::move(reflectance)) {}

LayerBase CoatedDiffuseMaterial::base_at(const SurfacePoint& sp, const SampledWavelengths& wl,
                                         float) const {
    LayerBase b;
    b.r = clamp01(reflectance_->eval(sp, wl));
    return b;
}

SampledSpectrum CoatedDiffuseMaterial::albedo(const SurfacePoint& sp,
                                              const SampledWavelengths& wl) const {
    return clamp01(reflectance_->eval(sp, wl));
}

CoatedConductorMaterial::CoatedConductorMaterial(std::shared_ptr<const ConductorMaterial> base,
                                                 SurfaceRoughness interface, SpectrumPtr eta,
                                                 LayerSettings layer)
    : LayeredMaterial(std::move(interface), std::move(eta), std::move(layer)),
      base_(std::move(base)) {}

LayerBase CoatedConductorMaterial::base_at(const SurfacePoint& sp, const SampledWavelengths& wl,
                                           float eta_coat) const {
    LayerBase b;
    b.conductor = true;
    b.metal = base_->lobe(sp, wl);
    b.metal.eta *= 1 / eta_coat;
    b.metal.k *= 1 / eta_coat;
    return b;
}

bool CoatedConductorMaterial::is_specular() const {
    return interface_.smooth_everywhere() && base_->roughness().smooth_everywhere() &&
           clear_slab();
}

SampledSpectrum CoatedConductorMaterial::albedo(const SurfacePoint& sp,
                                                const SampledWavelengths& wl) const {
    return base_->albedo(sp, wl);
}

}  // namespace tessera
