// Quadric shapes: the shared transform/area/sampling machinery and the object-space
// intersection, parameterisation and uniform sampling of disk, cylinder, cone, paraboloid and
// hyperboloid (formulas after pbrt-v3/v4's definitions; the code is our own).
#include "geometry/quadrics.h"

#include <cmath>

namespace tessera {

namespace {

constexpr double kTwoPi = 2 * M_PI;

double radians(float degrees) { return double(degrees) * (M_PI / 180); }

/// Clipping in φ is only tested for partial shapes, so rounding at φ = 2π never loses a hit.
bool phi_clipped(const Vec3d& p, double phimax) { return phimax < kTwoPi && azimuth(p) > phimax; }

/// Scales the xy part of p to radius rho (keeps p when it lies on the axis).
Vec3d with_radius(Vec3d p, double rho) {
    const double cur = std::sqrt(p.x * p.x + p.y * p.y);
    if (cur > 0) {
        p.x *= rho / cur;
        p.y *= rho / cur;
    }
    return p;
}

double det3(const Matrix4& m4) {
    const auto& m = m4.m;
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

bool similarity_of(const Transform& t, double& uniform_scale) {
    const Vec3d ex = t.vector(Vec3d{1, 0, 0}), ey = t.vector(Vec3d{0, 1, 0}),
                ez = t.vector(Vec3d{0, 0, 1});
    const double lx = length(ex), ly = length(ey), lz = length(ez);
    const double tol = 1e-9 * std::max(lx, std::max(ly, lz));
    uniform_scale = lx;
    return std::abs(lx - ly) < tol && std::abs(lx - lz) < tol && std::abs(dot(ex, ey)) < tol * lx &&
           std::abs(dot(ex, ez)) < tol * lx && std::abs(dot(ey, ez)) < tol * lx;
}

/// Tries the roots in order; accepts the first in (tmin, tmax) that `clipped` keeps.
template <typename Clip>
bool first_root(double t0, double t1, double tmin, double tmax, double& t, Clip clipped) {
    for (const double r : {t0, t1}) {
        if (r <= tmin || r >= tmax) continue;
        if (clipped(r)) continue;
        t = r;
        return true;
    }
    return false;
}

}  // namespace

bool solve_quadratic(double a, double b, double c, double& t0, double& t1) {
    if (a == 0) {
        if (b == 0) return false;
        t0 = t1 = -c / b;
        return true;
    }
    const double disc = b * b - 4 * a * c;
    if (disc < 0) return false;
    const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
    t0 = q / a;
    t1 = q != 0 ? c / q : t0;  // q == 0 only when b == c == 0: a double root at 0
    if (t0 > t1) std::swap(t0, t1);
    return true;
}

bool centred_sphere_roots(const Vec3d& o, const Vec3d& d, double r, double& t0, double& t1) {
    const double a = dot(d, d);
    if (a == 0) return false;
    const double b = -dot(o, d);      // t = (b ± √Δ) / a
    const Vec3d l = o + d * (b / a);  // foot of the perpendicular from the centre
    const double disc = a * (r * r - dot(l, l));
    if (disc < 0) return false;
    const double c = dot(o, o) - r * r;
    const double q = b + std::copysign(std::sqrt(disc), b);
    if (q == 0) {  // origin at the centre of a zero-radius circle
        t0 = t1 = 0;
        return true;
    }
    t0 = c / q;
    t1 = q / a;
    if (t0 > t1) std::swap(t0, t1);
    return true;
}

void weingarten(const Vec3d& dpdu, const Vec3d& dpdv, const Vec3d& d2pduu, const Vec3d& d2pduv,
                const Vec3d& d2pdvv, Vec3d& dndu, Vec3d& dndv) {
    dndu = dndv = {0, 0, 0};
    const Vec3d c = cross(dpdu, dpdv);
    const double cl = length(c);
    if (!(cl > 0)) return;
    const Vec3d n = c / cl;
    const double E = dot(dpdu, dpdu), F = dot(dpdu, dpdv), G = dot(dpdv, dpdv);
    const double e = dot(n, d2pduu), f = dot(n, d2pduv), g = dot(n, d2pdvv);
    const double egf2 = E * G - F * F;
    if (egf2 == 0) return;
    const double inv = 1 / egf2;
    dndu = dpdu * ((f * F - e * G) * inv) + dpdv * ((e * F - f * E) * inv);
    dndv = dpdu * ((g * F - f * G) * inv) + dpdv * ((f * F - g * E) * inv);
}

double azimuth(const Vec3d& p) {
    double phi = std::atan2(p.y, p.x);
    if (phi < 0) phi += kTwoPi;
    return phi;
}

// --- QuadricShape ---------------------------------------------------------------------------

QuadricShape::QuadricShape(const Transform& object_to_world, bool flip)
    : to_world_(object_to_world), to_object_(object_to_world.inverse()), flip_(flip) {
    similarity_ = similarity_of(to_world_, scale_);
    det_ = std::abs(det3(to_world_.matrix()));
}

void QuadricShape::finish_setup() {
    if (similarity_) {
        area_ = float(local_area() * scale_ * scale_);
        return;
    }
    constexpr int kN = 64;
    double sum = 0;
    for (int i = 0; i < kN; ++i)
        for (int j = 0; j < kN; ++j)
            sum += jacobian(local_at(sample_local((i + 0.5) / kN, (j + 0.5) / kN)).n);
    area_ = float(local_area() * sum / (kN * kN));
}

double QuadricShape::jacobian(const Vec3d& n) const {
    if (similarity_) return scale_ * scale_;
    return det_ * length(to_world_.normal(n)) / length(n);
}

SurfacePoint QuadricShape::to_world_point(const Local& l, bool derivatives) const {
    SurfacePoint sp;
    sp.p = Vec3f(to_world_.point(l.p));
    Vec3f n = Vec3f(normalize(to_world_.normal(l.n)));
    if (flip_) n = -n;
    sp.ng = sp.ns = n;
    sp.uv = l.uv;
    sp.dpdu = Vec3f(to_world_.vector(l.dpdu));
    if (derivatives) {
        sp.dpdv = Vec3f(to_world_.vector(l.dpdv));
        sp.dndu = Vec3f(to_world_.normal(l.dndu));
        sp.dndv = Vec3f(to_world_.normal(l.dndv));
    }
    return sp;
}

ShapeSample QuadricShape::sample_area(float u0, float u1) const {
    const Local l = local_at(sample_local(u0, u1));
    ShapeSample s;
    s.sp = to_world_point(l, false);
    s.pdf = similarity_ ? 1 / area_ : float(1 / (local_area() * jacobian(l.n)));
    return s;
}

float QuadricShape::pdf_area(const SurfacePoint& on) const {
    if (similarity_) return 1 / area_;
    const Local l = local_at(to_object_.point(Vec3d(on.p)));
    return float(1 / (local_area() * jacobian(l.n)));
}

float QuadricShape::pdf_solid_angle(const Vec3f& ref, const SurfacePoint& on) const {
    return area_to_solid_angle(ref, on, pdf_area(on));
}

void QuadricShape::bounds(Vec3f& lo, Vec3f& hi) const {
    Vec3d olo, ohi;
    local_bounds(olo, ohi);
    lo = Vec3f{kInfinity, kInfinity, kInfinity};
    hi = -lo;
    for (int i = 0; i < 8; ++i) {
        const Vec3d c{(i & 1) ? ohi.x : olo.x, (i & 2) ? ohi.y : olo.y, (i & 4) ? ohi.z : olo.z};
        const Vec3d w = to_world_.point(c);
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], float(w[k]));
            hi[k] = std::max(hi[k], float(w[k]));
        }
    }
    pad_bounds(lo, hi);  // float rounding of the transform, flat boxes of disks
}

