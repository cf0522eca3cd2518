// Image environment light: equal-area octahedral lookups, texel spectra through the sRGB
// RGB → spectrum table, and piecewise-constant importance sampling.
#include "lights/image_infinite_light.h"

#include <algorithm>
#include <cmath>

#include "spectral/rgb_spectrum.h"

namespace tessera {

namespace {
/// Luminance of a linear sRGB texel (its Y before any scale), clamped at 0, computed in T.
template <typename T>
T texel_luminance(const std::array<float, 3>& c) {
    return std::max(T(0), T(0.2126) * c[0] + T(0.7152) * c[1] + T(0.0722) * c[2]);
}
}  // namespace

Vec3f equal_area_square_to_sphere(float px, float py) {
    const float u = 2 * px - 1, v = 2 * py - 1;
    const float up = std::abs(u), vp = std::abs(v);
    const float signed_distance = 1 - (up + vp);
    const float d = std::abs(signed_distance);
    const float r = 1 - d;
    const float phi = (r == 0 ? 1 : (vp - up) / r + 1) * kPi / 4;
    const float z = std::copysign(1 - r * r, signed_distance);
    const float cos_phi = std::copysign(std::cos(phi), u);
    const float sin_phi = std::copysign(std::sin(phi), v);
    const float s = r * safe_sqrt(2 - r * r);
    return {cos_phi * s, sin_phi * s, z};
}

Vec2f equal_area_sphere_to_square(const Vec3f& d) {
    const float x = std::abs(d.x), y = std::abs(d.y), z = std::abs(d.z);
    const float r = safe_sqrt(1 - z);
    const float a = std::max(x, y);
    float b = std::min(x, y);
    b = a == 0 ? 0 : b / a;
    float phi = std::atan(b) * 2 / kPi;
    if (x < y) phi = 1 - phi;
    float v = phi * r;
    float u = r - v;
    if (d.z < 0) {
        std::swap(u, v);
        u = 1 - u;
        v = 1 - v;
    }
    u = std::copysign(u, d.x);
    v = std::copysign(v, d.y);
    return {(u + 1) / 2, (v + 1) / 2};
}

ImageInfiniteLight::ImageInfiniteLight(std::vector<std::array<float, 3>> rgb, int n, float scale,
                                       const Transform& world_from_light, float scene_radius)
    : n_(n),
      scale_(scale),
      world_from_light_(world_from_light),
      light_from_world_(world_from_light.inverse()) {
    // Texel emission: pbrt-v4's RGBIlluminantSpectrum(max(rgb, 0)) in sRGB (the image's colour
    // space), looked up per evaluation: 2m · ρ_{rgb/2m} · D65n, times scale.
    texels_.resize(size_t(n) * n);
    std::vector<float> lum(size_t(n) * n);
    for (size_t i = 0; i < texels_.size(); ++i) {
        const auto& c = rgb[i];
        texels_[i] = Vec3f(std::max(0.0f, c[0]), std::max(0.0f, c[1]), std::max(0.0f, c[2]));
        lum[i] = texel_luminance<float>(c);
    }
    // Piecewise-constant density over the square ∝ luminance (plus a floor so no direction with
    // emission has zero density).
    double total = 0;
    for (float l : lum) total += l;
    const double floor = total > 0 ? 1e-3 * total / double(lum.size()) : 1.0;
    std::vector<double> w(lum.size());
    for (size_t i = 0; i < w.size(); ++i) w[i] = lum[i] + floor;
    marginal_.assign(size_t(n) + 1, 0);
    conditional_.assign(size_t(n) * (n + 1), 0);
    std::vector<double> row(static_cast<size_t>(n), 0.0);
    for (int y = 0; y < n; ++y) {
        double* c = &conditional_[size_t(y) * (n + 1)];
        for (int x = 0; x < n; ++x) c[x + 1] = c[x] + w[size_t(y) * n + x];
        row[size_t(y)] = c[n];
        for (int x = 1; x <= n; ++x) c[x] = row[size_t(y)] > 0 ? c[x] / row[size_t(y)] : double(x) / n;
        c[n] = 1;
    }
    for (int y = 0; y < n; ++y) marginal_[size_t(y) + 1] = marginal_[size_t(y)] + row[size_t(y)];
    const double sum = marginal_[size_t(n)];
    for (auto& m : marginal_) m /= sum;
    marginal_[size_t(n)] = 1;
    pdf_.resize(w.size());
    for (size_t i = 0; i < w.size(); ++i) pdf_[i] = float(w[i] / sum * double(n) * n);
    // Power for light selection: π r² times the mean emitted luminance (as pbrt-v4's estimate).
    double mean = 0;
    for (size_t i = 0; i < lum.size(); ++i) mean += lum[i];
    power_ = float(kPi * scene_radius * scene_radius * scale * 4 * kPi * mean / double(lum.size()));
}

SampledSpectrum ImageInfiniteLight::texel(int x, int y, const SampledWavelengths& wl) const {
    x = std::clamp(x, 0, n_ - 1);
    y = std::clamp(y, 0, n_ - 1);
    return sample_rgb_illuminant(RgbColorSpace::srgb(), texels_[size_t(y) * n_ + x], wl) * scale_;
}

SampledSpectrum ImageInfiniteLight::Le(const Vec3f& w, const SampledWavelengths& wl) const {
    // The nearest texel, as pbrt-v4's ImageLe (LookupNearestChannel): the emission is exactly the
    // piecewise-constant function that the sampling density follows.
    const Vec2f uv = equal_area_sphere_to_square(normalize(light_from_world_.vector(w)));
    return texel(int(uv.x * n_), int(uv.y * n_), wl);
}

double ImageInfiniteLight::upper_hemisphere_illuminance(const std::vector<std::array<float, 3>>& rgb,
                                                        int n) {
    // Σ luminance · ∫ cos⁺ dω over each texel; the map is equal-area, so each of k×k sub-texel
    // points carries 4π/(n²k²) sr (texels cut by the horizon are integrated by their points).
    constexpr int k = 4;
    double e = 0;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const double lum = texel_luminance<double>(rgb[size_t(y) * n + x]);
            if (!(lum > 0)) continue;
            double cos_sum = 0;
            for (int j = 0; j < k; ++j)
                for (int i = 0; i < k; ++i)
                    cos_sum += std::max(0.0f, equal_area_square_to_sphere((x + (i + 0.5f) / k) / n,
                                                                          (y + (j + 0.5f) / k) / n).z);
            e += lum * cos_sum;
        }
    return e * 4 * kPi / (double(n) * n * k * k);
}

