// Light interface and the lights of the foundation: point and diffuse area lights. Radiometric
// values follow pbrt-v4: emission spectra are normalised to unit luminance (Σȳ·S) before
// `scale`/`power` apply (see shared/PBRT_SEMANTICS.md § a). Immutable and thread-safe.
#pragma once

#include <memory>
#include <string>

#include "geometry/alpha_mask.h"
#include "geometry/shape.h"
#include "spectral/spectrum.h"

namespace tessera {

struct LightSample {
    SampledSpectrum L;  ///< incident radiance along -wi at ref (delta lights: I/d², W·m⁻²·nm⁻¹)
    Vec3f wi;           ///< unit direction from ref towards the light
    Vec3f p_light;      ///< point on the light (for the shadow ray)
    float pdf = 0;      ///< solid-angle pdf at ref; 1 for delta lights
    bool delta = false;
    bool at_infinity = false;  ///< distant light: the shadow ray is unbounded (p_light unused)
};


class Light {
public:
    virtual ~Light() = default;
    /// Samples incident light at ref. Returns false when the sample carries nothing.
    virtual bool sample_li(const Vec3f& ref, float u0, float u1, const SampledWavelengths& wl,
                           LightSample& out) const = 0;
    /// Solid-angle pdf at ref of sample_li producing the point `on` (0 for delta lights).
    virtual float pdf_li(const Vec3f&, const SurfacePoint&) const { return 0; }
    virtual bool is_delta() const = 0;
    /// Relative emitted power, used to choose lights proportionally (any common units).
    virtual float power() const = 0;
    virtual std::string name() const = 0;
};
using LightPtr = std::shared_ptr<const Light>;

/// Isotropic point light: I(λ) = scale·S(λ)/Σȳ·S (power Φ: scale ·= Φ/4π, applied by the builder).
class PointLight final : public Light {
public:
    /// intensity: the final I(λ) in W·sr⁻¹·nm⁻¹ (already normalised and scaled).
    PointLight(const Vec3f& position, SpectrumPtr intensity);
    bool sample_li(const Vec3f& ref, float u0, float u1, const SampledWavelengths& wl,
                   LightSample& out) const override;
    bool is_delta() const override { return true; }
    float power() const override;
    std::string name() const override { return "point"; }
    const Vec3f& position() const { return p_; }

private:
    Vec3f p_;
    SpectrumPtr intensity_;
};

/// pbrt-v4 "spot": I(λ)·smoothstep falloff between cosfalloffend (full intensity inside
/// coneangle − conedelta) and the cone edge; position `from`, axis towards `to`.
class SpotLight final : public Light {
public:
    SpotLight(const Vec3f& position, const Vec3f& axis, SpectrumPtr intensity, float cone_angle_deg,
              float cone_delta_deg);
    bool sample_li(const Vec3f& ref, float u0, float u1, const SampledWavelengths& wl,
                   LightSample& out) const override;
    bool is_delta() const override { return true; }
    float power() const override;
    std::string name() const override { return "spot"; }
    /// Angular falloff for a unit direction w leaving the light (1 inside the inner cone).
    float falloff(const Vec3f& w) const;

private:
    Vec3f p_, axis_;
    SpectrumPtr intensity_;
    float cos_falloff_start_, cos_falloff_end_;
};

/// pbrt-v4 "distant": irradiance E(λ) on a surface facing the light, arriving along `dir`
/// (unit, the direction the light travels). Needs the scene radius for its power estimate.
class DistantLight final : public Light {
public:
    DistantLight(const Vec3f& dir, SpectrumPtr irradiance, float scene_radius);
    bool sample_li(const Vec3f& ref, float u0, float u1, const SampledWavelengths& wl,
                   LightSample& out) const override;
    bool is_delta() const override { return true; }
    float power() const override;
    std::string name() const override { return "distant"; }

private:
    Vec3f dir_;
    SpectrumPtr irradiance_;
    float scene_radius_;
};

/// Diffuse area light on one shape (pbrt-v4 makes one per triangle of an emissive mesh).
/// One-sided (emits on the side of the shape's geometric normal) unless two_sided.
/// On an alpha-masked shape (pbrt-v4): no emission where the mask cuts the point out (α ≤ 0, or
/// with probability 1 − α by a hash of the point), so light samples there carry nothing; power
/// ignores the mask. A constant α ≤ 0 instead makes an invisible emitter: rays never hit it, so
/// it emits everywhere and its samples are flagged delta (light sampling alone, no MIS).
class DiffuseAreaLight final : public Light {
public:
    /// radiance: the final Le(λ) in W·m⁻²·sr⁻¹·nm⁻¹. alpha: the shape's mask (nullptr: opaque).
    DiffuseAreaLight(const Shape* shape, SpectrumPtr radiance, bool two_sided,
                     AlphaMaskPtr alpha = nullptr);
    /// Emitted radiance at sp towards direction w (unit, pointing away from the light).
    SampledSpectrum L(const SurfacePoint& sp, const Vec3f& w, const SampledWavelengths& wl) const;
    bool sample_li(const Vec3f& ref, float u0, float u1, const SampledWavelengths& wl,
                   LightSample& out) const override;
    float pdf_li(const Vec3f& ref, const SurfacePoint& on) const override;
    bool is_delta() const override { return invisible_; }
    float power() const override;
    std::string name() const override { return "diffuse area"; }

private:
    const Shape* shape_;
    SpectrumPtr radiance_;
    bool two_sided_;
    AlphaMaskPtr alpha_;      ///< nullptr when opaque or invisible
    bool invisible_ = false;  ///< constant α ≤ 0
};

/// Mean of a spectrum over [kLambdaMin, kLambdaMax] at 1 nm (for power estimates).
float spectrum_mean(const Spectrum& s);

}  // namespace tessera

namespace tessera {

/// Lights seen by rays that escape the scene (pbrt-v4 "infinite"). The uniform one is never
/// sampled by NEE in the path integrator (pbrt-v4's allowIncompletePDF), only found by BSDF rays.
class InfiniteLight {
public:
    virtual ~InfiniteLight() = default;
    /// Radiance arriving along -w (w: unit direction of the escaping ray).
    virtual SampledSpectrum Le(const Vec3f& w, const SampledWavelengths& wl) const = 0;
    /// The same light as NEE samples it (nullptr: never sampled, e.g. the uniform one), and its
    /// solid-angle pdf for direction w — for the MIS weight of an escaping BSDF ray.
    virtual const Light* sampled_light() const { return nullptr; }
    virtual float pdf_direction(const Vec3f&) const { return 0; }
};

class UniformInfiniteLight final : public InfiniteLight {
public:
    explicit UniformInfiniteLight(SpectrumPtr radiance) : radiance_(std::move(radiance)) {}
    SampledSpectrum Le(const Vec3f&, const SampledWavelengths& wl) const override {
        return radiance_->sample(wl);
    }

private:
    SpectrumPtr radiance_;
};

}  // namespace tessera