bool QuadricShape::intersect(const Vec3f& o, const Vec3f& d, float tmin, float tmax,
                             float& t) const {
    // The affine map keeps the ray parameter, so t found in object space is the world t.
    const Vec3d oo = to_object_.point(Vec3d(o)), dd = to_object_.vector(Vec3d(d));
    double td;
    if (!intersect_local(oo, dd, tmin, tmax, td)) return false;
    const float tf = float(td);
    if (!(tf > tmin && tf < tmax)) return false;  // rounding to float hit an end of the interval
    t = tf;
    return true;
}

SurfacePoint QuadricShape::world_point_at(const Vec3d& pw, bool derivatives) const {
    Local l = local_at(to_object_.point(pw));
    if (derivatives) local_derivatives(l);
    return to_world_point(l, derivatives);
}

SurfacePoint QuadricShape::surface_at(const Vec3f& o, const Vec3f& d, float t) const {
    return world_point_at(Vec3d(o) + Vec3d(d) * double(t), true);
}

SurfacePoint QuadricShape::surface_at_without_derivatives(const Vec3f& o, const Vec3f& d,
                                                          float t) const {
    return world_point_at(Vec3d(o) + Vec3d(d) * double(t), false);
}

// --- Disk -----------------------------------------------------------------------------------

DiskShape::DiskShape(const Transform& object_to_world, float height, float radius,
                     float inner_radius, float phimax_deg, bool flip)
    : QuadricShape(object_to_world, flip),
      height_(height),
      radius_(radius),
      inner_(inner_radius),
      phimax_(radians(phimax_deg)) {
    finish_setup();
}

