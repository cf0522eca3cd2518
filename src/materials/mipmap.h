// pbrt-v4's MIPMap for RGB image textures: the image resampled up to powers of two (separable
// Lanczos-windowed sinc, 4 taps), then 2×2 box-filtered levels down to 1×1; lookups filtered
// over a texture-space footprint (point, bilinear, trilinear or EWA, pbrt-v4's FilterFunction).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/math.h"

namespace tessera {

enum class WrapMode { kRepeat, kBlack, kClamp };
/// "repeat" | "black" | "clamp" (pbrt-v4's names); nullopt otherwise.
std::optional<WrapMode> parse_wrap_mode(const std::string& s);

/// pbrt-v4's MIP filter functions ("filter" of imagemap textures; pbrt-v4's default there is
/// bilinear, its MIPMapFilterOptions default EWA).
enum class MipFilter { kPoint, kBilinear, kTrilinear, kEwa };
/// "point" | "bilinear" | "trilinear" | "ewa"; nullopt otherwise.
std::optional<MipFilter> parse_mip_filter(const std::string& s);

/// One level: linear RGB, row-major, row 0 the image's top row.
struct MipLevel {
    int width = 0, height = 0;
    std::vector<float> rgb;  ///< 3 floats per texel
};

/// pbrt-v4's windowed sinc resampling weights (Image::ResampleWeights) for enlarging a row of
/// old_res texels to new_res ≥ old_res: output texel i takes source texels first + 0..3.
struct ResampleWeight {
    int first = 0;
    float w[4] = {0, 0, 0, 0};
};
std::vector<ResampleWeight> resample_weights(int old_res, int new_res);

/// pbrt-v4's EWA weight table, MIPFilterLUT[i] = e^(−2 r²) − e^(−2) at r² = i / 127.
float ewa_weight(int index);
inline constexpr int kEwaLutSize = 128;

class RgbMipMap {
public:
    /// Builds the pyramid from a w×h image (3 floats per texel): pbrt-v4's GeneratePyramid;
    /// `pyramid` false keeps the image alone as level 0 (lookups that never leave level 0).
    /// `store`, when given, is applied to every texel of every level once all are computed
    /// from the unrounded ones (pbrt-v4 stores its levels in the file's pixel format).
    /// Throws std::invalid_argument on an empty or malformed image.
    RgbMipMap(int width, int height, const std::vector<float>& rgb, WrapMode wrap,
              bool pyramid = true, const std::function<float(float)>& store = {});

    int levels() const { return int(levels_.size()); }
    const MipLevel& level(int i) const { return levels_[size_t(i)]; }
    WrapMode wrap() const { return wrap_; }

    /// Texel (x, y) of a level after wrapping (black outside under kBlack).
    Vec3f texel(int level, int x, int y) const;
    /// pbrt-v4's Image::Bilerp at continuous st ∈ [0,1]² (texel centres at half-integers).
    Vec3f bilerp(int level, float s, float t) const;
    /// pbrt-v4's MIPMap::Filter: st and the footprint's two axes (∂st/∂x, ∂st/∂y).
    Vec3f filter(MipFilter f, float max_anisotropy, float s, float t, float dsdx, float dtdx,
                 float dsdy, float dtdy) const;
    /// The continuous level pbrt-v4's non-EWA filters select for a footprint:
    /// levels − 1 + log2(max(2·max|d|, 1e-8)).
    float level_for(float dsdx, float dtdx, float dsdy, float dtdy) const;

private:
    Vec3f ewa(int level, float s, float t, float dst0s, float dst0t, float dst1s,
              float dst1t) const;

    std::vector<MipLevel> levels_;
    WrapMode wrap_;
};

}  // namespace tessera
