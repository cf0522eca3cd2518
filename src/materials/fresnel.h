// Fresnel reflectance of smooth interfaces (dielectric and conductor, unpolarised light) and the
// mirror/refraction direction helpers every specular and microfacet lobe shares.
#pragma once

#include "core/math.h"
#include "spectral/sampled.h"

namespace tessera {

/// Unpolarised Fresnel reflectance of a dielectric interface. cos_theta_i = cos of the angle
/// between the incident direction and the normal, signed: negative means the direction lies on
/// the side opposite the normal (inside), which inverts eta. eta = η_inside / η_outside (the
/// relative IOR across the interface as seen from the normal's side). Returns 1 under total
/// internal reflection. Pure function, thread-safe.
float fresnel_dielectric(float cos_theta_i, float eta);

/// Unpolarised Fresnel reflectance of a conductor with complex relative IOR η + iκ, for
/// cos_theta_i in [0, 1] (clamped). Pure function.
float fresnel_conductor(float cos_theta_i, float eta, float k);
/// Per-wavelength fresnel_conductor.
SampledSpectrum fresnel_conductor(float cos_theta_i, const SampledSpectrum& eta,
                                  const SampledSpectrum& k);

/// Mirror of wo about n (both unit, n on either side): 2(wo·n)n − wo.
inline Vec3f reflect(const Vec3f& wo, const Vec3f& n) { return n * (2 * dot(wo, n)) - wo; }

/// Refracts wi (unit, pointing away from the surface) through the interface with normal n and
/// relative IOR eta (inside/outside w.r.t. n). When wi is on the side opposite n, eta is inverted
/// and n flipped. On success writes the transmitted unit direction wt (pointing away, on the
/// other side) and etap, the IOR ratio actually crossed (η_t / η_i); false under total internal
/// reflection.
bool refract(const Vec3f& wi, Vec3f n, float eta, float& etap, Vec3f& wt);

}  // namespace tessera
