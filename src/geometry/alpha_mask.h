// Alpha cut-outs (pbrt-v4's shape parameter "alpha"): a float (constant or texture) evaluated at a
// hit decides whether rays see the hit, and at a point of an emitter whether it emits. Every
// random decision is a hash of the ray (or the point), never a sample, so renders stay bitwise
// reproducible. Immutable and thread-safe.
#pragma once

#include <functional>
#include <memory>

#include "geometry/shape.h"

namespace tessera {

/// The acceptance rule with α at a hit and a uniform u ∈ [0, 1): α ≥ 1 (or NaN, as pbrt-v4's
/// `a < 1` test) accepts, α ≤ 0 rejects, otherwise accept iff u < α (probability α).
inline bool alpha_accepts(float alpha, float u) {
    if (!(alpha < 1)) return true;
    if (alpha <= 0) return false;
    return u < alpha;
}

/// Uniform in [0, 1) (24 bits), a pure function of the bits of the ray (o, d) and the hit's t.
/// pbrt-v4 hashes (o, d) and restarts a rejected ray at the hit, so successive cut-outs along one
/// path decide independently; Embree does not restart the ray, so t stands in for the new origin.
float alpha_ray_hash(const Vec3f& o, const Vec3f& d, float t);
/// Uniform in [0, 1), a pure function of the bits of p (pbrt-v4's emission test hashes the point).
float alpha_point_hash(const Vec3f& p);

class AlphaMask {
  public:
    /// α at a surface point (uv and p of the shape's own parameterisation; instance space for
    /// shapes inside object instances). Must be thread-safe.
    using Texture = std::function<float(const SurfacePoint&)>;

    /// Constant α (any value; ≥ 1 is opaque, but the builder then attaches no mask at all).
    explicit AlphaMask(float constant) : constant_(constant) {}
    explicit AlphaMask(Texture texture) : texture_(std::move(texture)) {}

    bool is_constant() const { return !texture_; }
    /// The constant value (meaningful when is_constant()).
    float constant() const { return constant_; }
    /// α at sp.
    float eval(const SurfacePoint& sp) const { return texture_ ? texture_(sp) : constant_; }
    /// A constant α ≤ 0: no ray ever hits the surface (pbrt-v4's invisible emitters).
    bool cuts_everything() const { return is_constant() && constant_ <= 0; }

    /// Whether the ray (o, d) sees its hit at parameter t on the point sp (sp from the same ray).
    bool accepts_hit(const SurfacePoint& sp, const Vec3f& o, const Vec3f& d, float t) const {
        return accepts_hit(eval(sp), o, d, t);
    }
    /// The same with α already evaluated at the hit (hashes only where 0 < α < 1).
    static bool accepts_hit(float alpha, const Vec3f& o, const Vec3f& d, float t) {
        if (!(alpha < 1)) return true;
        if (alpha <= 0) return false;
        return alpha_ray_hash(o, d, t) < alpha;
    }
    /// Whether an emitter with this mask emits at sp (pbrt-v4's DiffuseAreaLight: masked where
    /// α ≤ 0, and with probability 1 − α by a hash of the point where 0 < α < 1).
    bool emits_at(const SurfacePoint& sp) const {
        return alpha_accepts(eval(sp), alpha_point_hash(sp.p));
    }

  private:
    float constant_ = 1;
    Texture texture_;
};
using AlphaMaskPtr = std::shared_ptr<const AlphaMask>;

}  // namespace tessera
