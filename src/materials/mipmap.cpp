// MIP pyramid construction and filtered lookups with pbrt-v4's arithmetic (see mipmap.h).
#include "materials/mipmap.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace tessera {

namespace {

bool is_pow2(int v) { return v > 0 && (v & (v - 1)) == 0; }

int round_up_pow2(int v) {
    int p = 1;
    while (p < v) p *= 2;
    return p;
}

int log2_int(int v) {
    int l = 0;
    while ((1 << (l + 1)) <= v) ++l;
    return l;
}

int positive_mod(int a, int b) {
    const int m = a % b;
    return m < 0 ? m + b : m;
}

/// Wraps (x, y) into a w×h level; false when it lies outside under kBlack.
bool wrap_coords(WrapMode wrap, int w, int h, int& x, int& y) {
    if (x >= 0 && x < w && y >= 0 && y < h) return true;
    switch (wrap) {
        case WrapMode::kRepeat:
            x = positive_mod(x, w);
            y = positive_mod(y, h);
            return true;
        case WrapMode::kClamp:
            x = std::clamp(x, 0, w - 1);
            y = std::clamp(y, 0, h - 1);
            return true;
        case WrapMode::kBlack:
            return false;
    }
    return false;
}

/// sin(πx)/(πx), 1 where (πx)² vanishes against 1 (pbrt-v4's Sinc / SinXOverX).
float sinc(float x) {
    const float a = kPi * x;
    if (1 - a * a == 1) return 1;
    return std::sin(a) / a;
}

float windowed_sinc(float x, float radius, float tau) {
    if (std::abs(x) > radius) return 0;
    return sinc(x) * sinc(x / tau);
}

/// body(begin, end) over [0, n), split into one contiguous share per hardware thread (every
/// element is computed from the input alone, so the split changes no value); one share when n is
/// below 2·grain. Building the pyramids is most of a textured scene's load time.
template <class F>
void parallel_ranges(size_t n, size_t grain, F&& body) {
    const size_t hw = std::max(1u, std::thread::hardware_concurrency());
    const size_t parts = std::min(hw, std::max<size_t>(1, n / grain));
    if (parts <= 1) {
        body(size_t(0), n);
        return;
    }
    std::vector<std::thread> pool;
    for (size_t p = 1; p < parts; ++p)
        pool.emplace_back([&body, n, p, parts] { body(n * p / parts, n * (p + 1) / parts); });
    body(size_t(0), n / parts);
    for (std::thread& t : pool) t.join();
}

/// Source index of tap j of each output texel along one axis after wrapping; −1 where the tap
/// falls outside under kBlack.
std::vector<std::array<int, 4>> tap_indices(const std::vector<ResampleWeight>& w, int res,
                                            WrapMode wrap) {
    std::vector<std::array<int, 4>> idx(w.size());
    for (size_t i = 0; i < w.size(); ++i)
        for (int j = 0; j < 4; ++j) {
            int x = w[i].first + j, y = 0;
            idx[i][size_t(j)] = wrap_coords(wrap, res, 1, x, y) ? x : -1;
        }
    return idx;
}

/// pbrt-v4's FloatResizeUp of a w×h image (3 floats per texel): the x pass over every source
/// row, then the y pass, clamped at 0; taps outside the source follow the wrap mode.
MipLevel resize_up(int w, int h, const std::vector<float>& in, int nw, int nh, WrapMode wrap) {
    const std::vector<ResampleWeight> xw = resample_weights(w, nw), yw = resample_weights(h, nh);
    const auto xi = tap_indices(xw, w, wrap), yi = tap_indices(yw, h, wrap);
    std::vector<float> xbuf(size_t(h) * size_t(nw) * 3);
    parallel_ranges(size_t(h), 16, [&](size_t y0, size_t y1) {
        for (int y = int(y0); y < int(y1); ++y) {
            const float* row = &in[3 * size_t(y) * size_t(w)];
            float* out = &xbuf[3 * size_t(y) * size_t(nw)];
            for (int x = 0; x < nw; ++x) {
                const ResampleWeight& r = xw[size_t(x)];
                const std::array<int, 4>& t = xi[size_t(x)];
                for (int c = 0; c < 3; ++c) {
                    const auto at = [&](int j) {
                        return t[size_t(j)] < 0 ? 0.0f : row[3 * t[size_t(j)] + c];
                    };
                    out[3 * x + c] =
                        r.w[0] * at(0) + r.w[1] * at(1) + r.w[2] * at(2) + r.w[3] * at(3);
                }
            }
        }
    });
    MipLevel out;
    out.width = nw;
    out.height = nh;
    out.rgb.resize(size_t(nw) * size_t(nh) * 3);
    parallel_ranges(size_t(nh), 16, [&](size_t y0, size_t y1) {
        for (int y = int(y0); y < int(y1); ++y) {
            const ResampleWeight& r = yw[size_t(y)];
            const std::array<int, 4>& t = yi[size_t(y)];
            const float* rows[4];
            for (int j = 0; j < 4; ++j)
                rows[j] = t[size_t(j)] < 0 ? nullptr : &xbuf[3 * size_t(t[size_t(j)]) * size_t(nw)];
            float* dst = &out.rgb[3 * size_t(y) * size_t(nw)];
            for (int k = 0; k < 3 * nw; ++k) {
                const auto at = [&](int j) { return rows[j] ? rows[j][k] : 0.0f; };
                dst[k] = std::max(
                    0.0f, r.w[0] * at(0) + r.w[1] * at(1) + r.w[2] * at(2) + r.w[3] * at(3));
            }
        }
    });
    return out;
}

/// One 2×2 box step (a 1-texel dimension repeats its texel), as pbrt-v4's GeneratePyramid.
MipLevel downsample(const MipLevel& in) {
    MipLevel out;
    out.width = std::max(1, in.width / 2);
    out.height = std::max(1, in.height / 2);
    out.rgb.resize(size_t(out.width) * size_t(out.height) * 3);
    const int dx = in.width == 1 ? 0 : 1, dy = in.height == 1 ? 0 : 1;
    const auto at = [&](int x, int y, int c) {
        return in.rgb[3 * (size_t(y) * size_t(in.width) + size_t(x)) + size_t(c)];
    };
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x)
            for (int c = 0; c < 3; ++c) {
                const int x0 = 2 * x, y0 = 2 * y;
                out.rgb[3 * (size_t(y) * size_t(out.width) + size_t(x)) + size_t(c)] =
                    (at(x0, y0, c) + at(x0 + dx, y0, c) + at(x0, y0 + dy, c) +
                     at(x0 + dx, y0 + dy, c)) /
                    4;
            }
    return out;
}

