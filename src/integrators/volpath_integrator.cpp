// pbrt-v4's "volpath": unidirectional volumetric path tracing. Free flights by delta tracking
// against the majorant of the hero wavelength; the other three wavelengths are weighted by the
// spectral MIS of pbrt-v4's VolPathIntegrator (the path's pdfs for every wavelength, kept as
// ratios r_u (unidirectional) and r_l (light sampling) to the hero's, divide the estimate by
// their average, so chromatic media do not make wavelengths diverge). Shadow rays are ratio
// tracked through media and pass through "interface" surfaces. NEE + MIS at surface and medium
// vertices (balance heuristic, as pbrt-v4's volpath), Henyey–Greenstein phase sampling, emissive
// media (σ_a·Le), Russian roulette. Random numbers: per vertex from the bounce dimensions, per
// tracking step from media/medium.h's MediumDim streams, so renders are bit-reproducible.
#include <cmath>

#include "integrators/footprint.h"
#include "integrators/integrator.h"

namespace tessera {

namespace {

std::string fmt_spec(const SampledSpectrum& s) {
    return fmt::format("[{:.6g} {:.6g} {:.6g} {:.6g}]", s[0], s[1], s[2], s[3]);
}

SampledSpectrum exp_neg(const SampledSpectrum& s, float t) {
    SampledSpectrum r;
    for (int i = 0; i < kSpectrumSamples; ++i)
        r[i] = std::isinf(t) ? (s[i] > 0 ? 0.0f : 1.0f) : std::exp(-s[i] * t);
    return r;
}

SampledSpectrum clamp_zero(const SampledSpectrum& s) {
    SampledSpectrum r;
    for (int i = 0; i < kSpectrumSamples; ++i) r[i] = std::max(0.0f, s[i]);
    return r;
}

/// A tracking step may not loop forever on a degenerate scene (e.g. a ray trapped between
/// coincident interfaces): legs of one shadow ray beyond this count block it.
constexpr int kMaxShadowLegs = 4096;

class VolPathIntegrator final : public Integrator {
public:
    explicit VolPathIntegrator(int max_depth) : max_depth_(max_depth) {}
    std::string name() const override { return "volpath"; }