bool DiskShape::intersect_local(const Vec3d& o, const Vec3d& d, double tmin, double tmax,
                                double& t) const {
    if (d.z == 0) return false;  // parallel to the plane (also in it: no area is hit)
    const double th = (height_ - o.z) / d.z;
    if (th <= tmin || th >= tmax) return false;
    const Vec3d p = o + d * th;
    const double r2 = p.x * p.x + p.y * p.y;
    if (r2 > radius_ * radius_ || r2 < inner_ * inner_) return false;
    if (phi_clipped(p, phimax_)) return false;
    t = th;
    return true;
}

QuadricShape::Local DiskShape::local_at(const Vec3d& p) const {
    Local l;
    l.p = {p.x, p.y, height_};
    l.n = {0, 0, 1};
    const double rho = std::sqrt(p.x * p.x + p.y * p.y);
    l.uv = {float(azimuth(p) / phimax_), float((radius_ - rho) / (radius_ - inner_))};
    l.dpdu = azimuthal_dpdu(l.p, phimax_);
    return l;
}

void DiskShape::local_derivatives(Local& l) const {
    // v runs inwards: ∂p/∂v = (inner − radius)·(cos φ, sin φ, 0); flat, so ∂n = 0.
    const double phi = azimuth(l.p);
    l.dpdv = Vec3d{std::cos(phi), std::sin(phi), 0} * (inner_ - radius_);
}

Vec3d DiskShape::sample_local(double u0, double u1) const {
    // Area below ρ grows with ρ² − ri²: invert that CDF.
    const double rho = std::sqrt(inner_ * inner_ + u0 * (radius_ * radius_ - inner_ * inner_));
    const double phi = u1 * phimax_;
    return {rho * std::cos(phi), rho * std::sin(phi), height_};
}

double DiskShape::local_area() const {
    return 0.5 * phimax_ * (radius_ * radius_ - inner_ * inner_);
}

void DiskShape::local_bounds(Vec3d& lo, Vec3d& hi) const {
    lo = {-radius_, -radius_, height_};
    hi = {radius_, radius_, height_};
}

// --- Cylinder -------------------------------------------------------------------------------

CylinderShape::CylinderShape(const Transform& object_to_world, float radius, float zmin, float zmax,
                             float phimax_deg, bool flip)
    : QuadricShape(object_to_world, flip),
      radius_(radius),
      zmin_(std::min(zmin, zmax)),
      zmax_(std::max(zmin, zmax)),
      phimax_(radians(phimax_deg)) {
    finish_setup();
}

