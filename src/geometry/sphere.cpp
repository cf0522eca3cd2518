// Ray–sphere intersection in the robust form, and sphere area / solid-angle sampling.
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

namespace {

bool is_similarity(const Transform& t, float& uniform_scale) {
    const Vec3d ex = t.vector(Vec3d{1, 0, 0}), ey = t.vector(Vec3d{0, 1, 0}),
                ez = t.vector(Vec3d{0, 0, 1});
    const double lx = length(ex), ly = length(ey), lz = length(ez);
    const double tol = 1e-9 * std::max(lx, std::max(ly, lz));
    uniform_scale = float(lx);
    return std::abs(lx - ly) < tol && std::abs(lx - lz) < tol && std::abs(dot(ex, ey)) < tol * lx &&
           std::abs(dot(ex, ez)) < tol * lx && std::abs(dot(ey, ez)) < tol * lx;
}

}  // namespace

SphereShape::SphereShape(const Transform& object_to_world, float radius, bool reverse)
    : to_world_(object_to_world), to_object_(object_to_world.inverse()), radius_(radius),
      reverse_(reverse) {
    float s = 1;
    similarity_ = is_similarity(to_world_, s);
    centre_ = to_world_.point(Vec3f{0, 0, 0});
    world_radius_ = radius_ * s;
}

float SphereShape::area() const {
    if (similarity_) return 4 * kPi * world_radius_ * world_radius_;
    // Ellipsoid: Knud Thomsen's approximation (relative error < 1.1%), only used for `power`.
    const double a = length(to_world_.vector(Vec3d{radius_, 0, 0}));
    const double b = length(to_world_.vector(Vec3d{0, radius_, 0}));
    const double c = length(to_world_.vector(Vec3d{0, 0, radius_}));
    const double p = 1.6075;
    return float(4 * M_PI *
                 std::pow((std::pow(a * b, p) + std::pow(a * c, p) + std::pow(b * c, p)) / 3, 1 / p));
}

ShapeSample SphereShape::sample_area(float u0, float u1) const {
    const float z = 1 - 2 * u0;
    const float rxy = safe_sqrt(1 - z * z);
    const float phi = 2 * kPi * u1;
    const Vec3f n_obj{rxy * std::cos(phi), rxy * std::sin(phi), z};
    ShapeSample s;
    s.sp = surface_at(to_world_.point(n_obj * radius_), Vec3f{0, 0, 0}, 0);
    if (similarity_) {
        s.pdf = 1 / area();
    } else {
        // Area element of an affine map: |det M| · |M^-T n|.
        const Vec3d nw = to_world_.normal(Vec3d(n_obj));
        const auto& m = to_world_.matrix().m;
        const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        s.pdf = float(1.0 / (4 * M_PI * radius_ * radius_ * std::abs(det) * length(nw)));
    }
    return s;
}

bool SphereShape::sample_solid_angle(const Vec3f& ref, float u0, float u1, ShapeSample& out) const {
    const float dc2 = length_squared(ref - centre_);
    const float r2 = world_radius_ * world_radius_;
    if (!similarity_ || dc2 <= r2 * 1.0001f) return Shape::sample_solid_angle(ref, u0, u1, out);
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
    out.sp = surface_at(ref, w, t);
    out.pdf = 1 / (2 * kPi * one_minus_cos_max);
    return true;
}

float SphereShape::pdf_solid_angle(const Vec3f& ref, const SurfacePoint& on) const {
    const float dc2 = length_squared(ref - centre_);
    const float r2 = world_radius_ * world_radius_;
    if (!similarity_ || dc2 <= r2 * 1.0001f) return Shape::pdf_solid_angle(ref, on);
    const float sin2_max = r2 / dc2;
    const float cos_max = safe_sqrt(1 - sin2_max);
    return 1 / (2 * kPi * (sin2_max / (1 + cos_max)));
}

void SphereShape::bounds(Vec3f& lo, Vec3f& hi) const {
    lo = Vec3f{kInfinity, kInfinity, kInfinity};
    hi = -lo;
    for (int i = 0; i < 8; ++i) {
        const Vec3f c{(i & 1) ? radius_ : -radius_, (i & 2) ? radius_ : -radius_,
                      (i & 4) ? radius_ : -radius_};
        const Vec3f w = to_world_.point(c);
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], w[k]);
            hi[k] = std::max(hi[k], w[k]);
        }
    }
    // Float rounding of the transform: pad by a relative epsilon so no hit is culled.
    for (int k = 0; k < 3; ++k) {
        const float pad = 1e-5f * std::max(1.0f, std::max(std::abs(lo[k]), std::abs(hi[k])));
        lo[k] -= pad;
        hi[k] += pad;
    }
}

bool SphereShape::intersect(const Vec3f& o, const Vec3f& d, float tmin, float tmax,
                            float& t) const {
    if (similarity_) return intersect_sphere(o, d, centre_, world_radius_, tmin, tmax, t);
    // The affine map keeps the ray parameter, so t found in object space is the world t.
    const Vec3f oo = to_object_.point(o), dd = to_object_.vector(d);
    return intersect_sphere(oo, dd, Vec3f{0, 0, 0}, radius_, tmin, tmax, t);
}

SurfacePoint SphereShape::surface_at(const Vec3f& o, const Vec3f& d, float t) const {
    Vec3d p_obj = to_object_.point(Vec3d(o + d * t));
    const double len = length(p_obj);
    p_obj = len > 0 ? p_obj * (double(radius_) / len) : Vec3d{0, 0, double(radius_)};
    SurfacePoint sp;
    sp.p = Vec3f(to_world_.point(p_obj));
    Vec3f n = Vec3f(normalize(to_world_.normal(p_obj)));
    if (reverse_) n = -n;
    sp.ng = sp.ns = n;
    double phi = std::atan2(p_obj.y, p_obj.x);
    if (phi < 0) phi += 2 * M_PI;
    const double theta = std::acos(std::clamp(p_obj.z / radius_, -1.0, 1.0));
    sp.uv = {float(phi / (2 * M_PI)), float(1 - theta / M_PI)};
    return sp;
}

}  // namespace tessera
