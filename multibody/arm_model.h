#pragma once
/// @file
/// Closed-form dynamics of the planar two-link arm, docs/method.md section 1,
/// written once and templated on the scalar (double for the controller and
/// the analytic plant, multibody::Interval for the guard).
///
///   M(q) q'' + C(q, q') q' + G(q) = tau                                 (1)
///
/// Pinocchio-style: an immutable ArmModel<T> holds the constants the
/// equations need; the algorithms are free functions on it.
///
/// The constants are written in forms linear in the payload mass m_p so that
/// an interval payload [a, b] encloses them tightly and det M stays positive
/// (docs/method.md section 1):
///   M11 = alpha + 2 beta cos q2,  M12 = delta + beta cos q2,  M22 = delta
///   h   = beta sin q2,            det M = det0 + beta^2 sin^2 q2
///   G   = [g1 cos q1 + g2 cos(q1 + q2), g2 cos(q1 + q2)]

#include <array>
#include <cmath>
#include <type_traits>

#include "armguard/multibody/arm_parameters.h"

namespace armguard::multibody {

/// A per-joint pair (q1, q2), of scalar T.
template <typename T>
using Vec2 = std::array<T, 2>;

/// A 2x2 matrix, row major: m[row][col].
template <typename T>
struct Mat2 {
  std::array<std::array<T, 2>, 2> m;  ///< the entries, m[row][col]
  /// Entry (row, col).
  const T& operator()(int row, int col) const { return m[row][col]; }
  /// Entry (row, col), writable.
  T& operator()(int row, int col) { return m[row][col]; }
};

/// Customisation point: x^2 as one operation (for intervals it is tighter
/// than x * x, which loses the dependency). Overloaded for Interval in
/// interval.h.
inline double Square(double x) { return x * x; }

/// The constants of the closed-form model, for scalar T.
template <typename T>
struct ArmModel {
  T alpha;               ///< I1 + m1 c1^2 + I2' + m2' (l1^2 + c2'^2)
  T beta;                ///< m2' l1 c2'  (h0 of docs/method.md)
  T delta;               ///< I2' + m2' c2'^2
  T det0;                ///< (alpha - delta) delta - beta^2, linear in m_p, > 0
  T gravity1;            ///< g (m1 c1 + m2' l1)
  T gravity2;            ///< g m2' c2'
  double length1 = 0.0;  ///< l1, m
  double length2 = 0.0;  ///< l2, m
};

namespace internal {

/// The constants of `parameters` as affine functions of the payload mass
/// m_p: `base` at m_p = 0 and `per_kg` the slope of each (its det0 is a
/// slope, not an arm's). The one place the payload enters the model; every
/// constant is computed in T from the (exact) double parameters.
template <typename T>
void PayloadAffineConstants(const ArmParameters& parameters, ArmModel<T>* base,
                            ArmModel<T>* per_kg) {
  const ArmParameters p = WithSlenderRodDefaults(parameters);
  const T m1(p.links[0].mass), l1(p.links[0].length), c1(p.links[0].com), i1(p.links[0].inertia);
  const T m2(p.links[1].mass), l2(p.links[1].length), c2(p.links[1].com), i2(p.links[1].inertia);
  const T g(p.gravity);
  const T delta0 = i2 + m2 * Square(c2);
  base->alpha = i1 + m1 * Square(c1) + m2 * Square(l1) + delta0;
  base->beta = l1 * m2 * c2;
  base->delta = delta0;
  // (alpha - delta) delta - beta^2: the m_p^2 terms cancel exactly. At
  // m_p = 0 it is J1 delta0 + m2 l1^2 I2 with J1 = I1 + m1 c1^2: written
  // without the subtraction, so no cancellation can make its enclosure
  // straddle 0 (Validate ensures J1, delta0 > 0).
  const T joint1_inertia = i1 + m1 * Square(c1);
  base->det0 = joint1_inertia * delta0 + m2 * Square(l1) * i2;
  base->gravity1 = g * (m1 * c1 + m2 * l1);
  base->gravity2 = g * (m2 * c2);
  per_kg->alpha = Square(l1) + Square(l2);
  per_kg->beta = l1 * l2;
  per_kg->delta = Square(l2);
  per_kg->det0 = joint1_inertia * Square(l2) + Square(l1) * (i2 + m2 * Square(l2 - c2));
  per_kg->gravity1 = g * l1;
  per_kg->gravity2 = g * l2;
  base->length1 = per_kg->length1 = p.links[0].length;
  base->length2 = per_kg->length2 = p.links[1].length;
}

}  // namespace internal

/// Builds the model of `parameters` carrying `payload` (a double, or an
/// Interval [a, b] for a payload known only to lie in that range); the
/// parameters' own `payload` field is ignored here. Each constant is
/// base + payload per_kg (internal::PayloadAffineConstants), so for
/// intervals it is a rigorous enclosure. Validates `parameters`.
template <typename T>
ArmModel<T> MakeArmModel(const ArmParameters& parameters, const T& payload) {
  Validate(parameters);
  ArmModel<T> base{}, per_kg{};
  internal::PayloadAffineConstants(parameters, &base, &per_kg);
  ArmModel<T> model = base;
  model.alpha = base.alpha + payload * per_kg.alpha;
  model.beta = base.beta + payload * per_kg.beta;
  model.delta = base.delta + payload * per_kg.delta;
  model.det0 = base.det0 + payload * per_kg.det0;
  model.gravity1 = base.gravity1 + payload * per_kg.gravity1;
  model.gravity2 = base.gravity2 + payload * per_kg.gravity2;
  return model;
}

/// The sines and cosines of the joint angles that M(q), C(q, q') q' and
/// G(q) use: computed once where several evaluations share a state (the
/// guard's screens evaluate both ends of a payload interval at each).
template <typename T>
struct ArmTrigonometry {
  // Not an aggregate: a call such as MassMatrix(model, {q1, q2}) must mean
  // the angles.
  ArmTrigonometry() = default;
  T sin_q2{}, cos_q2{}, cos_q1{}, cos_q12{};
};

template <typename T>
ArmTrigonometry<T> TrigonometryAt(const Vec2<T>& q) {
  using std::cos;
  using std::sin;
  ArmTrigonometry<T> trig;
  trig.sin_q2 = sin(q[1]);
  trig.cos_q2 = cos(q[1]);
  trig.cos_q1 = cos(q[0]);
  trig.cos_q12 = cos(q[0] + q[1]);
  return trig;
}

/// The trigonometry at q that this model's dynamics need: an arm in a
/// horizontal plane (no gravity, in doubles) has G(q) = 0 and no use for
/// the cosines of q1 and q1 + q2, which the plant and the controller would
/// otherwise compute at every derivative. Intervals always get all four.
template <typename T>
ArmTrigonometry<T> TrigonometryFor(const ArmModel<T>& model, const Vec2<T>& q) {
  if constexpr (std::is_floating_point_v<T>) {
    if (model.gravity1 == 0.0 && model.gravity2 == 0.0) {
      ArmTrigonometry<T> trig;  // cos_q1 = cos_q12 = 0: G(q) = 0 either way
      trig.sin_q2 = std::sin(q[1]);
      trig.cos_q2 = std::cos(q[1]);
      return trig;
    }
  }
  return TrigonometryAt(q);
}

/// M(q), the joint-space mass matrix, from the trigonometry at q.
template <typename T>
Mat2<T> MassMatrix(const ArmModel<T>& model, const ArmTrigonometry<T>& trig) {
  const T bc = model.beta * trig.cos_q2;
  Mat2<T> mass{};
  mass(0, 0) = model.alpha + 2.0 * bc;
  mass(0, 1) = model.delta + bc;
  mass(1, 0) = mass(0, 1);
  mass(1, 1) = model.delta;
  return mass;
}

/// M(q), the joint-space mass matrix.
template <typename T>
Mat2<T> MassMatrix(const ArmModel<T>& model, const Vec2<T>& q) {
  using std::cos;
  ArmTrigonometry<T> trig;
  trig.cos_q2 = cos(q[1]);
  return MassMatrix(model, trig);
}

/// det M(q) = det0 + beta^2 sin^2 q2 (positive for every q), from the
/// trigonometry at q.
template <typename T>
T MassMatrixDeterminant(const ArmModel<T>& model, const ArmTrigonometry<T>& trig) {
  return model.det0 + Square(model.beta) * Square(trig.sin_q2);
}

/// det M(q) = det0 + beta^2 sin^2 q2 (positive for every q).
template <typename T>
T MassMatrixDeterminant(const ArmModel<T>& model, const Vec2<T>& q) {
  using std::sin;
  ArmTrigonometry<T> trig;
  trig.sin_q2 = sin(q[1]);
  return MassMatrixDeterminant(model, trig);
}

/// M(q)^-1, as the adjugate over the determinant, from the trigonometry at q.
template <typename T>
Mat2<T> InverseMassMatrix(const ArmModel<T>& model, const ArmTrigonometry<T>& trig) {
  const Mat2<T> mass = MassMatrix(model, trig);
  const T det = MassMatrixDeterminant(model, trig);
  Mat2<T> inverse{};
  inverse(0, 0) = mass(1, 1) / det;
  inverse(0, 1) = -mass(0, 1) / det;
  inverse(1, 0) = inverse(0, 1);
  inverse(1, 1) = mass(0, 0) / det;
  return inverse;
}

/// M(q)^-1, as the adjugate over the determinant.
template <typename T>
Mat2<T> InverseMassMatrix(const ArmModel<T>& model, const Vec2<T>& q) {
  return InverseMassMatrix(model, TrigonometryAt(q));
}

/// C(q, q') q', the Coriolis and centrifugal torques, from the trigonometry at q.
template <typename T>
Vec2<T> CoriolisTimesVelocity(const ArmModel<T>& model, const ArmTrigonometry<T>& trig,
                              const Vec2<T>& v) {
  const T h = model.beta * trig.sin_q2;
  return {-h * (2.0 * v[0] * v[1] + Square(v[1])), h * Square(v[0])};
}

/// C(q, q') q', the Coriolis and centrifugal torques.
template <typename T>
Vec2<T> CoriolisTimesVelocity(const ArmModel<T>& model, const Vec2<T>& q, const Vec2<T>& v) {
  using std::sin;
  ArmTrigonometry<T> trig;
  trig.sin_q2 = sin(q[1]);
  return CoriolisTimesVelocity(model, trig, v);
}

/// G(q), the gravity torques, from the trigonometry at q.
template <typename T>
Vec2<T> Gravity(const ArmModel<T>& model, const ArmTrigonometry<T>& trig) {
  const T& c12 = trig.cos_q12;
  return {model.gravity1 * trig.cos_q1 + model.gravity2 * c12, model.gravity2 * c12};
}

/// G(q), the gravity torques.
template <typename T>
Vec2<T> Gravity(const ArmModel<T>& model, const Vec2<T>& q) {
  using std::cos;
  ArmTrigonometry<T> trig;
  trig.cos_q1 = cos(q[0]);
  trig.cos_q12 = cos(q[0] + q[1]);
  return Gravity(model, trig);
}

/// tau = M(q) a + C(q, q') q' + G(q), equation (1), from the trigonometry
/// at q.
template <typename T>
Vec2<T> InverseDynamics(const ArmModel<T>& model, const ArmTrigonometry<T>& trig, const Vec2<T>& v,
                        const Vec2<T>& a) {
  const Mat2<T> mass = MassMatrix(model, trig);
  const Vec2<T> bias = CoriolisTimesVelocity(model, trig, v);
  const Vec2<T> gravity = Gravity(model, trig);
  return {mass(0, 0) * a[0] + mass(0, 1) * a[1] + bias[0] + gravity[0],
          mass(1, 0) * a[0] + mass(1, 1) * a[1] + bias[1] + gravity[1]};
}

/// tau = M(q) a + C(q, q') q' + G(q), equation (1).
template <typename T>
Vec2<T> InverseDynamics(const ArmModel<T>& model, const Vec2<T>& q, const Vec2<T>& v,
                        const Vec2<T>& a) {
  return InverseDynamics(model, TrigonometryFor(model, q), v, a);
}

/// q'' = M(q)^-1 (tau - C(q, q') q' - G(q)).
template <typename T>
Vec2<T> ForwardDynamics(const ArmModel<T>& model, const Vec2<T>& q, const Vec2<T>& v,
                        const Vec2<T>& tau) {
  const ArmTrigonometry<T> trig = TrigonometryFor(model, q);
  const Mat2<T> inverse = InverseMassMatrix(model, trig);
  const Vec2<T> bias = CoriolisTimesVelocity(model, trig, v);
  const Vec2<T> gravity = Gravity(model, trig);
  const T f0 = tau[0] - bias[0] - gravity[0];
  const T f1 = tau[1] - bias[1] - gravity[1];
  return {inverse(0, 0) * f0 + inverse(0, 1) * f1, inverse(1, 0) * f0 + inverse(1, 1) * f1};
}

/// p_WE: position of the end effector (tip of link 2) in the base frame.
template <typename T>
Vec2<T> EndEffectorPosition(const ArmModel<T>& model, const Vec2<T>& q) {
  using std::cos;
  using std::sin;
  const T q12 = q[0] + q[1];
  return {model.length1 * cos(q[0]) + model.length2 * cos(q12),
          model.length1 * sin(q[0]) + model.length2 * sin(q12)};
}

/// The arm model split by payload: every constant of ArmModel is affine in
/// the payload mass m_p, model(m_p) = base + m_p per_kg, and M(q), C(q,q')q',
/// G(q) and the inverse dynamics are linear in those constants. So over a
/// payload interval P = [a, b],
///
///   tau(q, q', q'') = tau_base(q, q', q'') + P tau_per_kg(q, q', q'')
///
/// uses P once per result. Evaluating ArmModel<Interval> with P inside every
/// constant (MakeArmModel) encloses the same set, but loses the dependency
/// between the constants: at a point state its torque enclosure can be
/// hundreds of times the true spread over the payloads (M11 alone carries
/// (l1 + l2)^2 / (l1 - l2)^2 = 535 for the paper's arm at cos q2 = -1);
/// this form is exact up to rounding at a point state. Use it for the
/// torque checks; M^-1 and forward dynamics are not linear in the constants
/// and need MakeArmModel.
template <typename T>
struct PayloadSplitModel {
  ArmModel<T> base;    ///< the arm without payload (m_p = 0)
  ArmModel<T> per_kg;  ///< what each kg at the tip adds to every constant
                       ///< (not an arm by itself: its det0 is a slope)
  T payload;           ///< the payload mass (range), kg
};

/// Builds the split model of `parameters` carrying `payload` (the
/// parameters' own payload field is ignored). Validates `parameters`.
template <typename T>
PayloadSplitModel<T> MakePayloadSplitModel(const ArmParameters& parameters, const T& payload) {
  Validate(parameters);
  PayloadSplitModel<T> split{};
  internal::PayloadAffineConstants(parameters, &split.base, &split.per_kg);
  split.payload = payload;
  return split;
}

/// M(q) = M_base(q) + m_p M_per_kg(q).
template <typename T>
Mat2<T> MassMatrix(const PayloadSplitModel<T>& model, const Vec2<T>& q) {
  const Mat2<T> base = MassMatrix(model.base, q);
  const Mat2<T> per_kg = MassMatrix(model.per_kg, q);
  Mat2<T> mass{};
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) mass(i, j) = base(i, j) + model.payload * per_kg(i, j);
  }
  return mass;
}

