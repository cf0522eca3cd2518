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

}  // namespace tessera
