// Default solid-angle sampling for shapes: area sampling converted to solid angle measure;
// the area → solid angle conversion and bounds padding shared by analytic shapes.
#include "geometry/shape.h"

#include <algorithm>
#include <cmath>

namespace tessera {

bool Shape::sample_solid_angle(const Vec3f& ref, float u0, float u1, ShapeSample& out) const {
    out = sample_area(u0, u1);
    const Vec3f d = out.sp.p - ref;
    const float dist2 = length_squared(d);
    if (dist2 == 0) return false;
    const float cos_l = std::abs(dot(out.sp.ng, d)) / std::sqrt(dist2);
    if (cos_l == 0) return false;
    out.pdf *= dist2 / cos_l;
    return std::isfinite(out.pdf);
}

float Shape::pdf_solid_angle(const Vec3f& ref, const SurfacePoint& on) const {
    const Vec3f d = on.p - ref;
    const float dist2 = length_squared(d);
    const float cos_l = std::abs(dot(on.ng, d)) / std::sqrt(dist2);
    if (cos_l == 0) return 0;
    return dist2 / (cos_l * area());
}

float area_to_solid_angle(const Vec3f& ref, const SurfacePoint& on, float pdf_area) {
    const Vec3f d = on.p - ref;
    const float dist2 = length_squared(d);
    if (dist2 == 0) return 0;
    const float cos_l = std::abs(dot(on.ng, d)) / std::sqrt(dist2);
    if (cos_l == 0) return 0;
    return pdf_area * dist2 / cos_l;
}

void pad_bounds(Vec3f& lo, Vec3f& hi) {
    for (int k = 0; k < 3; ++k) {
        const float pad = 1e-5f * std::max(1.0f, std::max(std::abs(lo[k]), std::abs(hi[k])));
        lo[k] -= pad;
        hi[k] += pad;
    }
}

}  // namespace tessera
