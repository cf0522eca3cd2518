// The anisotropic Trowbridge–Reitz (GGX) microfacet distribution in a local shading frame (z =
// shading normal): D, Smith masking Λ/G1/G, and visible-normal sampling (Heitz 2018).
#pragma once

#include "core/math.h"

namespace tessera {

class TrowbridgeReitz {
  public:
    /// alpha_x, alpha_y: roughness along the frame's s and t axes (α = √2 · RMS slope).
    TrowbridgeReitz(float alpha_x, float alpha_y) : ax_(alpha_x), ay_(alpha_y) {}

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

}  // namespace tessera