bool CylinderShape::intersect_local(const Vec3d& o, const Vec3d& d, double tmin, double tmax,
                                    double& t) const {
    double t0, t1;
    if (!centred_sphere_roots({o.x, o.y, 0}, {d.x, d.y, 0}, radius_, t0, t1)) return false;
    return first_root(t0, t1, tmin, tmax, t, [&](double r) {
        const Vec3d p = o + d * r;
        return p.z < zmin_ || p.z > zmax_ || phi_clipped(p, phimax_);
    });
}

QuadricShape::Local CylinderShape::local_at(const Vec3d& p) const {
    Local l;
    l.p = with_radius(p, radius_);
    l.n = {l.p.x, l.p.y, 0};
    if (l.n.x == 0 && l.n.y == 0) l.n = {1, 0, 0};
    l.uv = {float(azimuth(l.p) / phimax_), float((l.p.z - zmin_) / (zmax_ - zmin_))};
    l.dpdu = azimuthal_dpdu(l.p, phimax_);
    return l;
}

void CylinderShape::local_derivatives(Local& l) const {
    l.dpdv = {0, 0, zmax_ - zmin_};
    weingarten(l.dpdu, l.dpdv, Vec3d{l.p.x, l.p.y, 0} * -sqr(phimax_), {0, 0, 0}, {0, 0, 0}, l.dndu,
               l.dndv);
}

Vec3d CylinderShape::sample_local(double u0, double u1) const {
    const double z = zmin_ + u0 * (zmax_ - zmin_);
    const double phi = u1 * phimax_;
    return {radius_ * std::cos(phi), radius_ * std::sin(phi), z};
}

double CylinderShape::local_area() const { return (zmax_ - zmin_) * radius_ * phimax_; }

void CylinderShape::local_bounds(Vec3d& lo, Vec3d& hi) const {
    lo = {-radius_, -radius_, zmin_};
    hi = {radius_, radius_, zmax_};
}

// --- Cone -----------------------------------------------------------------------------------

ConeShape::ConeShape(const Transform& object_to_world, float radius, float height, float phimax_deg,
                     bool flip)
    : QuadricShape(object_to_world, flip),
      radius_(radius),
      height_(height),
      phimax_(radians(phimax_deg)) {
    finish_setup();
}

bool ConeShape::intersect_local(const Vec3d& o, const Vec3d& d, double tmin, double tmax,
                                double& t) const {
    // x² + y² = k (z − h)², k = (r/h)².
    const double k = sqr(radius_ / height_);
    const double oz = o.z - height_;
    const double a = d.x * d.x + d.y * d.y - k * d.z * d.z;
    const double b = 2 * (d.x * o.x + d.y * o.y - k * d.z * oz);
    const double c = o.x * o.x + o.y * o.y - k * oz * oz;
    double t0, t1;
    if (!solve_quadratic(a, b, c, t0, t1)) return false;
    return first_root(t0, t1, tmin, tmax, t, [&](double r) {
        const Vec3d p = o + d * r;
        return p.z < 0 || p.z > height_ || phi_clipped(p, phimax_);
    });
}

QuadricShape::Local ConeShape::local_at(const Vec3d& p) const {
    Local l;
    const double z = std::clamp(p.z, 0.0, height_);
    const double rho = radius_ * (1 - z / height_);
    l.p = with_radius({p.x, p.y, z}, rho);
    const double cur = std::sqrt(l.p.x * l.p.x + l.p.y * l.p.y);
    // Outward normal (h cos φ, h sin φ, r); at the apex the direction is undefined: use +z.
    l.n = cur > 0 ? Vec3d{height_ * l.p.x / cur, height_ * l.p.y / cur, radius_} : Vec3d{0, 0, 1};
    l.uv = {float(azimuth(l.p) / phimax_), float(z / height_)};
    l.dpdu = azimuthal_dpdu(l.p, phimax_);
    return l;
}

