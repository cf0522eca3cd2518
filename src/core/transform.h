// Affine/projective 4x4 transforms in double precision (scene description and camera set-up;
// geometry is transformed once at load time, so precision matters more than speed here).
#pragma once

#include <array>

#include "core/math.h"

namespace tessera {

struct Matrix4 {
    std::array<std::array<double, 4>, 4> m{};
    static Matrix4 identity();
    Matrix4 operator*(const Matrix4& o) const;
    Matrix4 transposed() const;
    /// Throws std::runtime_error when singular.
    Matrix4 inverse() const;
    bool operator==(const Matrix4&) const = default;
};

class Transform {
public:
    Transform() : m_(Matrix4::identity()), inv_(Matrix4::identity()) {}
    explicit Transform(const Matrix4& m);
    Transform(const Matrix4& m, const Matrix4& inv) : m_(m), inv_(inv) {}

    static Transform translate(const Vec3d& d);
    static Transform scale(const Vec3d& s);
    /// Rotation by `degrees` about `axis` (left-handed convention of pbrt: same matrix as pbrt's Rotate).
    static Transform rotate(double degrees, const Vec3d& axis);
    /// pbrt's LookAt: world-to-camera, camera looks along +z with +y up (left-handed).
    static Transform look_at(const Vec3d& eye, const Vec3d& look, const Vec3d& up);
    /// pbrt's Perspective(fov, n, f) projection (camera space to screen space).
    static Transform perspective(double fov_degrees, double n, double f);

    Transform operator*(const Transform& o) const { return {m_ * o.m_, o.inv_ * inv_}; }
    Transform inverse() const { return {inv_, m_}; }
    const Matrix4& matrix() const { return m_; }
    const Matrix4& inverse_matrix() const { return inv_; }
    bool is_identity() const { return m_ == Matrix4::identity(); }
    /// True when the 3x3 part has a negative determinant (mirrors flip triangle winding).
    bool swaps_handedness() const;

    Vec3d point(const Vec3d& p) const;   ///< applies with homogeneous divide
    Vec3d vector(const Vec3d& v) const;  ///< ignores translation
    Vec3d normal(const Vec3d& n) const;  ///< multiplies by the inverse transpose (not normalised)
    Vec3f point(const Vec3f& p) const { return Vec3f(point(Vec3d(p))); }
    Vec3f vector(const Vec3f& v) const { return Vec3f(vector(Vec3d(v))); }
    Vec3f normal(const Vec3f& n) const { return Vec3f(normal(Vec3d(n))); }

private:
    Matrix4 m_, inv_;
};

/// Householder reflection of x through the plane ⟂ w (w ≠ 0).
template <typename T>
Vec3T<T> reflect_through(const Vec3T<T>& x, const Vec3T<T>& w) {
    return x - w * (2 * dot(w, x) / dot(w, w));
}

/// pbrt-v4's RotateFromTo(from, to) applied to x: the reflection that swaps `from` with a
/// coordinate axis r, then the one that swaps r with `to` (Möller & Hughes 1999). r is the
/// first of x, y along which both unit vectors have a component below 0.72 in magnitude, else z.
/// rotate_from_to(to, from, ·) is its inverse (the same r, the reflections in reverse order).
template <typename T>
Vec3T<T> rotate_from_to(const Vec3T<T>& from, const Vec3T<T>& to, const Vec3T<T>& x) {
    const T limit = T(0.72);
    Vec3T<T> r{0, 0, 1};
    if (std::abs(from.x) < limit && std::abs(to.x) < limit)
        r = {1, 0, 0};
    else if (std::abs(from.y) < limit && std::abs(to.y) < limit)
        r = {0, 1, 0};
    const Vec3T<T> a = r - from, b = r - to;
    Vec3T<T> y = x;
    if (dot(a, a) > 0) y = reflect_through(y, a);
    if (dot(b, b) > 0) y = reflect_through(y, b);
    return y;
}

}  // namespace tessera
