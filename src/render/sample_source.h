// The one thing the image samplers know about rendering: a pure function from
// (pixel, sample index) to a FilmSample. Implemented by the integrator set-up in app/.
#pragma once

#include <cstdint>

#include "film/film_sample.h"

namespace tessera {

class SampleSource {
public:
    virtual ~SampleSource() = default;
    /// Computes sample `s` of pixel (x, y). Must be a pure function of its arguments (and the
    /// immutable scene) and safe to call from many threads at once.
    virtual void evaluate(int x, int y, uint64_t s, FilmSample& out) const = 0;
};

}  // namespace tessera
