// Helpers the material unit tests share: a flat surface point, directions from spherical
// angles, grey constant textures.
#pragma once

#include <cmath>
#include <memory>

#include "materials/texture.h"

namespace tessera {

/// A point of the plane z = 0 (normal +z, uv (½, ½)), at p.
inline SurfacePoint flat_point(const Vec3f& p = {0, 0, 0}) {
    SurfacePoint sp;
    sp.p = p;
    sp.ng = sp.ns = {0, 0, 1};
    sp.uv = {0.5f, 0.5f};
    return sp;
}

/// Unit direction at polar angle theta from +z and azimuth phi.
inline Vec3f spherical(double theta, double phi) {
    return {float(std::sin(theta) * std::cos(phi)), float(std::sin(theta) * std::sin(phi)),
            float(std::cos(theta))};
}

/// A texture of the constant spectrum v.
inline SpectrumTexturePtr constant_tex(float v) {
    return std::make_shared<ConstantSpectrumTexture>(std::make_shared<ConstantSpectrum>(v));
}

}  // namespace tessera