bool ImageInfiniteLight::sample_li(const Vec3f&, float u0, float u1, const SampledWavelengths& wl,
                                   LightSample& out) const {
    const int y = std::min<int>(
        int(std::upper_bound(marginal_.begin(), marginal_.end(), double(u0)) - marginal_.begin()) - 1,
        n_ - 1);
    const double* c = &conditional_[size_t(y) * (n_ + 1)];
    const int x =
        std::min<int>(int(std::upper_bound(c, c + n_ + 1, double(u1)) - c) - 1, n_ - 1);
    // Position inside the texel from the remainders of u0, u1 (keeps the stratification).
    const double ry = (u0 - marginal_[size_t(y)]) / std::max(1e-300, marginal_[size_t(y) + 1] - marginal_[size_t(y)]);
    const double rx = (u1 - c[x]) / std::max(1e-300, c[x + 1] - c[x]);
    const float u = float((x + std::clamp(rx, 0.0, 0.999999)) / n_);
    const float v = float((y + std::clamp(ry, 0.0, 0.999999)) / n_);
    const Vec3f wl_dir = equal_area_square_to_sphere(u, v);
    out.wi = normalize(world_from_light_.vector(wl_dir));
    out.pdf = pdf_[size_t(y) * n_ + x] / (4 * kPi);
    out.L = Le(out.wi, wl);
    out.delta = false;
    out.at_infinity = true;
    return out.pdf > 0 && !out.L.is_black();
}

float ImageInfiniteLight::pdf_direction(const Vec3f& w) const {
    const Vec2f uv = equal_area_sphere_to_square(normalize(light_from_world_.vector(w)));
    const int x = std::clamp(int(uv.x * n_), 0, n_ - 1), y = std::clamp(int(uv.y * n_), 0, n_ - 1);
    return pdf_[size_t(y) * n_ + x] / (4 * kPi);
}

}  // namespace tessera
