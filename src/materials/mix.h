// pbrt-v4 "mix": at each intersection one of two materials, chosen stochastically with the
// probability "amount" (a float texture, default 0.5) of taking the second one.
//
// pbrt parameters: "string materials" [ "a" "b" ] (two named materials, no "interface"),
// "float|texture amount".
#pragma once

#include <cstdint>

#include "materials/material.h"
#include "materials/texture.h"

namespace tessera {

/// pbrt-v4's MixMaterial::ChooseMaterial: amount ≤ 0 → a, amount ≥ 1 → b, otherwise
/// u = a hash of the point and of wo in [0, 1) and a when amount < u, else b (so b with
/// probability amount). The choice is a pure function of (sp.p, wo, amount(sp)): f(), pdf() and
/// sample() at the same vertex see the same material, so NEE and MIS stay consistent, and renders
/// stay reproducible. pbrt also hashes the two material pointers, which differ from run to run;
/// Tessera hashes a salt built from the structure of the mix instead (a nested mix gets another
/// salt than its parent, so their choices are independent).
class MixMaterial final : public Material {
  public:
    /// amount: a grey texture read as a float (nullptr → 0.5).
    MixMaterial(MaterialPtr a, MaterialPtr b, SpectrumTexturePtr amount);

    /// The material used at (sp, wo) (a nested mix is resolved further by its own calls).
    const Material& choose(const SurfacePoint& sp, const Vec3f& wo) const;

    /// The chosen material's (the choice depends on p, uv and wo only, which it keeps).
    SurfacePoint shading_point(const SurfacePoint& sp, const Vec3f& wo) const override {
        return choose(sp, wo).shading_point(sp, wo);
    }
    bool maps_shading() const override { return a_->maps_shading() || b_->maps_shading(); }
    SampledSpectrum f(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                      const SampledWavelengths& wl) const override {
        return choose(sp, wo).f(sp, wo, wi, wl);
    }
    float pdf(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi) const override {
        return choose(sp, wo).pdf(sp, wo, wi);
    }
    bool sample(const SurfacePoint& sp, const Vec3f& wo, float uc, float u0, float u1,
                SampledWavelengths& wl, BsdfSample& out) const override {
        return choose(sp, wo).sample(sp, wo, uc, u0, u1, wl, out);
    }
    /// Only when both are (the choice is per hit).
    bool is_specular() const override { return a_->is_specular() && b_->is_specular(); }
    /// albedo() gets no wo, so no choice can be made: the expectation of the choice,
    /// (1 − amount)·albedo(a) + amount·albedo(b), with amount clamped to [0, 1] (noise-free AOV).
    SampledSpectrum albedo(const SurfacePoint& sp, const SampledWavelengths& wl) const override;
    std::string name() const override { return "mix"; }
    /// absorption() gets no surface point either: a mix never tints what passes through it
    /// (Tessera's Beer–Lambert extension; pbrt-v4 has none).
    bool absorbs() const override { return false; }

    /// The texture's value at sp (unclamped, as the choice reads it).
    float amount(const SurfacePoint& sp) const;
    /// The hash value u ∈ [0, 1) (24 bits) that the choice compares amount with.
    float hash_u(const SurfacePoint& sp, const Vec3f& wo) const;
    /// What this mix contributes to the salt of a mix containing it.
    uint64_t salt() const { return salt_; }

  private:
    MaterialPtr a_, b_;
    SpectrumTexturePtr amount_;
    uint64_t salt_;
};

}  // namespace tessera
