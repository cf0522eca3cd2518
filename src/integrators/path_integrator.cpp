// Unidirectional path tracing with next-event estimation and BSDF sampling combined by the power
// heuristic, Russian roulette, and pbrt-v4's depth rule (shared/PBRT_SEMANTICS.md § f); the
// `direct` integrator (Whitted-style, all lights, specular recursion) and the debug AOVs.
#include <cmath>
#include <stdexcept>

#include "integrators/footprint.h"
#include "integrators/integrator.h"
#include "spectral/color.h"

namespace tessera {

namespace {

float power_heuristic(float fa, float fb) {
    const float a = fa * fa, b = fb * fb;
    if (std::isinf(a)) return 1;
    return a + b > 0 ? a / (a + b) : 0;
}

/// Beer–Lambert attenuation of a segment of length t (∞: the ray escaped from inside, so it is
/// absorbed entirely) through an absorbing material's interior.
void attenuate_inside(const Material& inside, const SampledWavelengths& wl, float t,
                      SampledSpectrum& beta) {
    const SampledSpectrum sigma = inside.absorption(wl);
    for (int i = 0; i < kSpectrumSamples; ++i)
        beta[i] *= std::isinf(t) ? 0.0f : std::exp(-sigma[i] * t);
}

Ray spawn_ray(const SurfacePoint& sp, const Vec3f& dir) {
    Ray r;
    r.o = offset_ray_origin(sp.p, sp.ng, dir);
    r.d = dir;
    return r;
}

std::string fmt_spec(const SampledSpectrum& s) {
    return fmt::format("[{:.6g} {:.6g} {:.6g} {:.6g}]", s[0], s[1], s[2], s[3]);
}
std::string fmt_vec(const Vec3f& v) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", v.x, v.y, v.z); }

/// pbrt-v4 "path".
class PathIntegrator final : public Integrator {
public:
    explicit PathIntegrator(int max_depth) : max_depth_(max_depth) {}
    std::string name() const override { return "path"; }

