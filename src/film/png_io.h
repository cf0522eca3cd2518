// Tonemapped 8-bit sRGB previews (PNG through libpng; other formats OpenImageIO writes, through
// the lazily loaded module) of a film's region.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "film/film.h"

namespace tessera {

struct TonemapOptions {
    enum class Operator {
        kClamp,     ///< clamp to [0, 1]
        kReinhard,  ///< x / (1 + x) per channel
        kFilmic,    ///< Narkowicz's ACES fit x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14), clamped
    };
    float exposure = 0;  ///< stops: linear values are scaled by 2^exposure before the operator
    Operator op = Operator::kClamp;
};

/// Parses "clamp", "reinhard" or "filmic"; throws std::invalid_argument naming the value.
TonemapOptions::Operator parse_tonemap_operator(const std::string& name);

/// Display value in [0, 1] (before the sRGB transfer) of one linear channel value. Negative and
/// NaN inputs map to 0.
float tonemap(float linear, const TonemapOptions& options);

/// 8-bit sRGB-encoded RGB of film.region(), interleaved, row-major (3 bytes per pixel):
/// round(255 · srgb_encode(tonemap(2^exposure · linear sRGB))).
std::vector<uint8_t> tonemap_to_srgb8(const Film& film, const TonemapOptions& options);

/// Writes tonemap_to_srgb8 of film.region() as a region-sized RGB image (format from the
/// extension, normally .png), via path + ".tmp" and a rename. Throws std::runtime_error naming
/// the path.
void write_png(const std::string& path, const Film& film, const TonemapOptions& options = {});

}  // namespace tessera
