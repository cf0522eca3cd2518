// Ray–sphere intersection in the robust form, full and partial spheres (pbrt-v4 clipping),
// area and solid-angle sampling.
#include "geometry/sphere.h"

#include <cmath>

namespace tessera {

bool sphere_roots(const Vec3f& o, const Vec3f& d, const Vec3f& c, float r, float& t0, float& t1) {
    const Vec3f f = o - c;
    const float a = dot(d, d);
    const float b = -dot(f, d);  // t = (b ± √Δ) / a
    // Δ/a = r² − |f − (f·d/a) d|²: the squared half-chord, free of the b² − ac cancellation.
    const Vec3f l = f + d * (b / a);
    const float disc = a * (r * r - dot(l, l));
    if (disc < 0) return false;
    const float c_coef = dot(f, f) - r * r;
    const float q = b + std::copysign(std::sqrt(disc), b);
    if (q == 0) {  // ray origin at the centre with b = 0 and disc = 0 only when r = 0
        t0 = t1 = 0;
        return r > 0 ? false : true;
    }
    t0 = c_coef / q;
    t1 = q / a;
    if (t0 > t1) std::swap(t0, t1);
    return true;
}

bool intersect_sphere(const Vec3f& o, const Vec3f& d, const Vec3f& c, float r, float tmin,
                      float tmax, float& t) {
    float t0, t1;
    if (!sphere_roots(o, d, c, r, t0, t1)) return false;
    if (t0 > tmin && t0 < tmax) {
        t = t0;
        return true;
    }
    if (t1 > tmin && t1 < tmax) {
        t = t1;
        return true;
    }
    return false;
}

SphereShape::SphereShape(const Transform& object_to_world, float radius, bool reverse)
    : SphereShape(object_to_world, radius, -radius, radius, 360, reverse) {}

SphereShape::SphereShape(const Transform& object_to_world, float radius, float zmin, float zmax,
                         float phimax_deg, bool reverse)
    : QuadricShape(object_to_world, reverse),
      radius_(radius),
      zmin_(std::clamp(double(std::min(zmin, zmax)), -double(radius), double(radius))),
      zmax_(std::clamp(double(std::max(zmin, zmax)), -double(radius), double(radius))),
      phimax_(std::clamp(double(phimax_deg), 0.0, 360.0) * (M_PI / 180)) {
    theta_zmin_ = std::acos(std::clamp(zmin_ / radius_, -1.0, 1.0));
    theta_zmax_ = std::acos(std::clamp(zmax_ / radius_, -1.0, 1.0));
    full_ = zmin_ <= -radius_ && zmax_ >= radius_ && phimax_deg >= 360;
    centre_ = Vec3f(to_world_.point(Vec3d{0, 0, 0}));
    world_radius_ = float(radius_ * scale_);
    finish_setup();
}

bool SphereShape::intersect_local(const Vec3d& o, const Vec3d& d, double tmin, double tmax,
                                  double& t) const {
    double t0, t1;
    if (!centred_sphere_roots(o, d, radius_, t0, t1)) return false;
    for (const double r : {t0, t1}) {
        if (r <= tmin || r >= tmax) continue;
        if (!full_) {
            // pbrt-v4: test the clipped ranges on the reprojected hit, only where they clip,
            // and go on to the far root when the near one is cut away.
            Vec3d p = o + d * r;
            p = p * (radius_ / length(p));
            if ((zmin_ > -radius_ && p.z < zmin_) || (zmax_ < radius_ && p.z > zmax_)) continue;
            if (phimax_ < 2 * M_PI && azimuth(p) > phimax_) continue;
        }
        t = r;
        return true;
    }
    return false;
}

bool SphereShape::intersect(const Vec3f& o, const Vec3f& d, float tmin, float tmax,
                            float& t) const {
    // A full sphere under a similarity is a world-space sphere: solve there, in float.
    if (full_ && similarity_) return intersect_sphere(o, d, centre_, world_radius_, tmin, tmax, t);
    return QuadricShape::intersect(o, d, tmin, tmax, t);
}

QuadricShape::Local SphereShape::local_at(const Vec3d& p) const {
    Local l;
    const double len = length(p);
    l.p = len > 0 ? p * (radius_ / len) : Vec3d{0, 0, radius_};
    l.n = l.p;
    const double theta = std::acos(std::clamp(l.p.z / radius_, -1.0, 1.0));
    l.uv = {float(azimuth(l.p) / phimax_),
            float((theta - theta_zmin_) / (theta_zmax_ - theta_zmin_))};
    l.dpdu = azimuthal_dpdu(l.p, phimax_);
    return l;
}

void SphereShape::local_derivatives(Local& l) const {
    // pbrt-v4: θ = θ(zmin) + v·Δθ, so ∂p/∂v = Δθ·(z cos φ, z sin φ, −r sin θ). At a pole φ is
    // undefined (pbrt divides by zero there); take φ = 0.
    const double dtheta = theta_zmax_ - theta_zmin_;
    const double rxy = std::sqrt(l.p.x * l.p.x + l.p.y * l.p.y);
    const double cphi = rxy > 0 ? l.p.x / rxy : 1, sphi = rxy > 0 ? l.p.y / rxy : 0;
    const double sin_theta = std::sqrt(std::max(0.0, 1 - sqr(l.p.z / radius_)));
    l.dpdv = Vec3d{l.p.z * cphi, l.p.z * sphi, -radius_ * sin_theta} * dtheta;
    weingarten(l.dpdu, l.dpdv, Vec3d{l.p.x, l.p.y, 0} * -sqr(phimax_),
               Vec3d{-sphi, cphi, 0} * (dtheta * l.p.z * phimax_), l.p * -sqr(dtheta), l.dndu,
               l.dndv);
}

Vec3d SphereShape::sample_local(double u0, double u1) const {
    // Archimedes: the area between two heights is proportional to their difference.
    const double z = zmax_ - u0 * (zmax_ - zmin_);
    const double rxy = std::sqrt(std::max(0.0, radius_ * radius_ - z * z));
    const double phi = u1 * phimax_;
    return {rxy * std::cos(phi), rxy * std::sin(phi), z};
}

double SphereShape::local_area() const { return phimax_ * radius_ * (zmax_ - zmin_); }

void SphereShape::local_bounds(Vec3d& lo, Vec3d& hi) const {
    lo = {-radius_, -radius_, zmin_};
    hi = {radius_, radius_, zmax_};
}

bool SphereShape::cone_case(const Vec3f& ref) const {
    return full_ && similarity_ &&
           length_squared(ref - centre_) > world_radius_ * world_radius_ * 1.0001f;
}

bool SphereShape::sample_solid_angle(const Vec3f& ref, float u0, float u1, ShapeSample& out) const {
    if (!cone_case(ref)) return Shape::sample_solid_angle(ref, u0, u1, out);
    const float dc2 = length_squared(ref - centre_);
    const float r2 = world_radius_ * world_radius_;
    const float dc = std::sqrt(dc2);
    const float sin2_max = r2 / dc2;
    const float cos_max = safe_sqrt(1 - sin2_max);
    const float one_minus_cos_max = sin2_max / (1 + cos_max);
    const float one_minus_cos = u0 * one_minus_cos_max;
    const float cos_t = 1 - one_minus_cos;
    const float sin_t = safe_sqrt(one_minus_cos * (2 - one_minus_cos));
    const float phi = 2 * kPi * u1;
    const Frame frame = Frame::from_normal((centre_ - ref) / dc);
    const Vec3f w = frame.to_world({sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t});
    float t0, t1;
    float t;
    if (sphere_roots(ref, w, centre_, world_radius_, t0, t1) && t0 > 0)
        t = t0;
    else
        t = dot(centre_ - ref, w);  // grazing: closest point of the line
    out.sp = world_point_at(Vec3d(ref) + Vec3d(w) * double(t), false);
    out.pdf = 1 / (2 * kPi * one_minus_cos_max);
    return true;
}

float SphereShape::pdf_solid_angle(const Vec3f& ref, const SurfacePoint& on) const {
    if (!cone_case(ref)) return QuadricShape::pdf_solid_angle(ref, on);
    const float dc2 = length_squared(ref - centre_);
    const float r2 = world_radius_ * world_radius_;
    const float sin2_max = r2 / dc2;
    const float cos_max = safe_sqrt(1 - sin2_max);
    return 1 / (2 * kPi * (sin2_max / (1 + cos_max)));
}

}  // namespace tessera
