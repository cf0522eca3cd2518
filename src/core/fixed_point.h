// Exact, associative accumulation: every splatted value is rounded once to a signed 64-bit fixed
// point number with kFixedFracBits fractional bits; sums of those integers are exact, so the film
// does not depend on merge order, batch sizes, thread count or tile layout.
//
// Range and resolution: resolution 2^-32 ≈ 2.33e-10, range ±2^31 ≈ ±2.147e9 (for a single value
// and for any running sum). A value (or a sum) outside the range is clamped to the range and the
// event is counted; the count is reported in the EXR header and in the stats.
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>

namespace tessera {

inline constexpr int kFixedFracBits = 32;
inline constexpr double kFixedScale = 4294967296.0;  // 2^32
inline constexpr double kFixedInvScale = 1.0 / kFixedScale;
inline constexpr int64_t kFixedMax = std::numeric_limits<int64_t>::max();
inline constexpr int64_t kFixedMin = -kFixedMax;  // symmetric, so negation never overflows

/// Rounds v to fixed point (round to nearest, ties to even: the default FP rounding mode, which
/// Tessera never changes; llrint compiles to one instruction with -fno-math-errno). Non-finite or out-of-range
/// values clamp; `overflows` is incremented when that happens (NaN maps to 0 and counts).
inline int64_t to_fixed(double v, uint64_t& overflows) {
    const double s = v * kFixedScale;
    if (!(s < 9.2233720368547748e18 && s > -9.2233720368547748e18)) {
        ++overflows;
        if (std::isnan(s)) return 0;
        return s > 0 ? kFixedMax : kFixedMin;
    }
    return std::llrint(s);
}

inline double from_fixed(int64_t v) { return double(v) * kFixedInvScale; }

/// a += b, saturating at the range; counts a saturation in `overflows`.
inline void fixed_add(int64_t& a, int64_t b, uint64_t& overflows) {
    int64_t r;
    if (__builtin_add_overflow(a, b, &r)) {
        ++overflows;
        r = b > 0 ? kFixedMax : kFixedMin;
    } else if (r < kFixedMin) {
        ++overflows;
        r = kFixedMin;
    }
    a = r;
}

}  // namespace tessera
