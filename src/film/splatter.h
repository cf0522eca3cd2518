// Kernel splatting (thesis introduction): a sample at raster position p adds w·values and w to
// every pixel whose centre lies within the filter support, w = f(centre − p) from the table.
#pragma once

#include "film/accum_buffer.h"
#include "film/film_layout.h"
#include "film/filter.h"

namespace tessera {

class Splatter {
public:
    /// image: the full image rectangle; splats never touch pixels outside it.
    Splatter(const FilmLayout& layout, const Filter& filter, const IntRect& image);

    /// Adds the sample to every pixel of image ∩ buf.rect() within the support. The weight of
    /// each pixel and each value are pure functions of the sample (bitwise reproducible).
    void splat(const FilmSample& s, AccumBuffer& buf) const;

    /// Pixels a tile needs on each side of its window (filter_border(radius)).
    int border() const { return border_; }
    const FilmLayout& layout() const { return layout_; }
    const IntRect& image() const { return image_; }
    float radius() const { return table_.radius(); }

private:
    FilmLayout layout_;
    FilterTable table_;
    IntRect image_;
    int border_;
};

}  // namespace tessera