void ConeShape::local_derivatives(Local& l) const {
    // pbrt-v3: p = (r(1 − v) cos φ, r(1 − v) sin φ, v·h), so ∂p/∂v = (−r cos φ, −r sin φ, h).
    const double phi = azimuth(l.p), c = std::cos(phi), sn = std::sin(phi);
    l.dpdv = {-radius_ * c, -radius_ * sn, height_};
    weingarten(l.dpdu, l.dpdv, Vec3d{l.p.x, l.p.y, 0} * -sqr(phimax_),
               Vec3d{sn, -c, 0} * (phimax_ * radius_), {0, 0, 0}, l.dndu, l.dndv);
}

Vec3d ConeShape::sample_local(double u0, double u1) const {
    // The circumference is ∝ w = 1 − z/h, so the density of w is 2w: w = √u0.
    const double w = std::sqrt(u0);
    const double phi = u1 * phimax_;
    return {radius_ * w * std::cos(phi), radius_ * w * std::sin(phi), height_ * (1 - w)};
}

double ConeShape::local_area() const {
    return 0.5 * phimax_ * radius_ * std::sqrt(height_ * height_ + radius_ * radius_);
}

void ConeShape::local_bounds(Vec3d& lo, Vec3d& hi) const {
    lo = {-radius_, -radius_, 0};
    hi = {radius_, radius_, height_};
}

// --- Paraboloid -----------------------------------------------------------------------------

ParaboloidShape::ParaboloidShape(const Transform& object_to_world, float radius, float zmin,
                                 float zmax, float phimax_deg, bool flip)
    : QuadricShape(object_to_world, flip),
      radius_(radius),
      zmin_(std::min(zmin, zmax)),
      zmax_(std::max(zmin, zmax)),
      phimax_(radians(phimax_deg)) {
    k_ = zmax_ / (radius_ * radius_);
    finish_setup();
}

bool ParaboloidShape::intersect_local(const Vec3d& o, const Vec3d& d, double tmin, double tmax,
                                      double& t) const {
    // k (x² + y²) − z = 0.
    const double a = k_ * (d.x * d.x + d.y * d.y);
    const double b = 2 * k_ * (d.x * o.x + d.y * o.y) - d.z;
    const double c = k_ * (o.x * o.x + o.y * o.y) - o.z;
    double t0, t1;
    if (!solve_quadratic(a, b, c, t0, t1)) return false;
    return first_root(t0, t1, tmin, tmax, t, [&](double r) {
        const Vec3d p = o + d * r;
        return p.z < zmin_ || p.z > zmax_ || phi_clipped(p, phimax_);
    });
}

QuadricShape::Local ParaboloidShape::local_at(const Vec3d& p) const {
    Local l;
    const double z = std::max(p.z, 0.0);
    l.p = with_radius({p.x, p.y, z}, std::sqrt(z / k_));
    l.n = {2 * k_ * l.p.x, 2 * k_ * l.p.y, -1};  // ∇(kρ² − z): out of the bowl
    l.uv = {float(azimuth(l.p) / phimax_), float((z - zmin_) / (zmax_ - zmin_))};
    l.dpdu = azimuthal_dpdu(l.p, phimax_);
    return l;
}

void ParaboloidShape::local_derivatives(Local& l) const {
    // pbrt-v3: ρ = √(z/k), z = zmin + v·Δz; ∂ρ/∂z = ρ/(2z) is singular at the apex (z = 0),
    // where ∂p/∂v keeps only its z part and ∂n is left zero.
    const double dz = zmax_ - zmin_, z = l.p.z;
    if (z > 0) {
        const Vec3d xy{l.p.x, l.p.y, 0};
        l.dpdv = xy * (dz / (2 * z)) + Vec3d{0, 0, dz};
        weingarten(l.dpdu, l.dpdv, xy * -sqr(phimax_),
                   Vec3d{-l.p.y, l.p.x, 0} * (dz * phimax_ / (2 * z)),
                   xy * (-dz * dz / (4 * z * z)), l.dndu, l.dndv);
    } else {
        l.dpdv = {0, 0, dz};
    }
}

