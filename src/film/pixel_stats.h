// Per-pixel statistics of adaptive sampling: for every sample pixel, how many samples it took, the
// exact fixed-point sums of their luminance and squared luminance, whether it is still sampled
// and the error estimate of its last decision. Pure bookkeeping; the sampler makes the decisions.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "film/accum_buffer.h"

namespace tessera {

/// 128-bit signed integer (a GCC/Clang extension; __extension__ keeps -Wpedantic quiet).
__extension__ typedef __int128 Int128;

/// What one pixel's own samples say about it (unfiltered: no neighbour enters).
struct PixelStat {
    uint64_t n = 0;           ///< samples taken (indices [0, n) of this pixel)
    int64_t sum = 0;          ///< Σ Y, fixed point (core/fixed_point.h, 2^-32 resolution)
    Int128 sum2 = 0;          ///< Σ Y², same 2^32 scale in 128 bits (range ±2^95)
    float error = -1;         ///< error estimate at the last decision; −1 before the first
    uint8_t active = 1;       ///< 1 while the pixel still receives samples
    bool operator==(const PixelStat&) const = default;
};

/// The adaptive-sampling rule (Cycles' meaning of the threshold; README "Adaptive sampling").
struct AdaptiveParams {
    double threshold = 0.01;  ///< E > 0
    uint64_t min_spp = 0;     ///< M >= 1: first decision after M samples
    uint64_t step = 16;       ///< S >= 1: further decisions every S samples
    /// Cycles' automatic minimum for a threshold: max(4, ceil(16 / E^0.3)) (0.1 → 32,
    /// 0.01 → 64, 0.001 → 128).
    static uint64_t default_min_spp(double threshold);
    /// Whether a pixel that now holds n samples is at a decision point (n = M, M+S, M+2S, ...).
    bool decides_at(uint64_t n) const {
        return n >= min_spp && (n - min_spp) % step == 0;
    }
};

/// Error of a pixel from its exact sums: the standard error of the mean luminance divided by
/// the square root of the mean, scaled to Cycles' half-buffer metric for a grey pixel
/// (√(3·2/π) ≈ 1.382: Cycles sums |I−A| over 3 channels, E|N(0,σ²)| = σ√(2/π)), then compared
/// against 5·E as Cycles compares. Returns the error; n >= 2.
double pixel_error(const PixelStat& p);
/// Whether pixel p, at a decision point, has converged: pixel_error(p) < 5·threshold.
bool pixel_converged(const PixelStat& p, double threshold, float* error_out = nullptr);

/// Adds one sample's luminance to p (n, Σ Y, Σ Y²); out-of-range values clamp and count in
/// `overflows`.
void add_luminance(PixelStat& p, double y, uint64_t& overflows);

class PixelStatsBuffer {
  public:
    /// Empty (no adaptive sampling).
    PixelStatsBuffer() = default;
    /// Every pixel of rect fresh (n = 0, active).
    void reset(const IntRect& rect);
    bool empty() const { return stats_.empty(); }
    const IntRect& rect() const { return rect_; }
    /// (x, y) must lie in rect().
    PixelStat& at(int x, int y) {
        return stats_[size_t(y - rect_.y0) * size_t(rect_.width()) + size_t(x - rect_.x0)];
    }
    const PixelStat& at(int x, int y) const {
        return stats_[size_t(y - rect_.y0) * size_t(rect_.width()) + size_t(x - rect_.x0)];
    }
    const std::vector<PixelStat>& data() const { return stats_; }
    bool operator==(const PixelStatsBuffer&) const = default;

    /// Every record as bytes (rect as 4 × i32, then per pixel n, Σ Y, Σ Y², error, active:
    /// 37 bytes, little-endian), for partial files; from_bytes reads it back
    /// (std::invalid_argument for malformed data).
    std::string to_bytes() const;
    static PixelStatsBuffer from_bytes(const std::string& bytes);
    /// to_bytes() as lower-case hex, for the checkpoints written before partial files carried
    /// the statistics (still read); from_hex reads it back.
    std::string to_hex() const;
    static PixelStatsBuffer from_hex(const std::string& text);

  private:
    IntRect rect_;
    std::vector<PixelStat> stats_;
};

/// Mean samples per pixel over `region` ∩ rect and the share of those pixels that stopped
/// before `max_spp` samples.
struct AdaptiveSummary {
    double mean_spp = 0;
    double stopped_early = 0;  ///< in [0, 1]
    uint64_t pixels = 0;
};
AdaptiveSummary summarize(const PixelStatsBuffer& b, const IntRect& region, uint64_t max_spp);
/// The line `tessera render` and `tessera merge --regions` print for an adaptive image:
/// "adaptive: mean M spp (maximum N), P % of the pixels stopped early".
std::string summary_line(double mean_spp, double stopped_early, uint64_t max_spp);

}  // namespace tessera
