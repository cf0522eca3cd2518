// Transform construction and application; matches pbrt-v4's matrix conventions (column vectors,
// M * p), so the same scene file gives the same world-space geometry.
#include "core/transform.h"

#include <cmath>
#include <stdexcept>

namespace tessera {

Matrix4 Matrix4::identity() {
    Matrix4 r;
    for (int i = 0; i < 4; ++i) r.m[i][i] = 1.0;
    return r;
}

Matrix4 Matrix4::operator*(const Matrix4& o) const {
    Matrix4 r;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += m[i][k] * o.m[k][j];
            r.m[i][j] = s;
        }
    return r;
}

Matrix4 Matrix4::transposed() const {
    Matrix4 r;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) r.m[i][j] = m[j][i];
    return r;
}

Matrix4 Matrix4::inverse() const {
    // Gauss-Jordan elimination with partial pivoting.
    std::array<std::array<double, 8>, 4> a{};
    for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) a[i][j] = m[i][j];
        a[i][4 + i] = 1.0;
    }
    for (int c = 0; c < 4; ++c) {
        int p = c;
        for (int r = c + 1; r < 4; ++r)
            if (std::abs(a[r][c]) > std::abs(a[p][c])) p = r;
        if (std::abs(a[p][c]) < 1e-300) throw std::runtime_error("singular matrix");
        std::swap(a[c], a[p]);
        const double inv = 1.0 / a[c][c];
        for (int j = 0; j < 8; ++j) a[c][j] *= inv;
        for (int r = 0; r < 4; ++r) {
            if (r == c) continue;
            const double f = a[r][c];
            if (f == 0) continue;
            for (int j = 0; j < 8; ++j) a[r][j] -= f * a[c][j];
        }
    }
    Matrix4 r;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) r.m[i][j] = a[i][4 + j];
    return r;
}

Transform::Transform(const Matrix4& m) : m_(m), inv_(m.inverse()) {}

Transform Transform::translate(const Vec3d& d) {
    Matrix4 m = Matrix4::identity(), inv = Matrix4::identity();
    for (int i = 0; i < 3; ++i) {
        m.m[i][3] = d[i];
        inv.m[i][3] = -d[i];
    }
    return {m, inv};
}

Transform Transform::scale(const Vec3d& s) {
    Matrix4 m = Matrix4::identity(), inv = Matrix4::identity();
    for (int i = 0; i < 3; ++i) {
        m.m[i][i] = s[i];
        inv.m[i][i] = 1.0 / s[i];
    }
    return {m, inv};
}

Transform Transform::rotate(double degrees, const Vec3d& axis) {
    const Vec3d a = normalize(axis);
    const double theta = degrees * M_PI / 180.0;
    const double s = std::sin(theta), c = std::cos(theta);
    Matrix4 m = Matrix4::identity();
    m.m[0][0] = a.x * a.x + (1 - a.x * a.x) * c;
    m.m[0][1] = a.x * a.y * (1 - c) - a.z * s;
    m.m[0][2] = a.x * a.z * (1 - c) + a.y * s;
    m.m[1][0] = a.x * a.y * (1 - c) + a.z * s;
    m.m[1][1] = a.y * a.y + (1 - a.y * a.y) * c;
    m.m[1][2] = a.y * a.z * (1 - c) - a.x * s;
    m.m[2][0] = a.x * a.z * (1 - c) - a.y * s;
    m.m[2][1] = a.y * a.z * (1 - c) + a.x * s;
    m.m[2][2] = a.z * a.z + (1 - a.z * a.z) * c;
    return {m, m.transposed()};
}

Transform Transform::look_at(const Vec3d& eye, const Vec3d& look, const Vec3d& up) {
    Matrix4 w2c_inv = Matrix4::identity();  // camera-to-world
    const Vec3d dir = normalize(look - eye);
    const Vec3d upn = normalize(up);
    if (length(cross(upn, dir)) < 1e-12)
        throw std::runtime_error("LookAt: up vector and viewing direction are parallel");
    const Vec3d right = normalize(cross(upn, dir));
    const Vec3d new_up = cross(dir, right);
    for (int i = 0; i < 3; ++i) {
        w2c_inv.m[i][0] = right[i];
        w2c_inv.m[i][1] = new_up[i];
        w2c_inv.m[i][2] = dir[i];
        w2c_inv.m[i][3] = eye[i];
    }
    return {w2c_inv.inverse(), w2c_inv};
}

Transform Transform::perspective(double fov_degrees, double n, double f) {
    Matrix4 persp;
    persp.m[0][0] = 1;
    persp.m[1][1] = 1;
    persp.m[2][2] = f / (f - n);
    persp.m[2][3] = -f * n / (f - n);
    persp.m[3][2] = 1;
    const double inv_tan = 1.0 / std::tan(fov_degrees * M_PI / 360.0);
    return Transform::scale({inv_tan, inv_tan, 1}) * Transform(persp);
}

bool Transform::swaps_handedness() const {
    const auto& a = m_.m;
    const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                       a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                       a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    return det < 0;
}

Vec3d Transform::point(const Vec3d& p) const {
    const auto& a = m_.m;
    const double x = a[0][0] * p.x + a[0][1] * p.y + a[0][2] * p.z + a[0][3];
    const double y = a[1][0] * p.x + a[1][1] * p.y + a[1][2] * p.z + a[1][3];
    const double z = a[2][0] * p.x + a[2][1] * p.y + a[2][2] * p.z + a[2][3];
    const double w = a[3][0] * p.x + a[3][1] * p.y + a[3][2] * p.z + a[3][3];
    return w == 1.0 ? Vec3d{x, y, z} : Vec3d{x / w, y / w, z / w};
}

Vec3d Transform::vector(const Vec3d& v) const {
    const auto& a = m_.m;
    return {a[0][0] * v.x + a[0][1] * v.y + a[0][2] * v.z,
            a[1][0] * v.x + a[1][1] * v.y + a[1][2] * v.z,
            a[2][0] * v.x + a[2][1] * v.y + a[2][2] * v.z};
}

Vec3d Transform::normal(const Vec3d& n) const {
    const auto& a = inv_.m;  // inverse transpose
    return {a[0][0] * n.x + a[1][0] * n.y + a[2][0] * n.z,
            a[0][1] * n.x + a[1][1] * n.y + a[2][1] * n.z,
            a[0][2] * n.x + a[1][2] * n.y + a[2][2] * n.z};
}

}  // namespace tessera
