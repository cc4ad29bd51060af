// SPDX-License-Identifier: GPL-3.0-or-later
// Small fixed-size vectors for hot loops (strand samples, solver state). Eigen is used where
// linear algebra is needed; these stay header-only and cheap to compile.
#pragma once

#include <cmath>
#include <cstddef>

namespace hairsr {

template <typename T>
struct Vec3 {
    T x = 0, y = 0, z = 0;

    constexpr Vec3() = default;
    constexpr Vec3(T x_, T y_, T z_) : x(x_), y(y_), z(z_) {}
    template <typename U>
    constexpr explicit Vec3(const Vec3<U>& o) : x(T(o.x)), y(T(o.y)), z(T(o.z)) {}

    constexpr T& operator[](size_t i) { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr T operator[](size_t i) const { return i == 0 ? x : (i == 1 ? y : z); }

    constexpr Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
    constexpr Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
    constexpr Vec3 operator-() const { return {-x, -y, -z}; }
    constexpr Vec3 operator*(T s) const { return {x * s, y * s, z * s}; }
    constexpr Vec3 operator/(T s) const { return {x / s, y / s, z / s}; }
    constexpr Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
    constexpr Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
    constexpr Vec3& operator*=(T s) { x *= s; y *= s; z *= s; return *this; }
    constexpr Vec3& operator/=(T s) { x /= s; y /= s; z /= s; return *this; }
    constexpr bool operator==(const Vec3& o) const { return x == o.x && y == o.y && z == o.z; }
    constexpr bool operator!=(const Vec3& o) const { return !(*this == o); }
};

template <typename T>
constexpr Vec3<T> operator*(T s, const Vec3<T>& v) { return v * s; }
template <typename T>
constexpr T dot(const Vec3<T>& a, const Vec3<T>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <typename T>
constexpr Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename T>
constexpr Vec3<T> cwiseMin(const Vec3<T>& a, const Vec3<T>& b) {
    return {a.x < b.x ? a.x : b.x, a.y < b.y ? a.y : b.y, a.z < b.z ? a.z : b.z};
}
template <typename T>
constexpr Vec3<T> cwiseMax(const Vec3<T>& a, const Vec3<T>& b) {
    return {a.x > b.x ? a.x : b.x, a.y > b.y ? a.y : b.y, a.z > b.z ? a.z : b.z};
}
template <typename T>
inline T lengthSquared(const Vec3<T>& v) { return dot(v, v); }
template <typename T>
inline T length(const Vec3<T>& v) { return std::sqrt(dot(v, v)); }
template <typename T>
inline T distance(const Vec3<T>& a, const Vec3<T>& b) { return length(a - b); }
/// Unit vector along v, or `fallback` when v is (nearly) zero.
template <typename T>
inline Vec3<T> normalizedOr(const Vec3<T>& v, const Vec3<T>& fallback) {
    T l = length(v);
    return l > T(1e-30) ? v / l : fallback;
}
/// `v` rounded to float, as storing it in a Vec3f rounds it. Use it where the rounded point is
/// computed with again (Vec3d(roundToFloat(p))): GCC 12.2 at -O2 and above drops the rounding
/// of (double)(float)x when its SLP vectorizer pairs the x and y of such a chain, and goes on
/// with the unrounded doubles (wrong code; tests/core/base/test_vec.cpp holds the pattern). The
/// empty asm hands each float over in a register the optimiser cannot see into.
inline Vec3<float> roundToFloat(const Vec3<double>& v) {
    float x = float(v.x), y = float(v.y), z = float(v.z);
#if defined(__GNUC__) && defined(__SSE2__)
    asm("" : "+x"(x), "+x"(y), "+x"(z));
#endif
    return {x, y, z};
}

template <typename T>
inline bool isFinite(const Vec3<T>& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

template <typename T>
struct Vec2 {
    T x = 0, y = 0;
    constexpr Vec2() = default;
    constexpr Vec2(T x_, T y_) : x(x_), y(y_) {}
    constexpr Vec2 operator+(const Vec2& o) const { return {x + o.x, y + o.y}; }
    constexpr Vec2 operator-(const Vec2& o) const { return {x - o.x, y - o.y}; }
    constexpr Vec2 operator*(T s) const { return {x * s, y * s}; }
    constexpr bool operator==(const Vec2& o) const { return x == o.x && y == o.y; }
};

using Vec3f = Vec3<float>;
using Vec3d = Vec3<double>;
using Vec2f = Vec2<float>;
using Vec2d = Vec2<double>;

/// Axis-aligned bounding box; empty when min > max.
template <typename T>
struct Box3 {
    Vec3<T> min{T(1e30), T(1e30), T(1e30)};
    Vec3<T> max{T(-1e30), T(-1e30), T(-1e30)};
    bool empty() const { return min.x > max.x; }
    void extend(const Vec3<T>& p) { min = cwiseMin(min, p); max = cwiseMax(max, p); }
    void extend(const Box3& b) { if (!b.empty()) { extend(b.min); extend(b.max); } }
    Vec3<T> size() const { return empty() ? Vec3<T>() : max - min; }
    Vec3<T> center() const { return (min + max) * T(0.5); }
};
using Box3f = Box3<float>;
using Box3d = Box3<double>;

}  // namespace hairsr
