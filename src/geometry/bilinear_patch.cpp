// Bilinear patches: the ray–patch intersection (the ray meets the isoline u = const where the
// two lines are coplanar, a quadratic in u; v and t then follow from Cramer's rule, all in
// double precision — the construction of Reshetov's "Cool Patches", our own code), pbrt-v4's
// uv/∂p/∂u/normal conventions, area by adaptive Gauss–Legendre quadrature, bilinear-warp
// sampling.
#include "geometry/bilinear_patch.h"

#include <algorithm>
#include <cmath>

#include "geometry/quadrics.h"

namespace tessera {

namespace {

template <typename T>
T lerp2(double t, const T& a, const T& b) {
    return a * (1 - t) + b * t;
}

Vec2f lerp_uv(double t, const Vec2f& a, const Vec2f& b) { return a * float(1 - t) + b * float(t); }

/// det[x y z] with x, y, z as columns.
double det3(const Vec3d& x, const Vec3d& y, const Vec3d& z) { return dot(x, cross(y, z)); }

/// x in [0, 1] with density ∝ (1 − x)·a + x·b (a, b >= 0), by inverting the CDF in the
/// cancellation-free form x = ξ(a + b) / (a + √((1 − ξ)a² + ξb²)).
double sample_linear(double xi, double a, double b) {
    if (a + b <= 0) return xi;
    const double s = std::sqrt((1 - xi) * a * a + xi * b * b);
    const double den = a + s;
    return den > 0 ? std::clamp(xi * (a + b) / den, 0.0, 1.0) : 0.0;
}

// 8-point Gauss–Legendre nodes and weights on [−1, 1] (positive half).
constexpr double kGlX[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                            0.9602898564975363};
constexpr double kGlW[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                            0.1012285362903763};

/// ∫∫ f over [u0, u1] × [v0, v1] by the 8×8 Gauss–Legendre product rule.
template <typename F>
double gauss_legendre(const F& f, double u0, double u1, double v0, double v1) {
    const double hu = 0.5 * (u1 - u0), hv = 0.5 * (v1 - v0);
    const double cu = u0 + hu, cv = v0 + hv;
    double sum = 0;
    for (int i = 0; i < 8; ++i) {
        const double xi = (i < 4 ? -kGlX[i] : kGlX[i - 4]), wi = kGlW[i < 4 ? i : i - 4];
        for (int j = 0; j < 8; ++j) {
            const double xj = (j < 4 ? -kGlX[j] : kGlX[j - 4]), wj = kGlW[j < 4 ? j : j - 4];
            sum += wi * wj * f(cu + hu * xi, cv + hv * xj);
        }
    }
    return sum * hu * hv;
}

/// Adaptive product rule: a cell is accepted when its four quarters agree with it to a
/// relative 1e-9 (or at depth 8, where only cells along a zero of the integrand remain).
template <typename F>
double adaptive_area(const F& f, double u0, double u1, double v0, double v1, double whole,
                     int depth) {
    const double um = 0.5 * (u0 + u1), vm = 0.5 * (v0 + v1);
    const double q[4] = {gauss_legendre(f, u0, um, v0, vm), gauss_legendre(f, um, u1, v0, vm),
                         gauss_legendre(f, u0, um, vm, v1), gauss_legendre(f, um, u1, vm, v1)};
    const double parts = q[0] + q[1] + q[2] + q[3];
    if (depth >= 8 || std::abs(parts - whole) <= 1e-9 * std::abs(parts)) return parts;
    return adaptive_area(f, u0, um, v0, vm, q[0], depth + 1) +
           adaptive_area(f, um, u1, v0, vm, q[1], depth + 1) +
           adaptive_area(f, u0, um, vm, v1, q[2], depth + 1) +
           adaptive_area(f, um, u1, vm, v1, q[3], depth + 1);
}

}  // namespace

BilinearPatchShape::BilinearPatchShape(const BilinearPatchCorners& corners, bool flip)
    : p00_(corners.p[0]),
      p10_(corners.p[1]),
      p01_(corners.p[2]),
      p11_(corners.p[3]),
      data_(corners),
      flip_(flip) {
    w_ = {length(normal_unnormalised(0, 0)), length(normal_unnormalised(1, 0)),
          length(normal_unnormalised(0, 1)), length(normal_unnormalised(1, 1))};
    const Vec3d q = p11_ - p10_ - p01_ + p00_;
    const double size = std::max(length(p10_ - p00_), length(p01_ - p00_));
    if (length(q) <= 1e-9 * size) {
        // A parallelogram (to rounding): ∂p/∂u × ∂p/∂v is constant.
        area_ = float(length(normal_unnormalised(0.5, 0.5)));
    } else {
        const auto f = [this](double u, double v) { return length(normal_unnormalised(u, v)); };
        area_ = float(adaptive_area(f, 0, 1, 0, 1, gauss_legendre(f, 0, 1, 0, 1), 0));
    }
}

Vec3d BilinearPatchShape::position(double u, double v) const {
    return lerp2(u, lerp2(v, p00_, p01_), lerp2(v, p10_, p11_));
}

Vec3d BilinearPatchShape::normal_unnormalised(double u, double v) const {
    const Vec3d dpdu = lerp2(v, p10_, p11_) - lerp2(v, p00_, p01_);
    const Vec3d dpdv = lerp2(u, p01_, p11_) - lerp2(u, p00_, p10_);
    return cross(dpdu, dpdv);
}

int BilinearPatchShape::roots(const Vec3d& o, const Vec3d& d, bool clip, Root out[2]) const {
    // The line p(u, ·) = a(u) + v·b(u) meets the ray iff (a(u) − o) × d ⟂ b(u): f(u) = 0 with
    // f quadratic, f(0) = c, f(1) = A + B + c.
    const Vec3d e10 = p10_ - p00_, e01 = p01_ - p00_, q = p11_ - p10_ - p01_ + p00_;
    const double c = dot(cross(p00_ - o, d), e01);
    const double f1 = dot(cross(p10_ - o, d), p11_ - p10_);
    const double a = dot(cross(e10, d), q);
    const double b = f1 - a - c;
    double us[2];
    if (!solve_quadratic(a, b, c, us[0], us[1])) return 0;
    int n = 0;
    for (int k = 0; k < 2; ++k) {
        double u = us[k];
        if (k == 1 && us[1] == us[0]) break;
        if (clip && !(u >= 0 && u <= 1)) continue;
        u = std::clamp(u, 0.0, 1.0);
        const Vec3d ao = p00_ + e10 * u - o, bu = e01 + q * u;
        const Vec3d perp = cross(d, bu);
        const double p2 = dot(perp, perp);
        if (!(p2 > 0)) continue;  // the ray runs parallel to this isoline
        double v = det3(ao, d, perp) / p2;
        const double t = det3(ao, bu, perp) / p2;
        if (clip && !(v >= 0 && v <= 1)) continue;
        v = std::clamp(v, 0.0, 1.0);
        out[n++] = {u, v, t};
    }
    return n;
}

bool BilinearPatchShape::intersect(const Vec3f& o, const Vec3f& d, float tmin, float tmax,
                                   float& t) const {
    Root r[2];
    const int n = roots(Vec3d(o), Vec3d(d), true, r);
    bool found = false;
    for (int k = 0; k < n; ++k) {
        const float tk = float(r[k].t);
        if (tk > tmin && tk < tmax && (!found || tk < t)) {
            t = tk;
            found = true;
        }
    }
    return found;
}

bool BilinearPatchShape::params_near(const Vec3d& o, const Vec3d& d, double t, double& u,
                                     double& v) const {
    Root r[2];
    const int n = roots(o, d, false, r);
    if (n == 0) return false;
    const int k = n == 2 && std::abs(r[1].t - t) < std::abs(r[0].t - t) ? 1 : 0;
    u = r[k].u;
    v = r[k].v;
    return true;
}

SurfacePoint BilinearPatchShape::surface_at(const Vec3f& o, const Vec3f& d, float t) const {
    double u = 0.5, v = 0.5;
    params_near(Vec3d(o), Vec3d(d), t, u, v);
    return point_at(u, v);
}

SurfacePoint BilinearPatchShape::surface_at_without_derivatives(const Vec3f& o, const Vec3f& d,
                                                                float t) const {
    double u = 0.5, v = 0.5;
    params_near(Vec3d(o), Vec3d(d), t, u, v);
    return point_at(u, v, false);
}

SurfacePoint BilinearPatchShape::point_at(double u, double v, bool derivatives) const {
    SurfacePoint sp;
    sp.p = Vec3f(position(u, v));
    Vec3d dpdu = lerp2(v, p10_, p11_) - lerp2(v, p00_, p01_);
    Vec3d dpdv = lerp2(u, p01_, p11_) - lerp2(u, p00_, p10_);
    Vec3d n = cross(dpdu, dpdv);
    // At a collapsed corner or edge: the diagonals' cross product has the same orientation.
    if (!(length_squared(n) > 0)) n = cross(p11_ - p00_, p01_ - p10_);
    if (!(length_squared(n) > 0)) n = {0, 0, 1};
    Vec3f ng = Vec3f(normalize(n));
    if (flip_) ng = -ng;
    sp.uv = {float(u), float(v)};
    // pbrt-v4's reciprocal partials of (u, v) with respect to the texture (s, t) (identity
    // without per-corner uv; zero where a partial of (s, t) vanishes).
    double duds = 1, dudt = 0, dvds = 0, dvdt = 1;
    if (data_.uv) {
        // pbrt-v4: uv interpolated bilinearly; ∂p/∂u, ∂p/∂v become ∂p/∂s, ∂p/∂t (∂p/∂t turned
        // to keep the orientation) when that leaves a valid frame.
        const auto& t = *data_.uv;
        sp.uv = lerp_uv(u, lerp_uv(v, t[0], t[2]), lerp_uv(v, t[1], t[3]));
        const Vec2f dstdu = lerp_uv(v, t[1], t[3]) - lerp_uv(v, t[0], t[2]);
        const Vec2f dstdv = lerp_uv(u, t[2], t[3]) - lerp_uv(u, t[0], t[1]);
        auto inv = [](float x) { return std::abs(x) < 1e-8f ? 0.0 : 1.0 / x; };
        duds = inv(dstdu.x);
        dvds = inv(dstdv.x);
        dudt = inv(dstdu.y);
        dvdt = inv(dstdv.y);
        const Vec3d dpds = dpdu * duds + dpdv * dvds;
        Vec3d dpdt = dpdu * dudt + dpdv * dvdt;
        if (length_squared(cross(dpds, dpdt)) > 0) {
            if (dot(cross(dpdu, dpdv), cross(dpds, dpdt)) < 0) dpdt = -dpdt;
            dpdu = dpds;
            dpdv = dpdt;
        }
    }
    sp.dpdu = Vec3f(dpdu);
    sp.dpdv = Vec3f(dpdv);
    // ∂n from the fundamental forms as pbrt-v4: first derivatives in (s, t), the one non-zero
    // second derivative ∂²p/∂u∂v in (u, v), the result taken to (s, t) by the partials above.
    if (derivatives) {
        Vec3d dndu, dndv;
        weingarten(dpdu, dpdv, {0, 0, 0}, (p00_ - p01_) + (p11_ - p10_), {0, 0, 0}, dndu, dndv);
        sp.dndu = Vec3f(dndu * duds + dndv * dvds);
        sp.dndv = Vec3f(dndu * dudt + dndv * dvdt);
    }
    sp.ng = sp.ns = ng;
    if (data_.n) {
        const auto& c = *data_.n;
        const Vec3f ns = lerp2(u, lerp2(v, c[0], c[2]), lerp2(v, c[1], c[3]));
        if (length_squared(ns) > 0) {
            sp.ns = normalize(ns);
            sp.ng = face_forward(ng, sp.ns);
            sp.tangents = ShadingTangents::kRotated;
            if (derivatives) {
                // The shading normal's derivatives are those of the interpolated corner normals.
                const Vec3f nu = lerp2(v, c[1], c[3]) - lerp2(v, c[0], c[2]);
                const Vec3f nv = lerp2(u, c[2], c[3]) - lerp2(u, c[0], c[1]);
                sp.dndu = nu * float(duds) + nv * float(dvds);
                sp.dndv = nu * float(dudt) + nv * float(dvdt);
            }
        }
    }
    return sp;
}

double BilinearPatchShape::pdf_area_at(double u, double v) const {
    const double sum = w_[0] + w_[1] + w_[2] + w_[3];
    const double dens =
        sum > 0 ? 4 * lerp2(u, lerp2(v, w_[0], w_[2]), lerp2(v, w_[1], w_[3])) / sum : 1.0;
    const double jac = length(normal_unnormalised(u, v));
    return jac > 0 ? dens / jac : 0.0;
}

ShapeSample BilinearPatchShape::sample_area(float u0, float u1) const {
    // Marginal in u ∝ lerp(u, w00 + w01, w10 + w11), then v given u ∝ lerp(v, a(u), b(u)).
    const double u = sample_linear(u0, w_[0] + w_[2], w_[1] + w_[3]);
    const double v = sample_linear(u1, lerp2(u, w_[0], w_[1]), lerp2(u, w_[2], w_[3]));
    ShapeSample s;
    s.sp = point_at(u, v, false);
    s.pdf = float(pdf_area_at(u, v));
    return s;
}

float BilinearPatchShape::pdf_solid_angle(const Vec3f& ref, const SurfacePoint& on) const {
    double u, v;
    if (!params_near(Vec3d(ref), Vec3d(on.p - ref), 1.0, u, v)) return 0;
    return area_to_solid_angle(ref, on, float(pdf_area_at(u, v)));
}

void BilinearPatchShape::bounds(Vec3f& lo, Vec3f& hi) const {
    lo = hi = data_.p[0];
    for (const Vec3f& c : data_.p)
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], c[k]);
            hi[k] = std::max(hi[k], c[k]);
        }
    pad_bounds(lo, hi);
}

}  // namespace tessera
