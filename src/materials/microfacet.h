// The anisotropic Trowbridge–Reitz (GGX) microfacet distribution in a local shading frame (z =
// shading normal): D, Smith masking Λ/G1/G, and visible-normal sampling (Heitz 2018); and a
// material's roughness, constant or from float textures evaluated per hit (SurfaceRoughness).
#pragma once

#include "core/math.h"
#include "materials/texture.h"

namespace tessera {

class TrowbridgeReitz {
  public:
    /// alpha_x, alpha_y: roughness along the frame's s and t axes (α = √2 · RMS slope). As
    /// pbrt-v4: unless both are effectively smooth, neither is below 10⁻⁴ (D would divide by a
    /// zero α when one axis of a rough lobe is 0, e.g. a textured uroughness that is 0 there).
    TrowbridgeReitz(float alpha_x, float alpha_y) : ax_(alpha_x), ay_(alpha_y) {
        if (!effectively_smooth()) {
            ax_ = std::max(ax_, 1e-4f);
            ay_ = std::max(ay_, 1e-4f);
        }
    }

    /// pbrt-v4's roughness → α mapping used when "remaproughness" is true: α = √roughness.
    static float roughness_to_alpha(float roughness) {
        return std::sqrt(std::max(0.0f, roughness));
    }

    /// Below α = 10⁻³ the lobe is treated as a delta (pbrt-v4's threshold): sharper lobes lose
    /// float precision and are indistinguishable from a mirror.
    bool effectively_smooth() const { return std::max(ax_, ay_) < 1e-3f; }

    /// Normal distribution D(wm) per unit solid angle of wm, normalised so that
    /// ∫ D(wm) cos θm dωm = 1 over the upper hemisphere. wm unit, local frame.
    float D(const Vec3f& wm) const;
    /// Smith Λ(w); w unit, local frame (either hemisphere).
    float lambda(const Vec3f& w) const;
    float G1(const Vec3f& w) const { return 1 / (1 + lambda(w)); }
    /// Height-correlated masking–shadowing G(wo, wi) = 1 / (1 + Λ(wo) + Λ(wi)).
    float G(const Vec3f& wo, const Vec3f& wi) const { return 1 / (1 + lambda(wo) + lambda(wi)); }
    /// Distribution of normals visible from w: G1(w)/|cos θ_w| · D(wm) · |w·wm| (solid angle).
    float D_visible(const Vec3f& w, const Vec3f& wm) const;
    /// Density of sample_wm(w, ·) per unit solid angle of wm (equals D_visible).
    float pdf(const Vec3f& w, const Vec3f& wm) const { return D_visible(w, wm); }
    /// A microfacet normal visible from w (local frame, either hemisphere), always with z > 0,
    /// drawn with density pdf(w, wm) from uniforms u0, u1 ∈ [0, 1).
    Vec3f sample_wm(const Vec3f& w, float u0, float u1) const;

    float alpha_x() const { return ax_; }
    float alpha_y() const { return ay_; }

  private:
    float ax_, ay_;
};

/// A float texture's value at sp: Tessera's float textures are grey spectrum textures, read at
/// 550 nm (fixed, so f(), pdf() and sample() — pdf() gets no wavelengths — see the same value).
float eval_float_texture(const SpectrumTexture& t, const SurfacePoint& sp);

/// The distribution of a material's microfacet lobe: constant (roughness given as values: built
/// once by the factory, what at() returns unchanged), or pbrt-v4's textured roughness — a float
/// texture per axis, evaluated at each hit and mapped to α there (√r with remaproughness, r
/// otherwise; negative or NaN values count as 0), so "effectively smooth" is decided per hit.
class SurfaceRoughness {
  public:
    /// Constant roughness (implicit: a TrowbridgeReitz is a constant SurfaceRoughness).
    SurfaceRoughness(TrowbridgeReitz d) : constant_(d) {}  // NOLINT(google-explicit-constructor)
    /// Textured roughness along s (u) and t (v); the same texture for both is evaluated once.
    /// Constant textures (a ConstantSpectrumTexture of a constant spectrum) fold into a constant
    /// distribution, bit-identical to the value form.
    SurfaceRoughness(SpectrumTexturePtr u, SpectrumTexturePtr v, bool remap);

    /// The distribution at sp.
    TrowbridgeReitz at(const SurfacePoint& sp) const {
        if (!u_) return constant_;
        return textured_at(sp);
    }
    /// True when the roughness varies over the surface (textured, not folded).
    bool textured() const { return u_ != nullptr; }
    /// Smooth at every point: constant and effectively smooth (a textured roughness may be
    /// smooth at some hits only, so it never is).
    bool smooth_everywhere() const { return !u_ && constant_.effectively_smooth(); }
    /// The constant distribution (meaningful when !textured()).
    const TrowbridgeReitz& constant() const { return constant_; }

  private:
    TrowbridgeReitz textured_at(const SurfacePoint& sp) const;
    float alpha(const SpectrumTexture& t, const SurfacePoint& sp) const;

    TrowbridgeReitz constant_{0, 0};
    SpectrumTexturePtr u_, v_;  // both set ⇔ textured
    bool remap_ = true;
};

}  // namespace tessera
