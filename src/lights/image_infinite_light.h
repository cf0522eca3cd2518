// pbrt-v4's image "infinite" light: an environment map in pbrt-v4's equal-area octahedral
// parameterisation (square images), importance-sampled by texel luminance.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "core/transform.h"
#include "lights/light.h"

namespace tessera {

/// pbrt-v4's EqualAreaSquareToSphere (Clarberg's equal-area octahedral map): uv in [0,1]² → unit
/// direction; its Jacobian is constant, so a uv density p maps to p/(4π) per steradian.
Vec3f equal_area_square_to_sphere(float u, float v);
/// The inverse map: unit direction → uv in [0,1]².
Vec2f equal_area_sphere_to_square(const Vec3f& d);

class ImageInfiniteLight final : public Light, public InfiniteLight {
public:
    /// rgb: linear sRGB texels, row-major, row 0 = v near 0 (the file's first row), size n×n.
    /// Each texel's emission is pbrt-v4's RGBIlluminantSpectrum(rgb) times `scale` (the builder
    /// folds in 1/Σȳ·D65n). world_from_light: the CTM at the LightSource directive.
    ImageInfiniteLight(std::vector<std::array<float, 3>> rgb, int n, float scale,
                       const Transform& world_from_light, float scene_radius);

    /// Nearest-texel emission (pbrt-v4's ImageLe).
    SampledSpectrum Le(const Vec3f& w, const SampledWavelengths& wl) const override;
    /// Illuminance of an upward (+z, light space) unoccluded patch under the map with texel
    /// luminances 0.2126 R + 0.7152 G + 0.0722 B (before any scale).
    static double upper_hemisphere_illuminance(const std::vector<std::array<float, 3>>& rgb, int n);
    bool sample_li(const Vec3f& ref, float u0, float u1, const SampledWavelengths& wl,
                   LightSample& out) const override;
    /// Solid-angle pdf of sampling direction w (world, unit).
    float pdf_direction(const Vec3f& w) const override;
    const Light* sampled_light() const override { return this; }
    bool is_delta() const override { return false; }
    float power() const override { return power_; }
    std::string name() const override { return "infinite (image)"; }

private:
    SampledSpectrum texel(int x, int y, const SampledWavelengths& wl) const;

    int n_;
    float scale_;
    std::vector<Vec3f> texels_;  ///< max(rgb, 0) per texel
    Transform world_from_light_, light_from_world_;
    std::vector<double> marginal_;     ///< cdf over rows, n + 1 entries
    std::vector<double> conditional_;  ///< per row cdf over columns, n × (n + 1)
    std::vector<float> pdf_;           ///< uv density per texel
    float power_;
};

}  // namespace tessera
