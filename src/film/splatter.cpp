// Kernel splatting of one film sample into an exact accumulation buffer.
#include "film/splatter.h"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace tessera {

namespace {
// Largest number of pixels a sample touches along one axis (radius up to 31 pixels); keeps the
// per-sample weights on the stack.
constexpr int kMaxTaps = 64;
// Value channels kept on the stack; larger custom layouts use the heap.
constexpr int kStackValues = 64;
}  // namespace

Splatter::Splatter(const FilmLayout& layout, const Filter& filter, const IntRect& image)
    : layout_(layout), table_(filter), image_(image), border_(filter_border(filter.radius())) {
    if (2 * border_ + 2 > kMaxTaps)
        throw std::invalid_argument("filter radius " + std::to_string(filter.radius()) +
                                    " too large for splatting (at most 31 pixels)");
}

void Splatter::splat(const FilmSample& s, AccumBuffer& buf) const {
    const IntRect clip = image_.intersect(buf.rect());
    if (clip.empty() || !std::isfinite(s.px) || !std::isfinite(s.py)) return;
    const float r = table_.radius();

    // Pixel centres i + 0.5 with offset d = i + 0.5 − p in (−r, r]; the candidates span
    // floor(p − r − 0.5) .. floor(p + r − 0.5) and the weight test decides exactly.
    const int ix0 = std::max(clip.x0, int(std::floor(s.px - r - 0.5f)));
    const int ix1 = std::min(clip.x1 - 1, int(std::floor(s.px + r - 0.5f)) + 1);
    const int iy0 = std::max(clip.y0, int(std::floor(s.py - r - 0.5f)));
    const int iy1 = std::min(clip.y1 - 1, int(std::floor(s.py + r - 0.5f)) + 1);
    if (ix0 > ix1 || iy0 > iy1) return;
    if (ix1 - ix0 + 1 > kMaxTaps || iy1 - iy0 + 1 > kMaxTaps) return;  // cannot happen (ctor)

    float wx[kMaxTaps];
    for (int i = ix0; i <= ix1; ++i) wx[i - ix0] = table_.splat_weight_1d(float(i) + 0.5f - s.px);

    const int nv = layout_.value_channels();
    const int wc = layout_.weight_channel();
    double stack_values[kStackValues];
    std::vector<double> heap_values;
    double* v = stack_values;
    if (nv > kStackValues) {
        heap_values.resize(nv);
        v = heap_values.data();
    }
    layout_.sample_values(s, v);
    // A sample touches at most 4 bands (one per wavelength) plus X, Y, Z: splat only the
    // non-zero channels (adding fixed-point 0 changes nothing, so the sums are the same).
    int nz_channel[kStackValues];
    double nz_value[kStackValues];
    std::vector<int> heap_channel;
    std::vector<double> heap_value;
    int* nzc = nz_channel;
    double* nzv = nz_value;
    if (nv > kStackValues) {
        heap_channel.resize(nv);
        heap_value.resize(nv);
        nzc = heap_channel.data();
        nzv = heap_value.data();
    }
    int nnz = 0;
    for (int c = 0; c < nv; ++c)
        if (v[c] != 0) {
            nzc[nnz] = c;
            nzv[nnz++] = v[c];
        }

    // The adds of AccumBuffer::add, with the row pointer and the overflow count kept in locals
    // (through buf, the compiler must assume each int64 store may change them).
    const size_t channels = size_t(buf.channels());
    uint64_t overflows = 0;
    for (int j = iy0; j <= iy1; ++j) {
        const float wy = table_.splat_weight_1d(float(j) + 0.5f - s.py);
        if (wy == 0) continue;
        int64_t* px = buf.pixel(ix0, j);
        for (int i = ix0; i <= ix1; ++i, px += channels) {
            // Product of two floats is exact in double, so w is the same on every machine.
            const double w = double(wx[i - ix0]) * double(wy);
            if (w == 0) continue;
            for (int k = 0; k < nnz; ++k)
                fixed_add(px[nzc[k]], to_fixed(w * nzv[k], overflows), overflows);
            fixed_add(px[wc], to_fixed(w, overflows), overflows);
        }
    }
    if (overflows) buf.add_overflows(overflows);
}

}  // namespace tessera