    void evaluate(const Scene& scene, const Ray& camera_ray, const SampleStream& rng,
                  FilmSample& out, PathTrace* trace) const override {
        SampledWavelengths& wl = out.wl;
        SampledSpectrum L(0.0f), beta(1.0f), r_u(1.0f), r_l(1.0f);
        Ray ray = camera_ray;
        ray.d = normalize(ray.d);
        PathFootprint footprint(scene.camera(), camera_ray);
        const Medium* medium = scene.camera_medium();
        const Material* absorbing = nullptr;  // Tessera's tinted glass, outside media
        bool specular_bounce = false;
        float eta_scale = 1;
        Vec3f prev_p = ray.o;
        uint32_t segment = 0;  // medium traversals so far (tracking stream index)
        const PowerLightSampler& lights = scene.light_sampler();
        for (int depth = 0;;) {
            SurfaceHit hit;
            const bool found = scene.intersect(ray, hit);
            const float t_max = found ? hit.t : kInfinity;
            if (medium) {
                bool scattered = false, terminated = false;
                MediumSampler u_dist(rng, MediumDim::kDistance, segment);
                MediumSampler u_event(rng, MediumDim::kEvent, segment);
                ++segment;
                const SampledSpectrum t_maj = sample_t_maj(
                    *medium, ray, t_max, wl, u_dist,
                    [&](const Vec3f& p, const MediumProperties& mp, const SampledSpectrum& sigma_maj,
                        const SampledSpectrum& T_maj) {
                        // Emission σ_a·Le, weighted by the unidirectional pdfs of all wavelengths.
                        if (depth < max_depth_ && !mp.Le.is_black()) {
                            const float pdf = sigma_maj[0] * T_maj[0];
                            const SampledSpectrum betap = beta * T_maj * (1 / pdf);
                            const SampledSpectrum r_e = r_u * sigma_maj * T_maj * (1 / pdf);
                            if (!r_e.is_black())
                                L += betap * mp.sigma_a * mp.Le * (1 / r_e.average());
                        }
                        const float p_absorb = mp.sigma_a[0] / sigma_maj[0];
                        const float p_scatter = mp.sigma_s[0] / sigma_maj[0];
                        const float u = u_event();
                        if (u < p_absorb) {
                            terminated = true;
                            TESSERA_TRACE(trace, "  medium: absorbed at t={:.6g}",
                                          length(p - ray.o));
                            return false;
                        }
                        if (u < p_absorb + p_scatter) {
                            if (depth++ >= max_depth_) {
                                terminated = true;
                                return false;
                            }
                            const int v = depth - 1;
                            const float pdf = T_maj[0] * mp.sigma_s[0];
                            beta *= T_maj * mp.sigma_s * (1 / pdf);
                            r_u *= T_maj * mp.sigma_s * (1 / pdf);
                            if (!beta.is_black() && !r_u.is_black()) {
                                const Vec3f wo = -ray.d;
                                L += sample_ld_medium(scene, p, wo, mp.phase, medium, wl, rng, v,
                                                      beta, r_u, trace);
                                Vec3f wi;
                                const float ppdf = mp.phase.sample(
                                    wo, rng.get(v, BounceDim::kBsdfU), rng.get(v, BounceDim::kBsdfV), wi);
                                if (!(ppdf > 0)) {
                                    terminated = true;
                                    return false;
                                }
                                // p/pdf = 1 for HG: beta is unchanged.
                                r_l = r_u * (1 / ppdf);
                                prev_p = p;
                                scattered = true;
                                ray.o = p;
                                ray.d = wi;
                                ray.tmin = 0;
                                footprint.drop();
                                specular_bounce = false;
                                TESSERA_TRACE(trace, "  medium: scattered at depth {} beta {}", depth,
                                              fmt_spec(beta));
                            }
                            return false;
                        }
                        // Null collision.
                        const SampledSpectrum sigma_n = clamp_zero(sigma_maj - mp.sigma_a - mp.sigma_s);
                        const float pdf = T_maj[0] * sigma_n[0];
                        beta *= T_maj * sigma_n * (pdf > 0 ? 1 / pdf : 0.0f);
                        if (pdf == 0) beta = SampledSpectrum(0.0f);
                        r_u *= T_maj * sigma_n * (pdf > 0 ? 1 / pdf : 0.0f);
                        r_l *= T_maj * sigma_maj * (pdf > 0 ? 1 / pdf : 0.0f);
                        return !beta.is_black() && !r_u.is_black();
                    });
                if (terminated || beta.is_black() || r_u.is_black()) break;
                if (scattered) continue;
                if (!(t_maj[0] > 0)) break;
                beta *= t_maj * (1 / t_maj[0]);
                r_u *= t_maj * (1 / t_maj[0]);
                r_l *= t_maj * (1 / t_maj[0]);
            } else if (absorbing) {
                const SampledSpectrum sigma = absorbing->absorption(wl);
                beta *= exp_neg(sigma, t_max);
            }
            if (!found) {
                for (const auto& inf : scene.infinite_lights()) {
                    const SampledSpectrum le = inf->Le(ray.d, wl);
                    if (le.is_black()) continue;
                    const Light* sampled = inf->sampled_light();
                    if (depth == 0 || specular_bounce || !sampled) {
                        L += beta * le * (1 / r_u.average());
                    } else {
                        const SampledSpectrum rl =
                            r_l * (lights.pmf(sampled) * inf->pdf_direction(ray.d));
                        L += beta * le * (1 / (r_u + rl).average());
                    }
                }
                TESSERA_TRACE(trace, "depth {}: ray escapes", depth);
                break;
            }
            const Vec3f wo = -ray.d;
            if (hit.light) {
                const SampledSpectrum le = hit.light->L(hit.sp, wo, wl);
                if (!le.is_black()) {
                    if (depth == 0 || specular_bounce) {
                        L += beta * le * (1 / r_u.average());
                    } else {
                        const float pl = lights.pmf(hit.light) * hit.light->pdf_li(prev_p, hit.sp);
                        L += beta * le * (1 / (r_u + r_l * pl).average());
                    }
                }
            }
            const Material* mat = hit.material;
            if (mat && mat->is_interface()) {
                // A medium boundary: continue straight on, no vertex (pbrt-v4 SkipIntersection).
                if (hit.media) medium = hit.media->towards(ray.d, hit.sp.ng);
                ray.o = offset_ray_origin(hit.sp.p, hit.sp.ng, ray.d);
                ray.tmin = 0;
                continue;
            }
            if (depth++ >= max_depth_ || !mat) break;
            const int v = depth - 1;
            footprint.at_hit(hit.sp);
            SurfacePoint mapped;
            const SurfacePoint& sp =
                mat->maps_shading() ? (mapped = mat->shading_point(hit.sp, wo)) : hit.sp;
            if (!mat->is_specular() && !lights.empty())
                L += sample_ld_surface(scene, sp, wo, *mat, medium, hit.media, wl, rng, v, beta,
                                       r_u, trace);
            prev_p = sp.p;
            BsdfSample bs;
            if (!mat->sample(sp, wo, rng.get(v, BounceDim::kBsdfComponent),
                             rng.get(v, BounceDim::kBsdfU), rng.get(v, BounceDim::kBsdfV), wl, bs))
                break;
            beta *= bs.f * (std::abs(dot(bs.wi, sp.ns)) / bs.pdf);
            footprint.after_bounce(sp, wo, bs);
            const float pdf = bs.pdf_is_proportional ? mat->pdf(sp, wo, bs.wi) : bs.pdf;
            r_l = r_u * (1 / pdf);
            specular_bounce = bs.specular;
            if (bs.transmission) {
                eta_scale *= sqr(bs.eta);
                const bool entering = dot(bs.wi, hit.sp.ng) < 0;
                absorbing = entering && mat->absorbs() ? mat : nullptr;
            }
            if (hit.media) medium = hit.media->towards(bs.wi, hit.sp.ng);
            ray.o = offset_ray_origin(sp.p, sp.ng, bs.wi);
            ray.d = bs.wi;
            ray.tmin = 0;
            TESSERA_TRACE(trace, "depth {}: surface '{}' wi sampled, beta {}", depth,
                          *hit.shape_name, fmt_spec(beta));
            if (beta.is_black()) break;
            const float rr = (beta * eta_scale * (1 / r_u.average())).max_value();
            if (rr < 1 && depth > 1) {
                const float q = std::max(0.0f, 1 - rr);
                if (rng.get(v, BounceDim::kRussianRoulette) < q) break;
                beta *= 1 / (1 - q);
            }
        }
        for (int i = 0; i < kSpectrumSamples; ++i)
            if (!std::isfinite(L[i])) L[i] = 0;
        out.L = L;
        TESSERA_TRACE(trace, "radiance L {}", fmt_spec(L));
    }

private:
    /// Ratio-tracked transmittance from `o` (in `medium`) to the light sample, through interface
    /// surfaces. Returns false when an opaque surface blocks it; otherwise multiplies T_ray, r_u,
    /// r_l by the walk's weights (pbrt-v4 SampleLd's loop).
    static bool transmittance(const Scene& scene, Vec3f o, const Medium* medium,
                              const LightSample& ls, const SampledWavelengths& wl,
                              const SampleStream& rng, int v, SampledSpectrum& T_ray,
                              SampledSpectrum& r_u, SampledSpectrum& r_l) {
        for (int leg = 0; leg < kMaxShadowLegs; ++leg) {
            Ray r;
            r.o = o;
            if (ls.at_infinity) {
                r.d = ls.wi;
                r.tmax = kInfinity;
            } else {
                const Vec3f to = ls.p_light - o;
                const float dist = length(to);
                if (!(dist > 0)) return true;
                r.d = to * (1 / dist);
                r.tmax = dist * (1 - 1e-4f);  // stop short of the light's surface
            }
            SurfaceHit hit;
            const bool found = scene.intersect(r, hit);
            if (found && hit.material && !hit.material->is_interface()) return false;
            if (medium) {
                const float t_max = found ? hit.t : r.tmax;
                MediumSampler u_dist(rng, MediumDim::kShadow, uint32_t(v), uint32_t(leg));
                MediumSampler u_rr(rng, MediumDim::kShadowRR, uint32_t(v), uint32_t(leg));
                const SampledSpectrum t_maj = sample_t_maj(
                    *medium, r, t_max, wl, u_dist,
                    [&](const Vec3f&, const MediumProperties& mp, const SampledSpectrum& sigma_maj,
                        const SampledSpectrum& T_maj) {
                        const SampledSpectrum sigma_n =
                            clamp_zero(sigma_maj - mp.sigma_a - mp.sigma_s);
                        const float pdf = T_maj[0] * sigma_maj[0];
                        T_ray *= T_maj * sigma_n * (1 / pdf);
                        r_l *= T_maj * sigma_maj * (1 / pdf);
                        r_u *= T_maj * sigma_n * (1 / pdf);
                        // Russian roulette on a low transmittance estimate.
                        const SampledSpectrum tr = T_ray * (1 / (r_l + r_u).average());
                        if (tr.max_value() < 0.05f) {
                            const float q = 0.75f;
                            if (u_rr() < q)
                                T_ray = SampledSpectrum(0.0f);
                            else
                                T_ray *= 1 / (1 - q);
                        }
                        return !T_ray.is_black();
                    });
                if (!(t_maj[0] > 0)) {
                    T_ray = SampledSpectrum(0.0f);
                } else {
                    T_ray *= t_maj * (1 / t_maj[0]);
                    r_l *= t_maj * (1 / t_maj[0]);
                    r_u *= t_maj * (1 / t_maj[0]);
                }
            }
            if (T_ray.is_black()) return false;
            if (!found) return true;
            if (hit.media) medium = hit.media->towards(r.d, hit.sp.ng);
            o = offset_ray_origin(hit.sp.p, hit.sp.ng, r.d);
        }
        return false;
    }