const std::array<float, kEwaLutSize>& ewa_lut() {
    static const std::array<float, kEwaLutSize> lut = [] {
        std::array<float, kEwaLutSize> t{};
        for (int i = 0; i < kEwaLutSize; ++i) {
            const double r2 = double(i) / double(kEwaLutSize - 1);
            t[size_t(i)] = float(std::exp(-2.0 * r2) - std::exp(-2.0));
        }
        return t;
    }();
    return lut;
}

}  // namespace

std::optional<WrapMode> parse_wrap_mode(const std::string& s) {
    if (s == "repeat") return WrapMode::kRepeat;
    if (s == "black") return WrapMode::kBlack;
    if (s == "clamp") return WrapMode::kClamp;
    return std::nullopt;
}

std::optional<MipFilter> parse_mip_filter(const std::string& s) {
    if (s == "point") return MipFilter::kPoint;
    if (s == "bilinear") return MipFilter::kBilinear;
    if (s == "trilinear") return MipFilter::kTrilinear;
    if (s == "ewa" || s == "EWA") return MipFilter::kEwa;
    return std::nullopt;
}

std::vector<ResampleWeight> resample_weights(int old_res, int new_res) {
    std::vector<ResampleWeight> wt(static_cast<size_t>(new_res));
    const float radius = 2, tau = 2;
    for (int i = 0; i < new_res; ++i) {
        ResampleWeight& r = wt[size_t(i)];
        const float center = (float(i) + 0.5f) * float(old_res) / float(new_res);
        r.first = int(std::floor((center - radius) + 0.5f));
        for (int j = 0; j < 4; ++j) {
            const float pos = float(r.first + j) + 0.5f;
            r.w[j] = windowed_sinc(pos - center, radius, tau);
        }
        const float inv = 1 / (r.w[0] + r.w[1] + r.w[2] + r.w[3]);
        for (float& w : r.w) w *= inv;
    }
    return wt;
}

