// Bump and normal mapping after pbrt-v4's BumpMap, NormalMap and SetShadingGeometry (the
// formulas restated in bump.h; the code is our own).
#include "materials/bump.h"

#include <cmath>
#include <stdexcept>

#include "core/transform.h"
#include "materials/microfacet.h"
#include "materials/textures.h"

namespace tessera {

namespace {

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
    // pbrt-v4's BumpMap: half the footprint's extent in u (and v), kBumpDelta where it is 0.
    float du = 0.5f * (std::abs(sp.dudx) + std::abs(sp.dudy));
    if (du == 0) du = kBumpDelta;
    float dv = 0.5f * (std::abs(sp.dvdx) + std::abs(sp.dvdy));
    if (dv == 0) dv = kBumpDelta;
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
