// rrr/refine/dual: forward-mode dual numbers, value + N partial derivatives.
//
// The pose-graph residual is written once as a template (pose_graph_residual.h); our solver
// evaluates it on Dual<12> to get the exact gradient of one edge with respect to its two poses,
// and the Ceres cross-check evaluates the same template on ceres::Jet.
#pragma once

#include <cmath>

namespace rrr {

template <int N>
struct Dual {
  double a = 0.0;       // value
  double v[N] = {};     // derivatives

  Dual() = default;
  Dual(double value) : a(value) {}  // NOLINT: constants promote implicitly, as in ceres::Jet
  static Dual Variable(double value, int index) {
    Dual d(value);
    d.v[index] = 1.0;
    return d;
  }
  Dual& operator+=(const Dual& o) { return *this = *this + o; }
  Dual& operator-=(const Dual& o) { return *this = *this - o; }
  Dual& operator*=(const Dual& o) { return *this = *this * o; }

  friend Dual operator+(const Dual& x, const Dual& y) {
    Dual r(x.a + y.a);
    for (int i = 0; i < N; ++i) r.v[i] = x.v[i] + y.v[i];
    return r;
  }
  friend Dual operator-(const Dual& x, const Dual& y) {
    Dual r(x.a - y.a);
    for (int i = 0; i < N; ++i) r.v[i] = x.v[i] - y.v[i];
    return r;
  }
  friend Dual operator-(const Dual& x) {
    Dual r(-x.a);
    for (int i = 0; i < N; ++i) r.v[i] = -x.v[i];
    return r;
  }
  friend Dual operator*(const Dual& x, const Dual& y) {
    Dual r(x.a * y.a);
    for (int i = 0; i < N; ++i) r.v[i] = x.a * y.v[i] + y.a * x.v[i];
    return r;
  }
  friend Dual operator/(const Dual& x, const Dual& y) {
    const double inv = 1.0 / y.a;
    Dual r(x.a * inv);
    for (int i = 0; i < N; ++i) r.v[i] = (x.v[i] - r.a * y.v[i]) * inv;
    return r;
  }
  friend bool operator<(const Dual& x, double y) { return x.a < y; }
  friend bool operator>(const Dual& x, double y) { return x.a > y; }
  friend bool operator<=(const Dual& x, double y) { return x.a <= y; }
};

template <int N>
Dual<N> Chain(const Dual<N>& x, double value, double derivative) {
  Dual<N> r(value);
  for (int i = 0; i < N; ++i) r.v[i] = derivative * x.v[i];
  return r;
}
template <int N>
Dual<N> sin(const Dual<N>& x) { return Chain(x, std::sin(x.a), std::cos(x.a)); }
template <int N>
Dual<N> cos(const Dual<N>& x) { return Chain(x, std::cos(x.a), -std::sin(x.a)); }
template <int N>
Dual<N> sqrt(const Dual<N>& x) {
  const double s = std::sqrt(x.a);
  return Chain(x, s, 0.5 / s);
}

}  // namespace rrr
