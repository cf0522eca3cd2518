// Bump and normal mapping (pbrt-v4's "displacement" and "normalmap" material parameters): a
// Material wrapper that replaces the shading frame of the material it wraps at every hit, so
// every material type takes them without knowing about them.
#pragma once

#include <memory>

#include "materials/material.h"
#include "materials/texture.h"

namespace tessera {

class ImageSpectrumTexture;

/// Finite-difference step in u and in v of bump mapping where the hit has no footprint: as
/// pbrt-v4, the step is half the uv footprint of the ray differentials, ½(|∂u/∂x| + |∂u/∂y|)
/// (sp.dudx…, integrators/footprint.h), and this value only where that is 0.
inline constexpr float kBumpDelta = 0.0005f;

/// pbrt-v4's shading tangents (shading.dpdu, shading.dpdv) of a surface point, per
/// sp.tangents: dpdu and dpdv as they are (kSurface); t = ns × dpdu and s = t × ns, or the
/// coordinate system of ns when dpdu ∥ ns (kProjected, triangles with vertex normals: t has the
/// length of dpdu's part ⟂ ns, not of dpdv); dpdu and dpdv turned by pbrt's RotateFromTo(ng, ns),
/// two reflections through a coordinate axis, which takes ng to ns but is not the shortest
/// rotation (kRotated, bilinear patches with normals). pbrt rotates from the geometric normal
/// before it is turned to the side of ns; Tessera's ng is already turned, which differs only
/// where the vertex normals oppose the patch's orientation.
void shading_tangents(const SurfacePoint& sp, Vec3f& dpdu, Vec3f& dpdv);

/// pbrt-v4's BumpMap, then SetShadingGeometry: with d the displacement (a float texture) at sp,
/// d_u at sp moved by (δu, 0) in uv and δu·dpdu in space, d_v likewise (δu = ½(|∂u/∂x| +
/// |∂u/∂y|), δv alike, kBumpDelta where 0; dpdu/dpdv the shading tangents):
///   dpdu' = dpdu + (d_u − d)/δu · ns + d · dndu,  dpdv' = dpdv + (d_v − d)/δv · ns + d · dndv,
///   ns' = normalize(dpdu' × dpdv') turned to ng's side.
/// A constant d keeps its d·dndu term, as in pbrt (so it moves the normal on curved surfaces,
/// and only rounds it on flat ones). Returns sp with ns, dpdu, dpdv replaced (tangents becomes
/// kSurface; p, ng, uv, dndu, dndv kept); sp unchanged where dpdu' × dpdv' vanishes.
SurfacePoint bump_map(const SurfacePoint& sp, const SpectrumTexture& displacement);

/// pbrt-v4's NormalMap, then SetShadingGeometry: the tangent-space normal 2·rgb − 1 (rgb
/// looked up at uv, repeat-wrapped, bilinear, as the texture `map` is set up), normalised, in
/// the frame (x = normalize(dpdu), y = ns × x, z = ns) of the shading tangents, becomes ns'
/// (turned to ng's side); dpdu' = dpdu made ⟂ ns' (its length kept), dpdv' = ns' × dpdu'
/// scaled to |dpdv|. sp unchanged where the texel is (½, ½, ½) (no direction).
SurfacePoint normal_map(const SurfacePoint& sp, const ImageSpectrumTexture& map);

/// A material whose shading frame is replaced by a normal map or, without one, a bump map
/// (pbrt-v4 applies the normal map when a material has both). shading_point() applies the map;
/// f, pdf, sample and albedo forward to the wrapped material unchanged, so they expect a point
/// that shading_point() returned (integrators pass it). Immutable and thread-safe.
class BumpMaterial final : public Material {
  public:
    /// displacement: a float texture (read as eval_float_texture reads one), or nullptr;
    /// normal_map: linear RGB texels, or nullptr. At least one is given.
    BumpMaterial(MaterialPtr inner, SpectrumTexturePtr displacement,
                 std::shared_ptr<const ImageSpectrumTexture> normal_map);

    SurfacePoint shading_point(const SurfacePoint& sp, const Vec3f& wo) const override;
    bool maps_shading() const override { return true; }
    SampledSpectrum f(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                      const SampledWavelengths& wl) const override {
        return inner_->f(sp, wo, wi, wl);
    }
    float pdf(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi) const override {
        return inner_->pdf(sp, wo, wi);
    }
    bool sample(const SurfacePoint& sp, const Vec3f& wo, float uc, float u0, float u1,
                SampledWavelengths& wl, BsdfSample& out) const override {
        return inner_->sample(sp, wo, uc, u0, u1, wl, out);
    }
    bool is_specular() const override { return inner_->is_specular(); }
    SampledSpectrum albedo(const SurfacePoint& sp, const SampledWavelengths& wl) const override {
        return inner_->albedo(sp, wl);
    }
    std::string name() const override { return inner_->name(); }
    bool absorbs() const override { return inner_->absorbs(); }
    SampledSpectrum absorption(const SampledWavelengths& wl) const override {
        return inner_->absorption(wl);
    }

    const Material& inner() const { return *inner_; }
    const SpectrumTexturePtr& displacement() const { return displacement_; }
    bool has_normal_map() const { return normal_map_ != nullptr; }

  private:
    MaterialPtr inner_;
    SpectrumTexturePtr displacement_;
    std::shared_ptr<const ImageSpectrumTexture> normal_map_;
};

}  // namespace tessera
