// Lambertian reflection (pbrt-v4 "diffuse"): f = R/π on the side of wo, cosine-weighted sampling.
//
// pbrt parameters: "spectrum|rgb|texture reflectance" (default 0.5); values are clamped to [0, 1]
// per wavelength as pbrt-v4 does.
#pragma once

#include "materials/material.h"
#include "materials/texture.h"

namespace tessera {

class DiffuseMaterial final : public Material {
public:
    explicit DiffuseMaterial(SpectrumTexturePtr reflectance) : r_(std::move(reflectance)) {}
    SampledSpectrum f(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                      const SampledWavelengths& wl) const override;
    float pdf(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi) const override;
    bool sample(const SurfacePoint& sp, const Vec3f& wo, float uc, float u0, float u1,
                SampledWavelengths& wl, BsdfSample& out) const override;
    SampledSpectrum albedo(const SurfacePoint& sp, const SampledWavelengths& wl) const override;
    std::string name() const override { return "diffuse"; }
    bool uses_tangents() const override { return false; }  // frame from the normal alone

private:
    SpectrumTexturePtr r_;
};

/// Cosine-weighted direction about +z from a concentric disk sample; pdf = cos θ / π.
Vec3f sample_cosine_hemisphere(float u0, float u1);

}  // namespace tessera