    void evaluate(const Scene& scene, const Ray& camera_ray, const SampleStream& rng,
                  FilmSample& out, PathTrace* trace) const override {
        SampledWavelengths& wl = out.wl;
        SampledSpectrum L(0.0f), beta(1.0f);
        Ray ray = camera_ray;
        PathFootprint footprint(scene.camera(), camera_ray);
        bool specular_bounce = false;
        float eta_scale = 1;
        float prev_bsdf_pdf = 0;
        Vec3f prev_p;
        const Material* inside = nullptr;  // absorbing material the ray travels through
        const PowerLightSampler& lights = scene.light_sampler();
        for (int depth = 0;;) {
            SurfaceHit hit;
            const bool found = scene.intersect(ray, hit);
            if (inside) {
                attenuate_inside(*inside, wl, found ? hit.t : kInfinity, beta);
                TESSERA_TRACE(trace, "  absorption over {:.6g}: beta {}", found ? hit.t : kInfinity,
                              fmt_spec(beta));
            }
            if (!found) {
                for (const auto& inf : scene.infinite_lights()) {
                    SampledSpectrum le = beta * inf->Le(ray.d, wl);
                    const Light* sampled = inf->sampled_light();
                    if (sampled && depth > 0 && !specular_bounce) {
                        // An environment map is also sampled by NEE: weight this BSDF hit.
                        const float pl = lights.pmf(sampled) * inf->pdf_direction(ray.d);
                        le *= power_heuristic(prev_bsdf_pdf, pl);
                    }
                    L += le;
                    TESSERA_TRACE(trace, "escape: infinite light Le*beta*w {}", fmt_spec(le));
                }
                TESSERA_TRACE(trace, "depth {}: ray escapes", depth);
                break;
            }
            TESSERA_TRACE(trace, "depth {}: hit '{}' prim {} at {} t={:.6g} n={} material {}",
                          depth, *hit.shape_name, hit.prim_id, fmt_vec(hit.sp.p), hit.t,
                          fmt_vec(hit.sp.ng), hit.material ? hit.material->name() : "none");
            const Vec3f wo = -ray.d;
            if (hit.light) {
                const SampledSpectrum le = hit.light->L(hit.sp, wo, wl);
                if (!le.is_black()) {
                    float w = 1;
                    if (depth > 0 && !specular_bounce) {
                        const float pl = lights.pmf(hit.light) * hit.light->pdf_li(prev_p, hit.sp);
                        w = power_heuristic(prev_bsdf_pdf, pl);
                        TESSERA_TRACE(trace, "  emission hit: light pdf {:.6g} bsdf pdf {:.6g} MIS w {:.6g}",
                                      pl, prev_bsdf_pdf, w);
                    }
                    L += beta * le * w;
                    TESSERA_TRACE(trace, "  emitted Le {} contributes {}", fmt_spec(le),
                                  fmt_spec(beta * le * w));
                }
            }
            if (hit.material && hit.material->is_interface()) {
                // pbrt-v4: a medium boundary is passed through, not counted as a bounce, and
                // an emitter seen through it gets no MIS weight.
                specular_bounce = true;
                ray = spawn_ray(hit.sp, ray.d);
                continue;
            }
            if (depth++ == max_depth_) {
                TESSERA_TRACE(trace, "  max depth {} reached", max_depth_);
                break;
            }
            const Material* mat = hit.material;
            if (!mat) break;
            footprint.at_hit(hit.sp);
            SurfacePoint mapped;  // bump/normal maps replace the shading frame
            const SurfacePoint& sp =
                mat->maps_shading() ? (mapped = mat->shading_point(hit.sp, wo)) : hit.sp;
            const int d = depth - 1;
            // Next-event estimation: one light chosen by power.
            if (!mat->is_specular() && !lights.empty()) {
                float pmf = 0;
                const Light* light = lights.sample(rng.get(d, BounceDim::kLightSelect), pmf);
                LightSample ls;
                if (light && light->sample_li(sp.p, rng.get(d, BounceDim::kLightU),
                                              rng.get(d, BounceDim::kLightV), wl, ls)) {
                    const SampledSpectrum f = mat->f(sp, wo, ls.wi, wl) * std::abs(dot(ls.wi, sp.ns));
                    const bool visible = !f.is_black() && scene.unoccluded(sp.p, sp.ng, ls);
                    if (visible) {
                        const float pl = pmf * ls.pdf;
                        float w = 1;
                        float pb = 0;
                        if (!ls.delta) {
                            pb = mat->pdf(sp, wo, ls.wi);
                            w = power_heuristic(pl, pb);
                        }
                        const SampledSpectrum c = beta * f * ls.L * (w / pl);
                        L += c;
                        TESSERA_TRACE(trace,
                                      "  NEE: {} light (pmf {:.6g}) wi={} pdf {:.6g} bsdf pdf {:.6g} "
                                      "MIS w {:.6g} contributes {}",
                                      light->name(), pmf, fmt_vec(ls.wi), ls.pdf, pb, w, fmt_spec(c));
                    } else {
                        TESSERA_TRACE(trace, "  NEE: {} light occluded or f = 0", light->name());
                    }
                }
            }
            // BSDF sampling.
            BsdfSample bs;
            if (!mat->sample(sp, wo, rng.get(d, BounceDim::kBsdfComponent),
                             rng.get(d, BounceDim::kBsdfU), rng.get(d, BounceDim::kBsdfV), wl, bs)) {
                TESSERA_TRACE(trace, "  BSDF sampling produced no direction");
                break;
            }
            beta *= bs.f * (std::abs(dot(bs.wi, sp.ns)) / bs.pdf);
            footprint.after_bounce(sp, wo, bs);
            TESSERA_TRACE(trace, "  BSDF sample wi={} pdf {:.6g}{} beta {}", fmt_vec(bs.wi), bs.pdf,
                          bs.specular ? " (specular)" : "", fmt_spec(beta));
            specular_bounce = bs.specular;
            if (bs.transmission) {
                // Entering through the outside (wi against the outward normal) or leaving.
                const bool entering = dot(bs.wi, sp.ng) < 0;
                inside = entering && mat->absorbs() ? mat : nullptr;
            }
            prev_bsdf_pdf = bs.pdf_is_proportional ? mat->pdf(sp, wo, bs.wi) : bs.pdf;
            prev_p = sp.p;
            if (bs.eta != 1) eta_scale *= sqr(bs.eta);
            if (beta.is_black()) break;
            // Russian roulette (never on the first bounce).
            const float rr = (beta * eta_scale).max_value();
            if (rr < 1 && depth > 1) {
                const float q = std::max(0.0f, 1 - rr);
                const float u = rng.get(d, BounceDim::kRussianRoulette);
                if (u < q) {
                    TESSERA_TRACE(trace, "  Russian roulette: terminated (u {:.6g} < q {:.6g})", u, q);
                    break;
                }
                beta *= 1 / (1 - q);
                TESSERA_TRACE(trace, "  Russian roulette: survived (q {:.6g})", q);
            }
            ray = spawn_ray(sp, bs.wi);
        }
        out.L = L;
        TESSERA_TRACE(trace, "radiance L {}", fmt_spec(L));
    }

private:
    int max_depth_;
};

/// Whitted-style direct lighting: emission seen directly, every light sampled once at the first
/// non-specular hit, perfect-specular recursion up to max depth. What POV-Ray is compared with.
class DirectIntegrator final : public Integrator {
public:
    explicit DirectIntegrator(int max_depth) : max_depth_(max_depth) {}
    std::string name() const override { return "direct"; }

