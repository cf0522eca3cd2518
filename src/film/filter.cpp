// The four reconstruction filters (pbrt-v4 definitions) and their 1D lookup table.
//
// Filter parameters (pbrt-v4 `PixelFilter` names; one radius for x and y):
//   box       radius 0.5        f1(x) = 1 for |x| < r
//   tent      radius 2          f1(x) = max(0, r − |x|)          ("triangle" is the pbrt name)
//   gaussian  radius 1.5, sigma 0.5   f1(x) = max(0, g(x) − g(r)), g = normal density N(0, σ²)
//   mitchell  radius 2, B = C = 1/3   f1(x) = M(2x / r), M the Mitchell–Netravali cubic on |t| < 2
// The filters are not normalised (the film divides by Σw); mitchell has negative lobes.
//
// Table accuracy (FilterTable, 1024 entries over [0, r], linear interpolation): the
// interpolation error is at most h²/8 · max|f1''| with h = r / 1023, plus float rounding.
// Measured over 10⁵ points (tests/unit/film_filter_test.cpp), relative to the filter's peak:
//   box 0 (exact), tent 6.0e-8 (rounding only), gaussian 1.1e-6, mitchell 2.2e-6;
// the test asserts 1e-5 for every filter.
#include "film/filter.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tessera {

namespace {

class BoxFilter final : public Filter {
  public:
    explicit BoxFilter(float r) : r_(r) {}
    float eval_1d(float x) const override { return std::abs(x) < r_ ? 1.0f : 0.0f; }
    float radius() const override { return r_; }
    std::string name() const override { return "box"; }
    float edge_value() const override { return 1.0f; }

  private:
    float r_;
};

class TentFilter final : public Filter {
  public:
    explicit TentFilter(float r) : r_(r) {}
    float eval_1d(float x) const override { return std::max(0.0f, r_ - std::abs(x)); }
    float radius() const override { return r_; }
    std::string name() const override { return "tent"; }

  private:
    float r_;
};

double normal_density(double x, double sigma) {
    return std::exp(-x * x / (2 * sigma * sigma)) / (sigma * std::sqrt(2 * M_PI));
}

class GaussianFilter final : public Filter {
  public:
    GaussianFilter(float r, float sigma) : r_(r), sigma_(sigma), g_r_(normal_density(r, sigma)) {}
    float eval_1d(float x) const override {
        if (std::abs(x) >= r_) return 0.0f;
        return float(std::max(0.0, normal_density(x, sigma_) - g_r_));
    }
    float radius() const override { return r_; }
    std::string name() const override { return "gaussian"; }

  private:
    float r_;
    double sigma_;
    double g_r_;  // subtracted so the profile reaches 0 at the radius (pbrt-v4)
};

class MitchellFilter final : public Filter {
  public:
    MitchellFilter(float r, double b, double c) : r_(r), b_(b), c_(c) {}
    float eval_1d(float x) const override {
        if (std::abs(x) >= r_) return 0.0f;
        return float(mitchell(2.0 * double(x) / r_));
    }
    float radius() const override { return r_; }
    std::string name() const override { return "mitchell"; }

  private:
    // Mitchell & Netravali 1988, support |t| < 2; integrates to 1 over it for any B, C.
    double mitchell(double t) const {
        t = std::abs(t);
        if (t < 1)
            return ((12 - 9 * b_ - 6 * c_) * t * t * t + (-18 + 12 * b_ + 6 * c_) * t * t +
                    (6 - 2 * b_)) /
                   6;
        if (t < 2)
            return ((-b_ - 6 * c_) * t * t * t + (6 * b_ + 30 * c_) * t * t +
                    (-12 * b_ - 48 * c_) * t + (8 * b_ + 24 * c_)) /
                   6;
        return 0;
    }
    float r_;
    double b_, c_;
};

}  // namespace

std::unique_ptr<Filter> make_filter(const std::string& name, float radius, float sigma) {
    if (!std::isfinite(radius))
        throw std::invalid_argument("filter '" + name + "': radius must be finite");
    const bool dflt = radius <= 0;
    if (name == "box") return std::make_unique<BoxFilter>(dflt ? 0.5f : radius);
    if (name == "tent" || name == "triangle")
        return std::make_unique<TentFilter>(dflt ? 2.0f : radius);
    if (name == "gaussian") {
        if (!(sigma > 0) || !std::isfinite(sigma))
            throw std::invalid_argument("filter 'gaussian': sigma must be positive");
        return std::make_unique<GaussianFilter>(dflt ? 1.5f : radius, sigma);
    }
    if (name == "mitchell")
        return std::make_unique<MitchellFilter>(dflt ? 2.0f : radius, 1.0 / 3.0, 1.0 / 3.0);
    throw std::invalid_argument("unknown filter '" + name +
                                "' (expected box, tent, triangle, gaussian or mitchell)");
}

int filter_border(float radius) {
    // Mitsuba's ImageBlock rule: a sample in [x0, x1) reaches centres i + 0.5 in (x0 − r, x1 + r).
    return std::max(0, int(std::ceil(double(radius) - 0.5)));
}

FilterTable::FilterTable(const Filter& f)
    : radius_(f.radius()), edge_(f.edge_value()), table_(kTableSize) {
    if (!(radius_ > 0)) throw std::invalid_argument("FilterTable: filter radius must be positive");
    const double step = double(radius_) / (kTableSize - 1);
    inv_step_ = float((kTableSize - 1) / double(radius_));
    for (int k = 0; k < kTableSize - 1; ++k) table_[k] = f.eval_1d(float(k * step));
    // The last node is the left limit at r (1 for box, 0 for the continuous filters), so that the
    // interval before it interpolates towards the value inside the support.
    table_[kTableSize - 1] = f.edge_value();
}

float FilterTable::eval_1d(float x) const {
    const float ax = std::abs(x);
    if (!(ax < radius_)) return 0.0f;
    const float u = ax * inv_step_;
    int i = int(u);
    if (i > kTableSize - 2) i = kTableSize - 2;  // u may round up to kTableSize − 1
    const float t = u - float(i);
    return table_[i] + t * (table_[i + 1] - table_[i]);
}

}  // namespace tessera
