// Trowbridge–Reitz evaluation and Heitz's (2018) visible-normal sampling: stretch the view
// direction to the α = 1 configuration, sample the projected hemisphere there, unstretch.
#include "materials/microfacet.h"

namespace tessera {

float TrowbridgeReitz::D(const Vec3f& wm) const {
    const float cos2 = sqr(wm.z);
    if (cos2 <= 0) return 0;
    const float sin2 = std::max(0.0f, 1 - cos2);
    const float tan2 = sin2 / cos2;
    if (std::isinf(tan2)) return 0;
    const float cos4 = sqr(cos2);
    // cos²φ/αx² + sin²φ/αy², written with the unnormalised x, y so that φ is not needed.
    const float e = sin2 > 0 ? (sqr(wm.x / ax_) + sqr(wm.y / ay_)) / sin2 * tan2 : 0;
    return 1 / (kPi * ax_ * ay_ * cos4 * sqr(1 + e));
}

float TrowbridgeReitz::lambda(const Vec3f& w) const {
    const float cos2 = sqr(w.z);
    if (cos2 <= 0) return kInfinity;
    // α² tan²θ with the direction-dependent α of the anisotropic distribution.
    const float a2t2 = (sqr(ax_ * w.x) + sqr(ay_ * w.y)) / cos2;
    if (std::isinf(a2t2)) return kInfinity;
    return (std::sqrt(1 + a2t2) - 1) / 2;
}

float TrowbridgeReitz::D_visible(const Vec3f& w, const Vec3f& wm) const {
    if (w.z == 0) return 0;
    return G1(w) / std::abs(w.z) * D(wm) * std::abs(dot(w, wm));
}

Vec3f TrowbridgeReitz::sample_wm(const Vec3f& w, float u0, float u1) const {
    Vec3f wh = normalize(Vec3f{ax_ * w.x, ay_ * w.y, w.z});
    if (wh.z < 0) wh = -wh;
    const Vec3f t1 = wh.z < 0.99999f ? normalize(cross(Vec3f{0, 0, 1}, wh)) : Vec3f{1, 0, 0};
    const Vec3f t2 = cross(wh, t1);
    // Uniform disk point, then squash its far half onto the projected hemisphere's outline.
    const float r = std::sqrt(u0), phi = 2 * kPi * u1;
    float px = r * std::cos(phi), py = r * std::sin(phi);
    const float h = std::sqrt(std::max(0.0f, 1 - sqr(px)));
    py = lerp((1 + wh.z) / 2, h, py);
    const float pz = safe_sqrt(1 - sqr(px) - sqr(py));
    const Vec3f nh = t1 * px + t2 * py + wh * pz;
    return normalize(Vec3f{ax_ * nh.x, ay_ * nh.y, std::max(1e-6f, nh.z)});
}

namespace {
/// The wavelengths float textures are read at (all 550 nm; a grey texture is the same at any).
const SampledWavelengths kFloatTextureWavelengths = [] {
    SampledWavelengths wl;
    wl.lambda.fill(550.0f);
    wl.pdf.fill(1.0f);
    return wl;
}();

bool constant_texture(const SpectrumTexturePtr& t) {
    const auto* c = dynamic_cast<const ConstantSpectrumTexture*>(t.get());
    return c && c->spectrum()->is_constant();
}
}  // namespace

float eval_float_texture(const SpectrumTexture& t, const SurfacePoint& sp) {
    return t.eval(sp, kFloatTextureWavelengths)[0];
}

SurfaceRoughness::SurfaceRoughness(SpectrumTexturePtr u, SpectrumTexturePtr v, bool remap)
    : u_(std::move(u)), v_(std::move(v)), remap_(remap) {
    if (constant_texture(u_) && constant_texture(v_)) {
        constant_ = textured_at(SurfacePoint{});
        u_ = v_ = nullptr;
    }
}

float SurfaceRoughness::alpha(const SpectrumTexture& t, const SurfacePoint& sp) const {
    float r = eval_float_texture(t, sp);
    if (!(r > 0)) r = 0;
    return remap_ ? TrowbridgeReitz::roughness_to_alpha(r) : r;
}

TrowbridgeReitz SurfaceRoughness::textured_at(const SurfacePoint& sp) const {
    const float ax = alpha(*u_, sp);
    return {ax, u_ == v_ ? ax : alpha(*v_, sp)};
}

}  // namespace tessera
