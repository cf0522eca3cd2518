// Per-pixel adaptive-sampling statistics: exact sums, the error estimate and its threshold test,
// the checkpoint encoding and the summary the stats report.
#include "film/pixel_stats.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <stdexcept>

#include "core/fixed_point.h"

namespace tessera {

uint64_t AdaptiveParams::default_min_spp(double threshold) {
    if (!(threshold > 0)) return 4;
    const double m = std::ceil(16.0 / std::pow(threshold, 0.3) - 1e-9);
    if (!(m < 1e12)) return uint64_t(1e12);
    return std::max<uint64_t>(4, uint64_t(m));
}

void add_luminance(PixelStat& p, double y, uint64_t& overflows) {
    ++p.n;
    fixed_add(p.sum, to_fixed(y, overflows), overflows);
    // y² in 2^32 units, rounded once; 128 bits hold any double square below 2^95 exactly enough.
    const double s = y * y * kFixedScale;
    if (!(s < 3.9e28)) {  // ~2^95; also NaN
        ++overflows;
        if (!std::isnan(s)) p.sum2 += Int128(3.9e28);
        return;
    }
    p.sum2 += Int128(std::nearbyint(s));
}

double pixel_error(const PixelStat& p) {
    if (p.n < 2) return 1e30;
    const double n = double(p.n);
    const double s1 = from_fixed(p.sum);
    const double s2 = double(p.sum2) * kFixedInvScale;
    const double mean = s1 / n;
    const double var = std::max(0.0, (s2 - s1 * mean) / (n - 1));
    const double se = std::sqrt(var / n);
    // √(3·2/π): Cycles' Σ over three channels of |I − A| for a grey pixel, in expectation.
    constexpr double kCyclesScale = 1.3819765978853418;
    return kCyclesScale * se / (1e-4 + std::sqrt(std::max(0.0, mean)));
}

bool pixel_converged(const PixelStat& p, double threshold, float* error_out) {
    const double e = pixel_error(p);
    if (error_out) *error_out = float(e);
    // Cycles scales its user threshold by 5 before comparing (integrator.cpp).
    return e < 5.0 * threshold;
}

void PixelStatsBuffer::reset(const IntRect& rect) {
    rect_ = rect;
    stats_.assign(rect.empty() ? 0 : size_t(rect.width()) * size_t(rect.height()), PixelStat{});
}

namespace {

constexpr size_t kRecordBytes = 8 + 8 + 16 + 4 + 1;

/// Little-endian bytes of an integer (or of a float's bits) appended to out / read at pos.
template <typename T>
void put_le(std::string& out, T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
    out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

template <typename T>
T get_le(const std::string& in, size_t& pos) {
    if (in.size() - pos < sizeof(T)) throw std::invalid_argument("adaptive state: truncated");
    unsigned char b[sizeof(T)];
    std::memcpy(b, in.data() + pos, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
    pos += sizeof(T);
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
}

int nibble(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    throw std::invalid_argument("adaptive state: not a hex digit");
}

}  // namespace

std::string PixelStatsBuffer::to_bytes() const {
    std::string s;
    s.reserve(16 + stats_.size() * kRecordBytes);
    for (int32_t v : {rect_.x0, rect_.y0, rect_.x1, rect_.y1}) put_le(s, v);
    for (const PixelStat& p : stats_) {
        put_le(s, p.n);
        put_le(s, p.sum);
        put_le(s, uint64_t(p.sum2));        // low 64 bits
        put_le(s, int64_t(p.sum2 >> 64));   // high 64 bits, signed
        put_le(s, p.error);
        put_le(s, p.active);
    }
    return s;
}

PixelStatsBuffer PixelStatsBuffer::from_bytes(const std::string& bytes) {
    size_t pos = 0;
    int32_t r[4];
    for (int32_t& v : r) v = get_le<int32_t>(bytes, pos);
    const IntRect rect{r[0], r[1], r[2], r[3]};
    if (rect.width() < 0 || rect.height() < 0 || rect.width() > 1 << 20 || rect.height() > 1 << 20)
        throw std::invalid_argument("adaptive state: bad rectangle");
    const uint64_t n = uint64_t(std::max(0, rect.width())) * uint64_t(std::max(0, rect.height()));
    if ((bytes.size() - pos) / kRecordBytes != n || (bytes.size() - pos) % kRecordBytes != 0)
        throw std::invalid_argument("adaptive state: wrong length");
    PixelStatsBuffer b;
    b.reset(rect);
    for (PixelStat& p : b.stats_) {
        p.n = get_le<uint64_t>(bytes, pos);
        p.sum = get_le<int64_t>(bytes, pos);
        const uint64_t lo = get_le<uint64_t>(bytes, pos);
        const int64_t hi = get_le<int64_t>(bytes, pos);
        p.sum2 = Int128(hi) * (Int128(1) << 64) + Int128(lo);
        p.error = get_le<float>(bytes, pos);
        p.active = get_le<uint8_t>(bytes, pos);
        if (p.active > 1) throw std::invalid_argument("adaptive state: bad active flag");
    }
    return b;
}

std::string PixelStatsBuffer::to_hex() const {
    static const char* kHex = "0123456789abcdef";
    const std::string b = to_bytes();
    std::string s;
    s.reserve(b.size() * 2);
    for (unsigned char c : b) {
        s += kHex[c >> 4];
        s += kHex[c & 15];
    }
    return s;
}

PixelStatsBuffer PixelStatsBuffer::from_hex(const std::string& text) {
    if (text.size() % 2 != 0) throw std::invalid_argument("adaptive state: truncated");
    std::string b(text.size() / 2, '\0');
    for (size_t i = 0; i < b.size(); ++i)
        b[i] = char(nibble(text[2 * i]) << 4 | nibble(text[2 * i + 1]));
    return from_bytes(b);
}

AdaptiveSummary summarize(const PixelStatsBuffer& b, const IntRect& region, uint64_t max_spp) {
    AdaptiveSummary s;
    const IntRect r = region.intersect(b.rect());
    if (r.empty()) return s;
    double total = 0;
    uint64_t early = 0;
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) {
            const PixelStat& p = b.at(x, y);
            total += double(p.n);
            if (!p.active && (max_spp == 0 || p.n < max_spp)) ++early;
        }
    s.pixels = uint64_t(r.width()) * uint64_t(r.height());
    s.mean_spp = total / double(s.pixels);
    s.stopped_early = double(early) / double(s.pixels);
    return s;
}

std::string summary_line(double mean_spp, double stopped_early, uint64_t max_spp) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "adaptive: mean %.2f spp (maximum %llu), %.1f %% of the pixels stopped early",
                  mean_spp, static_cast<unsigned long long>(max_spp), 100.0 * stopped_early);
    return buf;
}

}  // namespace tessera