Vec3d ParaboloidShape::sample_local(double u0, double u1) const {
    // dA/dz ∝ √(1 + 4kz), so the area below z is ∝ (1 + 4kz)^{3/2}: invert it.
    const double w0 = std::pow(1 + 4 * k_ * zmin_, 1.5), w1 = std::pow(1 + 4 * k_ * zmax_, 1.5);
    const double z = std::clamp((std::cbrt(sqr(w0 + u0 * (w1 - w0))) - 1) / (4 * k_), zmin_, zmax_);
    const double rho = std::sqrt(z / k_);
    const double phi = u1 * phimax_;
    return {rho * std::cos(phi), rho * std::sin(phi), z};
}

double ParaboloidShape::local_area() const {
    // φmax ∫ √(1 + 4kz) / (2k) dz = φmax / (12 k²) [(1 + 4kz)^{3/2}] from zmin to zmax.
    return phimax_ / (12 * k_ * k_) *
           (std::pow(1 + 4 * k_ * zmax_, 1.5) - std::pow(1 + 4 * k_ * zmin_, 1.5));
}

void ParaboloidShape::local_bounds(Vec3d& lo, Vec3d& hi) const {
    lo = {-radius_, -radius_, zmin_};
    hi = {radius_, radius_, zmax_};
}

// --- Hyperboloid ----------------------------------------------------------------------------

HyperboloidShape::HyperboloidShape(const Transform& object_to_world, const Vec3f& p1,
                                   const Vec3f& p2, float phimax_deg, bool flip)
    : QuadricShape(object_to_world, flip), p1_(p1), p2_(p2), phimax_(radians(phimax_deg)) {
    qx_ = p1_.x;
    qy_ = p1_.y;
    ex_ = p2_.x - p1_.x;
    ey_ = p2_.y - p1_.y;
    dz_ = p2_.z - p1_.z;
    qq_ = qx_ * qx_ + qy_ * qy_;
    qe_ = qx_ * ex_ + qy_ * ey_;
    ee_ = ex_ * ex_ + ey_ * ey_;
    // |(Lx Δz, Ly Δz, −L·e)|² with L = q1 + s e.
    alpha_ = dz_ * dz_ * ee_ + ee_ * ee_;
    beta_ = 2 * qe_ * (dz_ * dz_ + ee_);
    gamma_ = dz_ * dz_ * qq_ + qe_ * qe_;
    total_ = 0;
    total_ = profile_integral(1);
    finish_setup();
}

double HyperboloidShape::profile_density(double s) const {
    return std::sqrt(std::max(0.0, (alpha_ * s + beta_) * s + gamma_));
}

double HyperboloidShape::profile_integral(double s) const {
    if (alpha_ == 0) return s * std::sqrt(gamma_);  // e = 0: a cylinder
    // Complete the square, α s² + β s + γ = α u² + m with u = s − s*, and integrate
    // √(α u² + m) in closed form (the asinh term vanishes with m for lines through the axis).
    const double s_star = -beta_ / (2 * alpha_);
    const double m = std::max(0.0, gamma_ - beta_ * beta_ / (4 * alpha_));
    const double sa = std::sqrt(alpha_);
    auto g = [&](double u) {
        const double lin = u * std::sqrt(alpha_ * u * u + m);
        return 0.5 * (m > 0 ? lin + m / sa * std::asinh(u * sa / std::sqrt(m)) : lin);
    };
    return g(s - s_star) - g(-s_star);
}

bool HyperboloidShape::intersect_local(const Vec3d& o, const Vec3d& d, double tmin, double tmax,
                                       double& t) const {
    // x² + y² = ρ²(s), s(t) = so + t·sd along the ray.
    const double so = (o.z - p1_.z) / dz_, sd = d.z / dz_;
    const double a = d.x * d.x + d.y * d.y - ee_ * sd * sd;
    const double b = 2 * (o.x * d.x + o.y * d.y - qe_ * sd - ee_ * so * sd);
    const double c = o.x * o.x + o.y * o.y - qq_ - 2 * qe_ * so - ee_ * so * so;
    double t0, t1;
    if (!solve_quadratic(a, b, c, t0, t1)) return false;
    const double zlo = std::min(p1_.z, p2_.z), zhi = std::max(p1_.z, p2_.z);
    return first_root(t0, t1, tmin, tmax, t, [&](double r) {
        const Vec3d p = o + d * r;
        if (p.z < zlo || p.z > zhi) return true;
        if (phimax_ >= kTwoPi) return false;
        const double s = (p.z - p1_.z) / dz_;
        const double rx = qx_ + s * ex_, ry = qy_ + s * ey_;
        return azimuth({p.x * rx + p.y * ry, rx * p.y - p.x * ry, 0}) > phimax_;
    });
}