float ewa_weight(int index) { return ewa_lut()[size_t(std::clamp(index, 0, kEwaLutSize - 1))]; }

RgbMipMap::RgbMipMap(int width, int height, const std::vector<float>& rgb, WrapMode wrap,
                     bool pyramid, const std::function<float(float)>& store)
    : wrap_(wrap) {
    if (width <= 0 || height <= 0 || rgb.size() != size_t(width) * size_t(height) * 3)
        throw std::invalid_argument("RgbMipMap: malformed image");
    MipLevel image;
    if (pyramid && (!is_pow2(width) || !is_pow2(height)))
        image = resize_up(width, height, rgb, round_up_pow2(width), round_up_pow2(height), wrap);
    else
        image = MipLevel{width, height, rgb};
    if (!pyramid) {
        levels_.push_back(std::move(image));
        return;
    }
    const int n = 1 + log2_int(std::max(image.width, image.height));
    levels_.reserve(size_t(n));
    levels_.push_back(std::move(image));
    for (int i = 1; i < n; ++i) levels_.push_back(downsample(levels_.back()));
    if (store)
        for (MipLevel& l : levels_)
            parallel_ranges(l.rgb.size(), size_t(1) << 15, [&](size_t b, size_t e) {
                for (size_t i = b; i < e; ++i) l.rgb[i] = store(l.rgb[i]);
            });
}

Vec3f RgbMipMap::texel(int level, int x, int y) const {
    const MipLevel& l = levels_[size_t(level)];
    if (!wrap_coords(wrap_, l.width, l.height, x, y)) return {0, 0, 0};
    const float* p = &l.rgb[3 * (size_t(y) * size_t(l.width) + size_t(x))];
    return {p[0], p[1], p[2]};
}

Vec3f RgbMipMap::bilerp(int level, float s, float t) const {
    const MipLevel& l = levels_[size_t(level)];
    const float x = s * float(l.width) - 0.5f, y = t * float(l.height) - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    const int xi = int(fx), yi = int(fy);
    const float dx = x - fx, dy = y - fy;
    const Vec3f v0 = texel(level, xi, yi), v1 = texel(level, xi + 1, yi);
    const Vec3f v2 = texel(level, xi, yi + 1), v3 = texel(level, xi + 1, yi + 1);
    Vec3f r;
    for (int c = 0; c < 3; ++c)
        r[c] = (1 - dx) * (1 - dy) * v0[c] + dx * (1 - dy) * v1[c] + (1 - dx) * dy * v2[c] +
               dx * dy * v3[c];
    return r;
}

float RgbMipMap::level_for(float dsdx, float dtdx, float dsdy, float dtdy) const {
    const float width = 2 * std::max({std::abs(dsdx), std::abs(dtdx), std::abs(dsdy),
                                      std::abs(dtdy)});
    return float(levels() - 1) + std::log2(std::max(width, 1e-8f));
}