    void evaluate(const Scene& scene, const Ray& camera_ray, const SampleStream& rng,
                  FilmSample& out, PathTrace* trace) const override {
        SampledWavelengths& wl = out.wl;
        SampledSpectrum L(0.0f), beta(1.0f);
        Ray ray = camera_ray;
        PathFootprint footprint(scene.camera(), camera_ray);
        const Material* inside = nullptr;
        for (int depth = 0;; ++depth) {
            SurfaceHit hit;
            const bool found = scene.intersect(ray, hit);
            if (inside) attenuate_inside(*inside, wl, found ? hit.t : kInfinity, beta);
            if (!found) {
                for (const auto& inf : scene.infinite_lights()) L += beta * inf->Le(ray.d, wl);
                break;
            }
            TESSERA_TRACE(trace, "depth {}: hit '{}' at {}", depth, *hit.shape_name, fmt_vec(hit.sp.p));
            const Vec3f wo = -ray.d;
            if (hit.light) L += beta * hit.light->L(hit.sp, wo, wl);
            if (hit.material && hit.material->is_interface()) {  // a medium boundary
                ray = spawn_ray(hit.sp, ray.d);
                --depth;
                continue;
            }
            const Material* mat = hit.material;
            if (!mat || depth == max_depth_) break;
            footprint.at_hit(hit.sp);
            SurfacePoint mapped;  // bump/normal maps replace the shading frame
            const SurfacePoint& sp =
                mat->maps_shading() ? (mapped = mat->shading_point(hit.sp, wo)) : hit.sp;
            if (mat->is_specular()) {
                BsdfSample bs;
                if (!mat->sample(sp, wo, rng.get(depth, BounceDim::kBsdfComponent),
                                 rng.get(depth, BounceDim::kBsdfU), rng.get(depth, BounceDim::kBsdfV),
                                 wl, bs))
                    break;
                beta *= bs.f * (std::abs(dot(bs.wi, sp.ns)) / bs.pdf);
                footprint.after_bounce(sp, wo, bs);
                if (bs.transmission)
                    inside = dot(bs.wi, sp.ng) < 0 && mat->absorbs() ? mat : nullptr;
                ray = spawn_ray(sp, bs.wi);
                continue;
            }
            // Every light once; the light index decorrelates the random dimensions.
            const auto& all = scene.all_lights();
            for (size_t i = 0; i < all.size(); ++i) {
                LightSample ls;
                const uint32_t dim = uint32_t(Dim::kBounceBase) + 1024 + 2 * uint32_t(i);
                if (!all[i]->sample_li(sp.p, rng.get(dim), rng.get(dim + 1), wl, ls)) continue;
                const SampledSpectrum f = mat->f(sp, wo, ls.wi, wl) * std::abs(dot(ls.wi, sp.ns));
                if (f.is_black() || !scene.unoccluded(sp.p, sp.ng, ls)) continue;
                const SampledSpectrum c = beta * f * ls.L * (1 / ls.pdf);
                L += c;
                TESSERA_TRACE(trace, "  light {} ({}) contributes {}", i, all[i]->name(), fmt_spec(c));
            }
            break;
        }
        out.L = L;
        TESSERA_TRACE(trace, "radiance L {}", fmt_spec(L));
    }

private:
    int max_depth_;
};

/// Debug AOVs: albedo (linear sRGB of the material's reflectance under D65), shading normal
/// (world, components in [-1, 1]) and depth (camera-space z, in .x of all three channels).
class AovIntegrator final : public Integrator {
public:
    explicit AovIntegrator(std::string kind) : kind_(std::move(kind)) {}
    std::string name() const override { return kind_; }
    bool is_aov() const override { return true; }