QuadricShape::Local HyperboloidShape::local_at(const Vec3d& p) const {
    Local l;
    const double s = std::clamp((p.z - p1_.z) / dz_, 0.0, 1.0);
    const double z = p1_.z + s * dz_;
    const double rx = qx_ + s * ex_, ry = qy_ + s * ey_;  // the segment's point at this height
    l.p = with_radius({p.x, p.y, z}, std::sqrt(rx * rx + ry * ry));
    // φ rotates the segment's point onto p.
    const double phi = azimuth({l.p.x * rx + l.p.y * ry, rx * l.p.y - l.p.x * ry, 0});
    l.n = {l.p.x * dz_, l.p.y * dz_, -(qe_ + s * ee_)};
    if (l.n.x == 0 && l.n.y == 0 && l.n.z == 0) l.n = {0, 0, dz_};  // cone apex
    l.uv = {float(phi / phimax_), float(s)};
    l.dpdu = azimuthal_dpdu(l.p, phimax_);
    return l;
}

void HyperboloidShape::local_derivatives(Local& l) const {
    // p = Rz(φ)·lerp(v, p1, p2): ∂p/∂v = Rz(φ)·(p2 − p1), ∂²p/∂u∂v = φmax·ẑ × ∂p/∂v, with φ the
    // angle that turns the segment's point at this height onto p (as local_at finds it).
    const double s = std::clamp((l.p.z - p1_.z) / dz_, 0.0, 1.0);
    const double rx = qx_ + s * ex_, ry = qy_ + s * ey_;
    const double phi = azimuth({l.p.x * rx + l.p.y * ry, rx * l.p.y - l.p.x * ry, 0});
    const double c = std::cos(phi), sn = std::sin(phi);
    l.dpdv = {ex_ * c - ey_ * sn, ex_ * sn + ey_ * c, dz_};
    weingarten(l.dpdu, l.dpdv, Vec3d{l.p.x, l.p.y, 0} * -sqr(phimax_),
               Vec3d{-l.dpdv.y, l.dpdv.x, 0} * phimax_, {0, 0, 0}, l.dndu, l.dndv);
}

Vec3d HyperboloidShape::sample_local(double u0, double u1) const {
    // Invert the area fraction below s by safeguarded Newton steps (the density is its
    // derivative and vanishes at most at one point, a cone apex).
    const double target = u0 * total_;
    double lo = 0, hi = 1, s = u0;
    for (int it = 0; it < 60; ++it) {
        const double f = profile_integral(s) - target;
        if (std::abs(f) <= 1e-14 * total_) break;
        if (f > 0)
            hi = s;
        else
            lo = s;
        const double dens = profile_density(s);
        double next = dens > 0 ? s - f / dens : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        s = next;
    }
    const double rx = qx_ + s * ex_, ry = qy_ + s * ey_;
    const double phi = u1 * phimax_;
    const double c = std::cos(phi), sn = std::sin(phi);
    return {c * rx - sn * ry, sn * rx + c * ry, p1_.z + s * dz_};
}

double HyperboloidShape::local_area() const { return phimax_ * total_; }

void HyperboloidShape::local_bounds(Vec3d& lo, Vec3d& hi) const {
    const double r = std::max(std::sqrt(qq_), std::sqrt(sqr(qx_ + ex_) + sqr(qy_ + ey_)));
    lo = {-r, -r, std::min(p1_.z, p2_.z)};
    hi = {r, r, std::max(p1_.z, p2_.z)};
}

}  // namespace tessera
