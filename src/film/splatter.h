// Kernel splatting (thesis introduction): a sample at raster position p adds w·values and w to
// every pixel whose centre lies within the filter support, w = f(centre − p) from the table.
#pragma once

#include "film/accum_buffer.h"
#include "film/film_layout.h"
#include "film/filter.h"

namespace tessera {

class Splatter {
  public:
    /// image: the full image rectangle; splats never touch pixels outside it. Throws
    /// std::invalid_argument for a filter radius above 31 pixels.
    Splatter(const FilmLayout& layout, const Filter& filter, const IntRect& image);

    /// Adds the sample to every pixel (i, j) of image ∩ buf.rect() whose centre offsets
    /// dx = i + 0.5 − px, dy = j + 0.5 − py lie in (−r, r] (so a box of radius 0.5 hits exactly
    /// the pixel containing p, also on pixel edges; the other filters are 0 at ±r anyway):
    /// w = table(dx)·table(dy) (skipped when 0), w·value[c] to each value channel and w to the
    /// weight channel. Values come from layout().sample_values once per sample. Weights and
    /// values are pure functions of the sample (bitwise reproducible). Thread-safe for distinct
    /// buffers (const; the table is immutable).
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
