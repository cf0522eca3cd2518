// The hashes behind alpha cut-outs: splitmix64 over the float bits of the ray or the point.
#include "geometry/alpha_mask.h"

#include <bit>
#include <cstdint>

#include "core/rng.h"

namespace tessera {

namespace {
uint64_t pair_bits(float lo, float hi) {
    return uint64_t(std::bit_cast<uint32_t>(lo)) | (uint64_t(std::bit_cast<uint32_t>(hi)) << 32);
}
float to_unit(uint64_t h) { return float(h >> 40) * 0x1p-24f; }

// Distinct salts keep the ray test and the emission test independent of each other and of the
// material mix's hash.
constexpr uint64_t kRaySalt = 0x61c8864680b583ebULL;
constexpr uint64_t kPointSalt = 0x2545f4914f6cdd1dULL;
}  // namespace

float alpha_ray_hash(const Vec3f& o, const Vec3f& d, float t) {
    uint64_t h = mix64(kRaySalt ^ pair_bits(o.x, o.y));
    h = mix64(h ^ pair_bits(o.z, d.x));
    h = mix64(h ^ pair_bits(d.y, d.z));
    h = mix64(h ^ uint64_t(std::bit_cast<uint32_t>(t)));
    return to_unit(h);
}

float alpha_point_hash(const Vec3f& p) {
    uint64_t h = mix64(kPointSalt ^ pair_bits(p.x, p.y));
    h = mix64(h ^ uint64_t(std::bit_cast<uint32_t>(p.z)));
    return to_unit(h);
}

}  // namespace tessera
