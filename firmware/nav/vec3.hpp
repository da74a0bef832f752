// 3-vectors for the on-board navigation: V3<double> (Vec3) for absolute
// quantities (positions of ~7e6 m need double: float32 resolves only
// ~0.5 m there, DESIGN.md §8) and V3<float> (Vec3f) for accelerations and
// increments, which float holds well. Plain value types.
#pragma once
#include <cmath>

namespace swarmsat::nav {

template <class S>
struct V3 {
  S x = 0, y = 0, z = 0;
  constexpr V3 operator+(const V3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr V3 operator-(const V3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr V3 operator*(S k) const { return {x * k, y * k, z * k}; }
  constexpr V3& operator+=(const V3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  constexpr S operator[](int i) const { return i == 0 ? x : i == 1 ? y : z; }
  constexpr S& at(int i) { return i == 0 ? x : i == 1 ? y : z; }
  template <class D>
  constexpr V3<D> as() const {
    return {static_cast<D>(x), static_cast<D>(y), static_cast<D>(z)};
  }
};
using Vec3 = V3<double>;
using Vec3f = V3<float>;

template <class S>
constexpr V3<S> operator*(S k, const V3<S>& v) {
  return v * k;
}
template <class S>
constexpr S dot(const V3<S>& a, const V3<S>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class S>
constexpr V3<S> cross(const V3<S>& a, const V3<S>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class S>
inline S norm(const V3<S>& v) {
  return std::sqrt(dot(v, v));
}

}  // namespace swarmsat::nav
