// Spectral textures: what a material parameter evaluates to at a surface point. Immutable,
// thread-safe. Constant now; image and procedural textures plug in behind the same interface.
#pragma once

#include <memory>

#include "geometry/shape.h"
#include "spectral/spectrum.h"

namespace tessera {

class SpectrumTexture {
public:
    virtual ~SpectrumTexture() = default;
    /// Value at the path's wavelengths at surface point sp.
    virtual SampledSpectrum eval(const SurfacePoint& sp, const SampledWavelengths& wl) const = 0;
};
using SpectrumTexturePtr = std::shared_ptr<const SpectrumTexture>;

class ConstantSpectrumTexture final : public SpectrumTexture {
public:
    explicit ConstantSpectrumTexture(SpectrumPtr s) : s_(std::move(s)) {}
    SampledSpectrum eval(const SurfacePoint&, const SampledWavelengths& wl) const override {
        return s_->sample(wl);
    }
    const SpectrumPtr& spectrum() const { return s_; }

private:
    SpectrumPtr s_;
};

}  // namespace tessera
