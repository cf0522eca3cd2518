// Film layouts (ART-style spectral presets, custom band sets, AOV) and the conversion of one
// camera sample into per-channel film values.
#include "film/film_layout.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "spectral/color.h"

namespace tessera {

FilmLayout FilmLayout::from_preset(const std::string& name) {
    FilmLayout l;
    if (name == "s8v") {
        l = custom(8, 380, 700);
    } else if (name == "s11e") {
        l = custom(11, 340, 780);
    } else if (name == "s18v") {
        l = custom(18, 380, 740);
    } else if (name == "s46e") {
        l = custom(46, 360, 820);
    } else {
        throw std::invalid_argument("unknown spectrum preset '" + name +
                                    "' (expected s8v, s11e, s18v or s46e)");
    }
    l.preset = name;
    return l;
}

FilmLayout FilmLayout::custom(int bands, float lambda_min, float lambda_max) {
    if (bands < 1 || bands > 4096)
        throw std::invalid_argument("spectral film: bands must be in 1..4096, got " +
                                    std::to_string(bands));
    if (!(lambda_min > 0) || !(lambda_max > lambda_min) || !std::isfinite(lambda_max))
        throw std::invalid_argument("spectral film: need 0 < lambda_min < lambda_max");
    FilmLayout l;
    l.mode = Mode::kSpectral;
    l.bands = bands;
    l.lambda_min = lambda_min;
    l.lambda_max = lambda_max;
    l.preset = "custom";
    return l;
}

FilmLayout FilmLayout::aov() {
    FilmLayout l;
    l.mode = Mode::kAov;
    l.bands = 0;
    l.preset = "aov";
    return l;
}

void FilmLayout::sample_values(const FilmSample& s, double* out) const {
    if (mode == Mode::kAov) {
        out[0] = s.aov.x;
        out[1] = s.aov.y;
        out[2] = s.aov.z;
        return;
    }
    const int nv = value_channels();
    for (int c = 0; c < nv; ++c) out[c] = 0.0;
    // Band index in double, so band edges are the exact decimal values of lambda_min/max (as
    // floats) and do not depend on the float rounding of band_width().
    const double lmin = lambda_min, lmax = lambda_max;
    const double inv_bw = bands / (lmax - lmin);  // 1 / Δλ_b, also bands per nm
    for (int i = 0; i < kSpectrumSamples; ++i) {
        const double pdf = s.wl.pdf[i];
        if (pdf == 0) continue;
        const double lambda = s.wl.lambda[i];
        const double w = double(s.L[i]) / (pdf * kSpectrumSamples);
        if (lambda >= lmin && lambda < lmax) {
            const int b = std::min(bands - 1, int((lambda - lmin) * inv_bw));
            out[b] += w * inv_bw;
        }
        const Vec3f bar = cie_xyz_bar_rounded(s.wl.lambda[i]);
        out[bands + 0] += double(bar.x) * w;
        out[bands + 1] += double(bar.y) * w;
        out[bands + 2] += double(bar.z) * w;
    }
}

}  // namespace tessera
