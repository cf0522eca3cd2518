// Pixel reconstruction filters (pbrt-v4 definitions), separable: f(x, y) = f1(x)·f1(y).
// The splatter evaluates them through a precomputed 1D table (the thesis precomputes kernels).
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace tessera {

class Filter {
  public:
    virtual ~Filter() = default;
    /// 1D profile f1(x); 0 for |x| >= radius(). May be negative (mitchell).
    virtual float eval_1d(float x) const = 0;
    /// Half-width of the support in pixels (same in x and y).
    virtual float radius() const = 0;
    virtual std::string name() const = 0;
    /// Left limit of f1 at x -> radius(). 0 for the continuous filters, 1 for box. The splatter
    /// uses it for a pixel centre exactly at +radius so that box supports tile the plane (a
    /// sample on a pixel edge belongs to exactly one pixel).
    virtual float edge_value() const { return 0.0f; }
    float eval(float x, float y) const { return eval_1d(x) * eval_1d(y); }
};

/// box (default radius 0.5), tent/"triangle" (default 2), gaussian (radius 1.5, sigma 0.5:
/// g(x) − g(r) clamped at 0), mitchell (B = C = 1/3, radius 2). radius <= 0 selects the default.
/// Throws std::invalid_argument naming the filter when unknown.
std::unique_ptr<Filter> make_filter(const std::string& name, float radius = 0, float sigma = 0.5f);

/// Border in pixels a tile needs so that every splat of a sample inside its window lands in the
/// tile: pixels whose centre lies within radius of a point of the window.
int filter_border(float radius);

/// Tabulated 1D profile: kTableSize entries over [0, radius], linear interpolation.
/// Matches the analytic filter to the tolerance documented in filter.cpp (tested).
/// Immutable after construction, so safe to share between threads.
class FilterTable {
  public:
    static constexpr int kTableSize = 1024;
    explicit FilterTable(const Filter& f);
    float radius() const { return radius_; }
    /// Deterministic pure function of |x|; 0 for |x| >= radius().
    float eval_1d(float x) const;
    /// Weight the splatter gives a pixel centre at offset x = centre − p: eval_1d(x), except
    /// that x == +radius() gives the filter's edge_value() (so the support is (−r, r]).
    float splat_weight_1d(float x) const { return x == radius_ ? edge_ : eval_1d(x); }

  private:
    float radius_;
    float edge_;
    float inv_step_;
    std::vector<float> table_;
};

}  // namespace tessera