    /// The light-sampled estimate at a vertex with scattering value f_hat and pdf scatter_pdf
    /// for the light sample ls (pbrt-v4 SampleLd's end).
    static SampledSpectrum light_term(const Scene& scene, const Vec3f& o, const Medium* medium,
                                      const LightSample& ls, float light_pmf,
                                      const SampledSpectrum& f_hat, float scatter_pdf,
                                      const SampledWavelengths& wl, const SampleStream& rng, int v,
                                      const SampledSpectrum& beta, const SampledSpectrum& r_p) {
        SampledSpectrum T_ray(1.0f), r_u(1.0f), r_l(1.0f);
        if (!transmittance(scene, o, medium, ls, wl, rng, v, T_ray, r_u, r_l))
            return SampledSpectrum(0.0f);
        const float p_l = light_pmf * ls.pdf;
        r_l *= r_p * p_l;
        r_u *= r_p * scatter_pdf;
        const SampledSpectrum c = beta * f_hat * T_ray * ls.L;
        return ls.delta ? c * (1 / r_l.average()) : c * (1 / (r_l + r_u).average());
    }

    SampledSpectrum sample_ld_surface(const Scene& scene, const SurfacePoint& sp, const Vec3f& wo,
                                      const Material& mat, const Medium* medium,
                                      const MediumInterface* media, const SampledWavelengths& wl,
                                      const SampleStream& rng, int v, const SampledSpectrum& beta,
                                      const SampledSpectrum& r_p, PathTrace* trace) const {
        float pmf = 0;
        const PowerLightSampler& lights = scene.light_sampler();
        const Light* light = lights.sample(rng.get(v, BounceDim::kLightSelect), pmf);
        LightSample ls;
        if (!light || !light->sample_li(sp.p, rng.get(v, BounceDim::kLightU),
                                        rng.get(v, BounceDim::kLightV), wl, ls))
            return SampledSpectrum(0.0f);
        if (!(ls.pdf > 0) || ls.L.is_black()) return SampledSpectrum(0.0f);
        const SampledSpectrum f = mat.f(sp, wo, ls.wi, wl) * std::abs(dot(ls.wi, sp.ns));
        if (f.is_black()) return SampledSpectrum(0.0f);
        const float scatter_pdf = mat.pdf(sp, wo, ls.wi);
        const Medium* m = media ? media->towards(ls.wi, sp.ng) : medium;
        const SampledSpectrum c =
            light_term(scene, offset_ray_origin(sp.p, sp.ng, ls.wi), m, ls, pmf, f, scatter_pdf,
                       wl, rng, v, beta, r_p);
        TESSERA_TRACE(trace, "  NEE (surface): {} contributes {}", light->name(), fmt_spec(c));
        return c;
    }

