// Per-hit choice between two materials from a hash of the vertex (pbrt-v4's MixMaterial).
#include "materials/mix.h"

#include <algorithm>
#include <bit>

#include "core/rng.h"
#include "materials/microfacet.h"

namespace tessera {

namespace {
/// A deterministic identity of a component: a nested mix's salt, else a hash of its name
/// (FNV-1a). Only ancestors and descendants along one chain of choices need different salts.
uint64_t component_salt(const Material& m) {
    if (const auto* mix = dynamic_cast<const MixMaterial*>(&m)) return mix->salt();
    uint64_t h = 0xcbf29ce484222325ULL;
    for (const unsigned char c : m.name()) h = (h ^ c) * 0x100000001b3ULL;
    return h;
}

uint64_t pair_bits(float lo, float hi) {
    return uint64_t(std::bit_cast<uint32_t>(lo)) | (uint64_t(std::bit_cast<uint32_t>(hi)) << 32);
}
}  // namespace

MixMaterial::MixMaterial(MaterialPtr a, MaterialPtr b, SpectrumTexturePtr amount)
    : a_(std::move(a)),
      b_(std::move(b)),
      amount_(amount ? std::move(amount)
                     : std::make_shared<ConstantSpectrumTexture>(
                           std::make_shared<ConstantSpectrum>(0.5f))) {
    salt_ = mix64(mix64(component_salt(*a_)) ^ (component_salt(*b_) * 0x9e3779b97f4a7c15ULL));
}

float MixMaterial::amount(const SurfacePoint& sp) const { return eval_float_texture(*amount_, sp); }

float MixMaterial::hash_u(const SurfacePoint& sp, const Vec3f& wo) const {
    uint64_t h = mix64(salt_ ^ pair_bits(sp.p.x, sp.p.y));
    h = mix64(h ^ pair_bits(sp.p.z, wo.x));
    h = mix64(h ^ pair_bits(wo.y, wo.z));
    return float(h >> 40) * 0x1p-24f;
}

const Material& MixMaterial::choose(const SurfacePoint& sp, const Vec3f& wo) const {
    const float amt = amount(sp);
    if (amt <= 0) return *a_;
    if (amt >= 1) return *b_;
    return amt < hash_u(sp, wo) ? *a_ : *b_;
}

SampledSpectrum MixMaterial::albedo(const SurfacePoint& sp, const SampledWavelengths& wl) const {
    const float amt = amount(sp);
    if (amt <= 0) return a_->albedo(sp, wl);
    if (!(amt < 1)) return b_->albedo(sp, wl);  // NaN too, as choose() picks b then
    return a_->albedo(sp, wl) * (1 - amt) + b_->albedo(sp, wl) * amt;
}

}  // namespace tessera
