// Power-proportional discrete light selection by binary search in a CDF.
#include "lights/light_sampler.h"

#include <algorithm>

namespace tessera {

PowerLightSampler::PowerLightSampler(const std::vector<const Light*>& lights) {
    double total = 0;
    std::vector<double> w;
    for (const Light* l : lights) {
        const double p = std::max(0.0f, l->power());
        if (p > 0) {
            lights_.push_back(l);
            w.push_back(p);
            total += p;
        }
    }
    double acc = 0;
    for (size_t i = 0; i < lights_.size(); ++i) {
        acc += w[i];
        cdf_.push_back(i + 1 == lights_.size() ? 1.0 : acc / total);
        pmf_[lights_[i]] = float(w[i] / total);
    }
}

const Light* PowerLightSampler::sample(float u, float& pmf) const {
    if (lights_.empty()) return nullptr;
    const size_t i = std::min<size_t>(
        std::upper_bound(cdf_.begin(), cdf_.end(), double(u)) - cdf_.begin(), lights_.size() - 1);
    pmf = pmf_.at(lights_[i]);
    return lights_[i];
}

float PowerLightSampler::pmf(const Light* light) const {
    const auto it = pmf_.find(light);
    return it == pmf_.end() ? 0.0f : it->second;
}

}  // namespace tessera