Vec3f RgbMipMap::filter(MipFilter f, float max_anisotropy, float s, float t, float dsdx,
                        float dtdx, float dsdy, float dtdy) const {
    if (f != MipFilter::kEwa) {
        const float level = level_for(dsdx, dtdx, dsdy, dtdy);
        if (level >= float(levels() - 1)) return texel(levels() - 1, 0, 0);
        const int il = std::max(0, int(std::floor(level)));
        if (f == MipFilter::kPoint) {
            const MipLevel& l = levels_[size_t(il)];
            return texel(il, int(std::round(s * float(l.width) - 0.5f)),
                         int(std::round(t * float(l.height) - 0.5f)));
        }
        if (f == MipFilter::kBilinear || il == 0) return bilerp(il, s, t);
        // Trilinear: pbrt-v4 blends il and il + 1 by the fraction (and not below level 1).
        const float a = level - float(il);
        const Vec3f lo = bilerp(il, s, t), hi = bilerp(il + 1, s, t);
        return lo * (1 - a) + hi * a;
    }
    // EWA: the longer axis first; the shorter one stretched to bound the eccentricity.
    float a0 = dsdx, a1 = dtdx, b0 = dsdy, b1 = dtdy;
    if (a0 * a0 + a1 * a1 < b0 * b0 + b1 * b1) {
        std::swap(a0, b0);
        std::swap(a1, b1);
    }
    const float longer = std::sqrt(a0 * a0 + a1 * a1);
    float shorter = std::sqrt(b0 * b0 + b1 * b1);
    if (shorter * max_anisotropy < longer && shorter > 0) {
        const float scale = longer / (shorter * max_anisotropy);
        b0 *= scale;
        b1 *= scale;
        shorter *= scale;
    }
    if (shorter == 0) return bilerp(0, s, t);
    const float lod = std::max(0.0f, float(levels() - 1) + std::log2(shorter));
    const int il = int(std::floor(lod));
    const float w = lod - float(il);
    const Vec3f lo = ewa(il, s, t, a0, a1, b0, b1), hi = ewa(il + 1, s, t, a0, a1, b0, b1);
    return lo * (1 - w) + hi * w;
}

Vec3f RgbMipMap::ewa(int level, float s, float t, float d0s, float d0t, float d1s,
                     float d1t) const {
    if (level >= levels()) return texel(levels() - 1, 0, 0);
    const MipLevel& l = levels_[size_t(level)];
    s = s * float(l.width) - 0.5f;
    t = t * float(l.height) - 0.5f;
    d0s *= float(l.width);
    d0t *= float(l.height);
    d1s *= float(l.width);
    d1t *= float(l.height);
    // The ellipse's implicit form A s² + B s t + C t² < 1 (pbrt-v4's coefficients).
    float A = d0t * d0t + d1t * d1t + 1;
    float B = -2 * (d0s * d0t + d1s * d1t);
    float C = d0s * d0s + d1s * d1s + 1;
    const float inv_f = 1 / (A * C - B * B * 0.25f);
    A *= inv_f;
    B *= inv_f;
    C *= inv_f;
    const float det = -B * B + 4 * A * C;
    const float inv_det = 1 / det;
    const float u_sqrt = safe_sqrt(det * C), v_sqrt = safe_sqrt(A * det);
    const int s0 = int(std::ceil(s - 2 * inv_det * u_sqrt));
    const int s1 = int(std::floor(s + 2 * inv_det * u_sqrt));
    const int t0 = int(std::ceil(t - 2 * inv_det * v_sqrt));
    const int t1 = int(std::floor(t + 2 * inv_det * v_sqrt));
    Vec3f sum{0, 0, 0};
    float sum_w = 0;
    for (int it = t0; it <= t1; ++it) {
        const float tt = float(it) - t;
        for (int is = s0; is <= s1; ++is) {
            const float ss = float(is) - s;
            const float r2 = A * ss * ss + B * ss * tt + C * tt * tt;
            if (r2 < 1) {
                const int index = std::min(int(r2 * float(kEwaLutSize)), kEwaLutSize - 1);
                const float w = ewa_lut()[size_t(index)];
                sum += texel(level, is, it) * w;
                sum_w += w;
            }
        }
    }
    return sum / sum_w;
}

}  // namespace tessera
