// The material (BSDF) interface. Directions are world-space unit vectors pointing AWAY from the
// surface (wo towards the viewer, wi towards the light). f excludes the cosine; pdfs are per
// unit solid angle. Immutable and thread-safe.
#pragma once

#include <memory>
#include <string>

#include "geometry/shape.h"
#include "spectral/sampled.h"

namespace tessera {

struct BsdfSample {
    SampledSpectrum f;     ///< BSDF value for (wo, wi); for specular lobes the delta's weight
    Vec3f wi;              ///< sampled incident direction (world)
    float pdf = 0;         ///< solid-angle pdf (for specular lobes: the discrete probability)
    bool specular = false; ///< delta lobe: no MIS, no NEE at this vertex
    float eta = 1;         ///< relative IOR crossed (1 for reflection): RR's η² scaling
    bool transmission = false;  ///< wi is on the other side of the surface than wo
    /// pdf is only proportional to the true density (a stochastic layered BSDF's random walk, as
    /// pbrt-v4's pdfIsProportional): f/pdf is still the right throughput weight, but MIS must ask
    /// Material::pdf() for the density.
    bool pdf_is_proportional = false;
};

class Material {
public:
    virtual ~Material() = default;
    /// The point at which this material's BSDF is evaluated at a hit `sp` seen from wo: sp
    /// itself, or sp with its shading normal and tangents (ns, dpdu, dpdv) replaced by a bump or
    /// normal map (pbrt-v4's GetBSDF: a mix first picks its material, then that material's map
    /// applies); p, ng and uv are kept. Integrators call it once per vertex and pass the result
    /// to f, pdf, sample and albedo, and take their cosines with its ns.
    virtual SurfacePoint shading_point(const SurfacePoint& sp, const Vec3f& /*wo*/) const {
        return sp;
    }
    /// False when shading_point is the identity everywhere (no bump or normal map): callers may
    /// skip it, and hits need no dpdv, dndu, dndv.
    virtual bool maps_shading() const { return false; }
    /// False when f, pdf, sample and albedo never read sp.dpdu (the shading frame's tangent; a
    /// Lambertian lobe only needs the normal): triangle hits then skip the ∂p/∂u solve.
    virtual bool uses_tangents() const { return true; }
    /// f(wo, wi), W·sr⁻¹ per W, no cosine. Delta lobes contribute 0 here.
    virtual SampledSpectrum f(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi,
                              const SampledWavelengths& wl) const = 0;
    /// Solid-angle density with which sample() returns wi (0 for delta lobes).
    virtual float pdf(const SurfacePoint& sp, const Vec3f& wo, const Vec3f& wi) const = 0;
    /// Samples wi from uc (lobe choice) and (u0, u1). May terminate secondary wavelengths
    /// (dispersion). Returns false when no direction is produced (the path ends).
    virtual bool sample(const SurfacePoint& sp, const Vec3f& wo, float uc, float u0, float u1,
                        SampledWavelengths& wl, BsdfSample& out) const = 0;
    /// True when every lobe is a delta (NEE is pointless at this vertex).
    virtual bool is_specular() const { return false; }
    /// pbrt-v4's "interface" material (media/interface_material.h): no BSDF; rays pass through
    /// unchanged and it is not a scattering vertex.
    virtual bool is_interface() const { return false; }
    /// Hemispherical reflectance-like colour for the albedo AOV.
    virtual SampledSpectrum albedo(const SurfacePoint& sp, const SampledWavelengths& wl) const = 0;
    virtual std::string name() const = 0;
    /// Beer–Lambert absorption inside the material (Tessera's tinted-glass extension), per scene
    /// unit of length; the path integrator multiplies by exp(−σ·d) for every segment of length
    /// d travelled inside (entered by a transmission through the side opposite the normal).
    virtual bool absorbs() const { return false; }
    virtual SampledSpectrum absorption(const SampledWavelengths&) const {
        return SampledSpectrum(0.0f);
    }
};
using MaterialPtr = std::shared_ptr<const Material>;

}  // namespace tessera
