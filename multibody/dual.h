#pragma once
/// @file
/// Dual<S>: a value and its derivative along one parameter (forward-mode
/// differentiation), for scalars S = double or Interval. The dynamics
/// templated on the scalar (chain_dynamics.h) evaluated on Dual<Interval>
/// enclose, over a box of the parameter, both the torque and its derivative
/// along it: what the mean-value form of the N-joint stop check needs
/// (docs/method.md section 8). Only the operations the dynamics use are
/// defined: +, -, *, SinCos, Square.

#include <cmath>

#include "armguard/multibody/interval.h"

namespace armguard::multibody {

/// x + x' dr: `value` and `slope` = d value / dr.
template <typename S>
struct Dual {
  S value;  ///< the value (an enclosure over the box for S = Interval)
  S slope;  ///< its derivative along the parameter

  Dual() : value(0.0), slope(0.0) {}
  /// A constant (no slope).
  Dual(double constant) : value(constant), slope(0.0) {}  // NOLINT(google-explicit-constructor)
  Dual(const S& v, const S& d) : value(v), slope(d) {}

  friend Dual operator+(const Dual& a, const Dual& b) {
    return {a.value + b.value, a.slope + b.slope};
  }
  friend Dual operator-(const Dual& a, const Dual& b) {
    return {a.value - b.value, a.slope - b.slope};
  }
  friend Dual operator-(const Dual& a) { return {-a.value, -a.slope}; }
  friend Dual operator*(const Dual& a, const Dual& b) {
    return {a.value * b.value, a.slope * b.value + a.value * b.slope};
  }
  friend Dual operator*(double c, const Dual& a) { return {c * a.value, c * a.slope}; }
  friend Dual operator*(const Dual& a, double c) { return {a.value * c, a.slope * c}; }
  friend Dual operator+(double c, const Dual& a) { return {c + a.value, a.slope}; }
  friend Dual operator+(const Dual& a, double c) { return {a.value + c, a.slope}; }
  friend Dual operator-(double c, const Dual& a) { return {c - a.value, -a.slope}; }
  friend Dual operator-(const Dual& a, double c) { return {a.value - c, a.slope}; }
};

/// sin x and cos x of a scalar together: its own SinCos where it has one
/// (Interval, interval.h: both ranges from the same two endpoint calls,
/// where sin and cos apart make four; Dual, below), else sin and cos apart
/// (double, the tests' MPFR Real). The chain dynamics' AnglesOf calls it.
template <typename T>
void SinCosOf(const T& x, T* sin_x, T* cos_x) {
  if constexpr (requires { SinCos(x, sin_x, cos_x); }) {
    SinCos(x, sin_x, cos_x);
  } else {
    using std::cos;
    using std::sin;
    *sin_x = sin(x);
    *cos_x = cos(x);
  }
}

/// sin x and cos x together, the slopes from the same values (d sin x =
/// cos x dx, d cos x = -sin x dx).
template <typename S>
void SinCos(const Dual<S>& x, Dual<S>* sin_x, Dual<S>* cos_x) {
  S s, c;
  SinCosOf(x.value, &s, &c);
  *sin_x = {s, c * x.slope};
  *cos_x = {c, -(s * x.slope)};
}

/// d x^2 = 2 x dx.
template <typename S>
Dual<S> Square(const Dual<S>& x) {
  return {Square(x.value), 2.0 * (x.value * x.slope)};
}

}  // namespace armguard::multibody
