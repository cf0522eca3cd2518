// FNV-1a (64-bit) over byte strings: the scene hash of a render's input files and `tessera
// hash`'s image hash. Not cryptographic; it tells two inputs apart, it does not authenticate them.
#pragma once

#include <cstdint>
#include <string>

namespace tessera {

/// Continues the FNV-1a hash h over bytes (start with the default for a fresh hash).
inline uint64_t fnv1a(const std::string& bytes, uint64_t h = 1469598103934665603ULL) {
    for (unsigned char c : bytes) {
        h ^= c;
        h *= 1099511628211ULL;
    }
    return h;
}

}  // namespace tessera
