// The master film: region bookkeeping and the float readout of the exact sums.
#include "film/film.h"

#include <stdexcept>

#include "spectral/color.h"

namespace tessera {

Film::Film(const FilmLayout& layout, int width, int height, const IntRect& region)
    : layout_(layout), width_(width), height_(height) {
    if (width <= 0 || height <= 0)
        throw std::invalid_argument("film: image size must be positive, got " +
                                    std::to_string(width) + "x" + std::to_string(height));
    if (region.empty() || region.intersect(full()) != region)
        throw std::invalid_argument("film: region must be a non-empty part of the image");
    accum_.reset(region, layout.channels());
}

void Film::pixel_values(int x, int y, double* out) const {
    const int64_t* p = accum_.pixel(x, y);
    const int nv = layout_.value_channels();
    const int64_t w = p[layout_.weight_channel()];
    // Σw <= 0 (no sample, or mitchell's negative lobes dominating) has no meaningful mean.
    if (w <= 0) {
        for (int c = 0; c < nv; ++c) out[c] = 0.0;
        return;
    }
    // Both sums carry the same 2^32 scale, so the ratio of the raw integers is the mean.
    for (int c = 0; c < nv; ++c) out[c] = double(p[c]) / double(w);
}

Vec3d Film::pixel_rgb(int x, int y) const {
    double v[3];
    if (layout_.mode == FilmLayout::Mode::kAov) {
        pixel_values(x, y, v);
        return {v[0], v[1], v[2]};
    }
    const int64_t* p = accum_.pixel(x, y);
    const int64_t w = p[layout_.weight_channel()];
    if (w <= 0) return {0, 0, 0};
    const int xc = layout_.xyz_channel();
    const double dw = double(w);
    const Vec3d xyz{double(p[xc]) / dw, double(p[xc + 1]) / dw, double(p[xc + 2]) / dw};
    return xyz_to_linear_srgb(xyz);
}

double Film::pixel_weight(int x, int y) const {
    return from_fixed(accum_.pixel(x, y)[layout_.weight_channel()]);
}

}  // namespace tessera
