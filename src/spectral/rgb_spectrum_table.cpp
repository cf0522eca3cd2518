// The embedded coefficient tables (the assembler's .incbin pulls in the generator's binary files,
// 9.4 MB each, into .rodata: nothing is read or fitted at start-up) and pbrt-v4's lookup.
#include "spectral/rgb_spectrum_table.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

// Sizes and checksums of the generated tables; including them here makes this file's
// preprocessed text change with the tables, so compiler caches never reuse a stale object.
#include "rgb_spectrum/aces2065-1.bin.inc"
#include "rgb_spectrum/dci-p3.bin.inc"
#include "rgb_spectrum/rec2020.bin.inc"
#include "rgb_spectrum/srgb.bin.inc"

#ifndef TESSERA_RGB_TABLE_DIR
#error "TESSERA_RGB_TABLE_DIR (the generated table directory) must be defined by the build"
#endif

// ELF assembler syntax (Linux, GCC/Clang). Each table is [sym, sym_end).
// clang-format off
#define TESSERA_EMBED_TABLE(sym, file)                                               \
    asm(".pushsection .rodata\n"                                                     \
        ".balign 64\n"                                                               \
        ".globl " #sym "\n.hidden " #sym "\n" #sym ":\n"                             \
        ".incbin \"" TESSERA_RGB_TABLE_DIR "/" file "\"\n"                           \
        ".globl " #sym "_end\n.hidden " #sym "_end\n" #sym "_end:\n"                 \
        ".popsection\n");                                                            \
    extern "C" __attribute__((visibility("hidden"))) const unsigned char sym[];      \
    extern "C" __attribute__((visibility("hidden"))) const unsigned char sym##_end[];
// clang-format on

TESSERA_EMBED_TABLE(tessera_rgb_table_srgb, "srgb.bin")
TESSERA_EMBED_TABLE(tessera_rgb_table_dci_p3, "dci-p3.bin")
TESSERA_EMBED_TABLE(tessera_rgb_table_rec2020, "rec2020.bin")
TESSERA_EMBED_TABLE(tessera_rgb_table_aces2065_1, "aces2065-1.bin")

namespace tessera {

namespace {

constexpr int kRes = RgbToSpectrumTable::kRes;
constexpr std::size_t kHeaderBytes = 16;

// pbrt-v4's Lerp as its default build computes it: (1 − t)·a + t·b with the first product fused.
inline float lerp_fused(float t, float a, float b) { return detail::fma_float(1 - t, a, t * b); }

// Checks the generator's header and the size; returns the float data after the header.
const float* checked_payload(const unsigned char* begin, const unsigned char* end,
                             unsigned long long expected_bytes, const char* name) {
    const std::size_t bytes = std::size_t(end - begin);
    const std::size_t want =
        kHeaderBytes + 4 * (std::size_t(kRes) + std::size_t(3) * kRes * kRes * kRes * 3);
    std::uint32_t res = 0;
    if (bytes >= kHeaderBytes) std::memcpy(&res, begin + 8, 4);
    if (bytes != expected_bytes || bytes != want || std::memcmp(begin, "TSRGB2S1", 8) != 0 ||
        res != std::uint32_t(kRes))
        throw std::logic_error(std::string("embedded RGB-to-spectrum table \"") + name +
                               "\" is malformed (" + std::to_string(bytes) + " bytes)");
    return reinterpret_cast<const float*>(begin + kHeaderBytes);
}

}  // namespace

const RgbToSpectrumTable* RgbToSpectrumTable::named(const char* name) {
    struct Entry {
        const char* name;
        RgbToSpectrumTable table;
    };
    auto make = [](const unsigned char* begin, const unsigned char* end, unsigned long long bytes,
                   const char* id) {
        const float* p = checked_payload(begin, end, bytes, id);
        return RgbToSpectrumTable(p, p + kRes);
    };
    static const Entry entries[] = {
        {"srgb", make(tessera_rgb_table_srgb, tessera_rgb_table_srgb_end, rgb_tables::k_srgb_bytes,
                      "srgb")},
        {"dci-p3", make(tessera_rgb_table_dci_p3, tessera_rgb_table_dci_p3_end,
                        rgb_tables::k_dci_p3_bytes, "dci-p3")},
        {"rec2020", make(tessera_rgb_table_rec2020, tessera_rgb_table_rec2020_end,
                         rgb_tables::k_rec2020_bytes, "rec2020")},
        {"aces2065-1", make(tessera_rgb_table_aces2065_1, tessera_rgb_table_aces2065_1_end,
                            rgb_tables::k_aces2065_1_bytes, "aces2065-1")},
    };
    for (const Entry& e : entries)
        if (std::strcmp(e.name, name) == 0) return &e.table;
    return nullptr;
}

SigmoidPolynomial RgbToSpectrumTable::operator()(const Vec3f& rgb) const {
    if (rgb.x == rgb.y && rgb.y == rgb.z)
        return {0, 0, (rgb.x - 0.5f) / std::sqrt(rgb.x * (1 - rgb.x))};

    // Largest component (on ties the later one, as pbrt-v4) and the other two relative to it,
    // in cell units.
    const int maxc = rgb.x > rgb.y ? (rgb.x > rgb.z ? 0 : 2) : (rgb.y > rgb.z ? 1 : 2);
    const float z = rgb[maxc];
    const float x = rgb[(maxc + 1) % 3] * (kRes - 1) / z;
    const float y = rgb[(maxc + 2) % 3] * (kRes - 1) / z;

    const int xi = std::min(int(x), kRes - 2), yi = std::min(int(y), kRes - 2);
    // zi: the last node below z, clamped to [0, kRes − 2] (pbrt's FindInterval).
    const int first_not_below = int(std::lower_bound(nodes_, nodes_ + kRes, z) - nodes_);
    const int zi = std::clamp(first_not_below - 1, 0, kRes - 2);
    const float dx = x - float(xi), dy = y - float(yi);
    const float dz = (z - nodes_[zi]) / (nodes_[zi + 1] - nodes_[zi]);

    auto at = [&](int ox, int oy, int oz, int c) {
        const std::size_t idx =
            ((std::size_t(maxc) * kRes + std::size_t(zi + oz)) * kRes + std::size_t(yi + oy)) *
                kRes +
            std::size_t(xi + ox);
        return coeffs_[3 * idx + std::size_t(c)];
    };
    float c[3];
    for (int i = 0; i < 3; ++i)
        c[i] = lerp_fused(dz,
                          lerp_fused(dy, lerp_fused(dx, at(0, 0, 0, i), at(1, 0, 0, i)),
                                     lerp_fused(dx, at(0, 1, 0, i), at(1, 1, 0, i))),
                          lerp_fused(dy, lerp_fused(dx, at(0, 0, 1, i), at(1, 0, 1, i)),
                                     lerp_fused(dx, at(0, 1, 1, i), at(1, 1, 1, i))));
    return {c[0], c[1], c[2]};
}

float SigmoidPolynomial::max_value() const {
    float r = std::max((*this)(360.0f), (*this)(830.0f));
    const float vertex = -c1 / (2 * c0);
    if (vertex >= 360.0f && vertex <= 830.0f) r = std::max(r, (*this)(vertex));
    return r;
}

}  // namespace tessera