namespace internal {
template <typename T>
Vec2<T> Combine(const T& payload, const Vec2<T>& base, const Vec2<T>& per_kg) {
  return {base[0] + payload * per_kg[0], base[1] + payload * per_kg[1]};
}
}  // namespace internal

/// C(q, q') q' = base + m_p per_kg.
template <typename T>
Vec2<T> CoriolisTimesVelocity(const PayloadSplitModel<T>& model, const Vec2<T>& q,
                              const Vec2<T>& v) {
  return internal::Combine(model.payload, CoriolisTimesVelocity(model.base, q, v),
                           CoriolisTimesVelocity(model.per_kg, q, v));
}

/// G(q) = base + m_p per_kg.
template <typename T>
Vec2<T> Gravity(const PayloadSplitModel<T>& model, const Vec2<T>& q) {
  return internal::Combine(model.payload, Gravity(model.base, q), Gravity(model.per_kg, q));
}

/// tau = tau_base + m_p tau_per_kg, equation (1).
template <typename T>
Vec2<T> InverseDynamics(const PayloadSplitModel<T>& model, const Vec2<T>& q, const Vec2<T>& v,
                        const Vec2<T>& a) {
  return internal::Combine(model.payload, InverseDynamics(model.base, q, v, a),
                           InverseDynamics(model.per_kg, q, v, a));
}

}  // namespace armguard::multibody
