// Chooses one light per NEE sample with probability proportional to its power (pbrt-v4's
// "power" light sampler). Immutable after construction; thread-safe.
#pragma once

#include <unordered_map>
#include <vector>

#include "lights/light.h"

namespace tessera {

class PowerLightSampler {
public:
    explicit PowerLightSampler(const std::vector<const Light*>& lights);
    /// Light for u in [0,1) and its probability; nullptr when there are no lights.
    const Light* sample(float u, float& pmf) const;
    /// Probability that sample() returns `light` (0 if unknown).
    float pmf(const Light* light) const;
    bool empty() const { return lights_.empty(); }

private:
    std::vector<const Light*> lights_;
    std::vector<double> cdf_;  ///< cdf_[i] = Σ_{j<=i} p_j, cdf_.back() == 1
    std::unordered_map<const Light*, float> pmf_;
};

}  // namespace tessera
