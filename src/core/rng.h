// Counter-based random numbers: every value is a pure function of (seed, pixel, sample index,
// dimension), so any sample can be re-rendered alone and no RNG state is shared between threads.
#pragma once

#include <cstdint>

namespace tessera {

/// Named random dimensions (as Cycles names them) so that adding a decision in one place does
/// not reshuffle the numbers used by the others. Bounce-dependent decisions use
/// bounce_dim(depth, BounceDim).
enum class Dim : uint32_t {
    kFilmX = 0,
    kFilmY = 1,
    kWavelength = 2,
    kLensU = 3,
    kLensV = 4,
    kBounceBase = 16,
};
enum class BounceDim : uint32_t {
    kLightSelect = 0,
    kLightU = 1,
    kLightV = 2,
    kBsdfComponent = 3,
    kBsdfU = 4,
    kBsdfV = 5,
    kRussianRoulette = 6,
    kMedium = 7,
    kCount = 8,
};

/// splitmix64's finalizer: a bijective, well-mixing 64-bit hash.
constexpr uint64_t mix64(uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/// The random stream of one pixel sample. Cheap to construct; `get` is a pure function.
class SampleStream {
public:
    constexpr SampleStream(uint64_t seed, uint32_t x, uint32_t y, uint64_t sample)
        : key_(mix64(mix64(mix64(seed) ^ (uint64_t(x) | (uint64_t(y) << 32))) ^ sample)) {}

    /// Uniform in [0, 1), 24 bits of resolution (exactly representable as float).
    constexpr float get(uint32_t dim) const {
        return float(mix64(key_ ^ (uint64_t(dim) * 0xd6e8feb86659fd93ULL)) >> 40) * 0x1p-24f;
    }
    constexpr float get(Dim d) const { return get(uint32_t(d)); }
    constexpr float get(int depth, BounceDim d) const {
        return get(uint32_t(Dim::kBounceBase) + uint32_t(depth) * uint32_t(BounceDim::kCount) +
                   uint32_t(d));
    }
    constexpr uint64_t key() const { return key_; }

private:
    uint64_t key_;
};

}  // namespace tessera
