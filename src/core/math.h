// Small vector algebra for the renderer: 3-vectors (float for geometry, double for references),
// 2-vectors, orthonormal frames. Header-only because everything in the hot path uses it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace tessera {

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kInvPi = 0.31830988618379067154f;
inline constexpr float kInfinity = std::numeric_limits<float>::infinity();

template <typename T>
struct Vec3T {
    T x = 0, y = 0, z = 0;
    constexpr Vec3T() = default;
    constexpr Vec3T(T x_, T y_, T z_) : x(x_), y(y_), z(z_) {}
    template <typename U>
    constexpr explicit Vec3T(const Vec3T<U>& o) : x(T(o.x)), y(T(o.y)), z(T(o.z)) {}
    constexpr T operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr T& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr Vec3T operator+(const Vec3T& o) const { return {x + o.x, y + o.y, z + o.z}; }
    constexpr Vec3T operator-(const Vec3T& o) const { return {x - o.x, y - o.y, z - o.z}; }
    constexpr Vec3T operator-() const { return {-x, -y, -z}; }
    constexpr Vec3T operator*(T s) const { return {x * s, y * s, z * s}; }
    constexpr Vec3T operator/(T s) const { return {x / s, y / s, z / s}; }
    constexpr Vec3T operator*(const Vec3T& o) const { return {x * o.x, y * o.y, z * o.z}; }
    constexpr Vec3T& operator+=(const Vec3T& o) { x += o.x; y += o.y; z += o.z; return *this; }
    constexpr Vec3T& operator-=(const Vec3T& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
    constexpr Vec3T& operator*=(T s) { x *= s; y *= s; z *= s; return *this; }
    constexpr bool operator==(const Vec3T&) const = default;
};

using Vec3f = Vec3T<float>;
using Vec3d = Vec3T<double>;

template <typename T>
constexpr Vec3T<T> operator*(T s, const Vec3T<T>& v) { return v * s; }
template <typename T>
constexpr T dot(const Vec3T<T>& a, const Vec3T<T>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <typename T>
constexpr Vec3T<T> cross(const Vec3T<T>& a, const Vec3T<T>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename T>
inline T length_squared(const Vec3T<T>& v) { return dot(v, v); }
template <typename T>
inline T length(const Vec3T<T>& v) { return std::sqrt(dot(v, v)); }
template <typename T>
inline Vec3T<T> normalize(const Vec3T<T>& v) { return v / length(v); }
template <typename T>
inline T max_component(const Vec3T<T>& v) { return std::max(v.x, std::max(v.y, v.z)); }
template <typename T>
inline Vec3T<T> abs(const Vec3T<T>& v) { return {std::abs(v.x), std::abs(v.y), std::abs(v.z)}; }
/// Flips n to lie in the hemisphere of v.
template <typename T>
inline Vec3T<T> face_forward(const Vec3T<T>& n, const Vec3T<T>& v) { return dot(n, v) < 0 ? -n : n; }

struct Vec2f {
    float x = 0, y = 0;
    constexpr Vec2f operator+(const Vec2f& o) const { return {x + o.x, y + o.y}; }
    constexpr Vec2f operator-(const Vec2f& o) const { return {x - o.x, y - o.y}; }
    constexpr Vec2f operator*(float s) const { return {x * s, y * s}; }
};

/// Right-handed orthonormal basis around a unit normal (Duff et al. 2017, branchless).
struct Frame {
    Vec3f s, t, n;
    static Frame from_normal(const Vec3f& n) {
        const float sign = std::copysign(1.0f, n.z);
        const float a = -1.0f / (sign + n.z);
        const float b = n.x * n.y * a;
        return {{1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x},
                {b, sign + n.y * n.y * a, -n.y},
                n};
    }
    /// Frame whose first axis is the tangent `dpdu` projected onto the plane of n (pbrt-v4's
    /// shading frame: anisotropic roughness follows u); from_normal(n) when dpdu is zero or
    /// parallel to n.
    static Frame from_normal_tangent(const Vec3f& n, const Vec3f& dpdu) {
        const Vec3f s = dpdu - n * dot(n, dpdu);
        const float len2 = dot(s, s);
        if (!(len2 > 1e-12f * std::max(1e-30f, dot(dpdu, dpdu)))) return from_normal(n);
        const Vec3f x = s * (1.0f / std::sqrt(len2));
        return {x, cross(n, x), n};
    }
    Vec3f to_local(const Vec3f& v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
    Vec3f to_world(const Vec3f& v) const { return s * v.x + t * v.y + n * v.z; }
};

inline float safe_sqrt(float x) { return std::sqrt(std::max(0.0f, x)); }
inline float sqr(float x) { return x * x; }
inline double sqr(double x) { return x * x; }
inline float lerp(float t, float a, float b) { return (1 - t) * a + t * b; }

/// std::lround(x) for x ≥ 0 (halves away from zero), without the libm call: truncation is exact,
/// and so is x − trunc(x) (Sterbenz for x ≥ 1, x itself below 1). The 1 nm spectral tables read
/// at lround(λ) use it on every lookup.
inline long lround_nonnegative(float x) {
    const long i = long(x);
    return x - float(i) >= 0.5f ? i + 1 : i;
}

struct Ray {
    Vec3f o, d;
    float tmin = 0.0f, tmax = kInfinity;
};

/// Offsets a ray origin along the geometric normal so a new ray does not re-hit its surface;
/// the offset scales with the magnitude of the point (float error grows with it).
inline Vec3f offset_ray_origin(const Vec3f& p, const Vec3f& ng, const Vec3f& w) {
    const float mag = std::max(1.0f, max_component(abs(p)));
    const float eps = 1e-4f * mag;
    return dot(ng, w) >= 0 ? p + ng * eps : p - ng * eps;
}

}  // namespace tessera