    SampledSpectrum sample_ld_medium(const Scene& scene, const Vec3f& p, const Vec3f& wo,
                                     const HGPhaseFunction& phase, const Medium* medium,
                                     const SampledWavelengths& wl, const SampleStream& rng, int v,
                                     const SampledSpectrum& beta, const SampledSpectrum& r_p,
                                     PathTrace* trace) const {
        float pmf = 0;
        const PowerLightSampler& lights = scene.light_sampler();
        if (lights.empty()) return SampledSpectrum(0.0f);
        const Light* light = lights.sample(rng.get(v, BounceDim::kLightSelect), pmf);
        LightSample ls;
        if (!light || !light->sample_li(p, rng.get(v, BounceDim::kLightU),
                                        rng.get(v, BounceDim::kLightV), wl, ls))
            return SampledSpectrum(0.0f);
        if (!(ls.pdf > 0) || ls.L.is_black()) return SampledSpectrum(0.0f);
        const float ph = phase.p(wo, ls.wi);
        if (!(ph > 0)) return SampledSpectrum(0.0f);
        const SampledSpectrum c = light_term(scene, p, medium, ls, pmf, SampledSpectrum(ph), ph, wl,
                                             rng, v, beta, r_p);
        TESSERA_TRACE(trace, "  NEE (medium): {} contributes {}", light->name(), fmt_spec(c));
        return c;
    }

    int max_depth_;
};

}  // namespace

std::unique_ptr<Integrator> make_volpath_integrator(int max_depth) {
    return std::make_unique<VolPathIntegrator>(max_depth);
}

}  // namespace tessera
