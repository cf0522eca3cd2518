// Bump and normal mapping after pbrt-v4's BumpMap, NormalMap and SetShadingGeometry (the
// formulas restated in bump.h; the code is our own).
#include "materials/bump.h"

#include <stdexcept>

#include "materials/microfacet.h"
#include "materials/textures.h"

namespace tessera {

namespace {

/// Householder reflection of x through the plane ⟂ w (w ≠ 0).
Vec3f reflect_through(const Vec3f& x, const Vec3f& w) {
    return x - w * (2 * dot(w, x) / dot(w, w));
}

/// pbrt-v4's RotateFromTo(from, to) applied to x: the reflection that swaps `from` with a
/// coordinate axis r, then the one that swaps r with `to` (Möller & Hughes 1999). r is the
/// first of x, y along which both unit vectors have a component below 0.72 in magnitude, else z.
Vec3f rotate_from_to(const Vec3f& from, const Vec3f& to, const Vec3f& x) {
    Vec3f r{0, 0, 1};
    if (std::abs(from.x) < 0.72f && std::abs(to.x) < 0.72f)
        r = {1, 0, 0};
    else if (std::abs(from.y) < 0.72f && std::abs(to.y) < 0.72f)
        r = {0, 1, 0};
    const Vec3f a = r - from, b = r - to;
    Vec3f y = x;
    if (dot(a, a) > 0) y = reflect_through(y, a);
    if (dot(b, b) > 0) y = reflect_through(y, b);
    return y;
}

/// sp with the shading geometry pbrt's SetShadingGeometry(ns, dpdu, dpdv, …, false) leaves:
/// the normal turned to the geometric normal's side.
SurfacePoint with_shading(const SurfacePoint& sp, const Vec3f& ns, const Vec3f& dpdu,
                          const Vec3f& dpdv) {
    SurfacePoint out = sp;
    out.ns = face_forward(ns, sp.ng);
    out.dpdu = dpdu;
    out.dpdv = dpdv;
    out.tangents = ShadingTangents::kSurface;
    return out;
}

bool usable(const Vec3f& v) {
    const float l2 = length_squared(v);
    return l2 > 0 && std::isfinite(l2);
}

}  // namespace

void shading_tangents(const SurfacePoint& sp, Vec3f& dpdu, Vec3f& dpdv) {
    switch (sp.tangents) {
        case ShadingTangents::kSurface:
            dpdu = sp.dpdu;
            dpdv = sp.dpdv;
            return;
        case ShadingTangents::kProjected: {
            const Vec3f t = cross(sp.ns, sp.dpdu);
            if (length_squared(t) > 0) {
                dpdu = cross(t, sp.ns);
                dpdv = t;
            } else {
                const Frame f = Frame::from_normal(sp.ns);
                dpdu = f.s;
                dpdv = f.t;
            }
            return;
        }
        case ShadingTangents::kRotated:
            dpdu = rotate_from_to(sp.ng, sp.ns, sp.dpdu);
            dpdv = rotate_from_to(sp.ng, sp.ns, sp.dpdv);
            return;
    }
}

SurfacePoint bump_map(const SurfacePoint& sp, const SpectrumTexture& displacement) {
    Vec3f dpdu, dpdv;
    shading_tangents(sp, dpdu, dpdv);
    constexpr float du = kBumpDelta, dv = kBumpDelta;
    SurfacePoint shifted = sp;
    shifted.p = sp.p + dpdu * du;
    shifted.uv = sp.uv + Vec2f{du, 0};
    const float d_u = eval_float_texture(displacement, shifted);
    shifted.p = sp.p + dpdv * dv;
    shifted.uv = sp.uv + Vec2f{0, dv};
    const float d_v = eval_float_texture(displacement, shifted);
    const float d = eval_float_texture(displacement, sp);
    const Vec3f bu = dpdu + sp.ns * ((d_u - d) / du) + sp.dndu * d;
    const Vec3f bv = dpdv + sp.ns * ((d_v - d) / dv) + sp.dndv * d;
    const Vec3f n = cross(bu, bv);
    if (!usable(n)) return sp;
    return with_shading(sp, normalize(n), bu, bv);
}

SurfacePoint normal_map(const SurfacePoint& sp, const ImageSpectrumTexture& map) {
    Vec3f dpdu, dpdv;
    shading_tangents(sp, dpdu, dpdv);
    const Vec3f c = map.rgb(sp.uv);
    const Vec3f local = c * 2.0f - Vec3f{1, 1, 1};
    if (!usable(local) || !usable(dpdu)) return sp;
    // pbrt's Frame::FromXZ(normalize(dpdu), ns): y = ns × x (dpdu is ⟂ ns for every kind of
    // shading tangents, so the frame is orthonormal).
    const Vec3f x = normalize(dpdu), z = sp.ns, y = cross(z, x);
    const Vec3f t = normalize(local);
    const Vec3f n = normalize(x * t.x + y * t.y + z * t.z);
    const float ulen = length(dpdu), vlen = length(dpdv);
    const Vec3f gs = dpdu - n * dot(dpdu, n);  // Gram–Schmidt against the new normal
    if (!usable(gs)) return sp;
    const Vec3f nu = normalize(gs) * ulen;
    const Vec3f cv = cross(n, nu);
    if (!usable(cv)) return sp;
    const Vec3f nv = normalize(cv) * vlen;
    // pbrt then takes normalize(dpdu' × dpdv') as the shading normal, which is n again.
    const Vec3f nn = cross(nu, nv);
    if (!usable(nn)) return sp;
    return with_shading(sp, normalize(nn), nu, nv);
}

BumpMaterial::BumpMaterial(MaterialPtr inner, SpectrumTexturePtr displacement,
                           std::shared_ptr<const ImageSpectrumTexture> normal_map)
    : inner_(std::move(inner)),
      displacement_(std::move(displacement)),
      normal_map_(std::move(normal_map)) {
    if (!inner_) throw std::invalid_argument("BumpMaterial: no material to wrap");
    if (!displacement_ && !normal_map_)
        throw std::invalid_argument("BumpMaterial: neither a displacement nor a normal map");
}

SurfacePoint BumpMaterial::shading_point(const SurfacePoint& sp, const Vec3f& wo) const {
    const SurfacePoint mapped =
        normal_map_ ? normal_map(sp, *normal_map_) : bump_map(sp, *displacement_);
    return inner_->shading_point(mapped, wo);
}

}  // namespace tessera