    void evaluate(const Scene& scene, const Ray& ray, const SampleStream&, FilmSample& out,
                  PathTrace* trace) const override {
        out.aov = Vec3f{0, 0, 0};
        SurfaceHit hit;
        if (!scene.intersect(ray, hit)) return;
        PathFootprint(scene.camera(), ray).at_hit(hit.sp);  // textures as the render sees them
        if (kind_ == "normal") {  // the shading normal, bump- or normal-mapped
            out.aov = hit.material ? hit.material->shading_point(hit.sp, -ray.d).ns : hit.sp.ns;
        } else if (kind_ == "depth") {
            const float z = scene.camera().camera_depth(hit.sp.p);
            out.aov = Vec3f{z, z, z};
        } else if (hit.material) {
            // XYZ of albedo·D65 summed at 1 nm over 360–830 (not estimated at the path's
            // wavelengths), normalised so ρ = 1 gives Y = 1: a noise-free AOV.
            Vec3d xyz{0, 0, 0};
            const Spectrum& d65 = cie_d65();
            SampledWavelengths wl4;
            const SurfacePoint shaded = hit.material->shading_point(hit.sp, -ray.d);
            for (int l0 = int(kLambdaMin); l0 <= int(kLambdaMax); l0 += kSpectrumSamples) {
                for (int i = 0; i < kSpectrumSamples; ++i) wl4.lambda[i] = float(l0 + i);
                const SampledSpectrum a = hit.material->albedo(shaded, wl4);
                for (int i = 0; i < kSpectrumSamples && l0 + i <= int(kLambdaMax); ++i)
                    xyz += cie_xyz_bar(l0 + i) * (double(a[i]) * d65.eval(float(l0 + i)));
            }
            out.aov = Vec3f(xyz_to_linear_srgb(xyz * (1.0 / d65_y())));
        }
        TESSERA_TRACE(trace, "{} AOV {}", kind_, fmt_vec(out.aov));
    }

private:
    static double d65_y() {
        static const double y = spectrum_to_xyz_sum(cie_d65()).y;
        return y;
    }
    std::string kind_;
};

}  // namespace

std::unique_ptr<Integrator> make_integrator(const IntegratorOptions& o) {
    if (o.name == "path") return std::make_unique<PathIntegrator>(o.max_depth);
    if (o.name == "direct") return std::make_unique<DirectIntegrator>(o.max_depth);
    if (o.name == "volpath") return make_volpath_integrator(o.max_depth);
    if (o.name == "albedo" || o.name == "normal" || o.name == "depth")
        return std::make_unique<AovIntegrator>(o.name);
    throw std::invalid_argument("unknown integrator \"" + o.name +
                                "\" (expected path, volpath, direct, albedo, normal or depth)");
}

}  // namespace tessera
