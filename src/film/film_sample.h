// What one camera sample delivers to the film: its continuous raster position, its wavelengths
// and the radiance carried at them (or, for debug AOVs, a plain 3-vector).
#pragma once

#include "core/math.h"
#include "spectral/sampled.h"

namespace tessera {

struct FilmSample {
    /// Continuous raster position: pixel (i, j) covers [i, i+1) × [j, j+1); its centre is
    /// (i + 0.5, j + 0.5). Row 0 is the top of the image.
    float px = 0, py = 0;
    SampledWavelengths wl;
    /// Spectral radiance along the camera ray at wl.lambda, W·m⁻²·sr⁻¹·nm⁻¹ (not divided by pdf).
    SampledSpectrum L;
    /// AOV value for FilmLayout::Mode::kAov films (albedo rgb, normal xyz, depth in .x).
    Vec3f aov;
};

}  // namespace tessera
