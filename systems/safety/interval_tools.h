#pragma once
/// @file
/// Small interval helpers shared by the guard's checks: range verdicts,
/// the torque verdict of (35)-(37), a rigorous enclosure of b^k on [0, 1]
/// and the counter of torque enclosures.

#include <algorithm>
#include <cmath>
#include <limits>

#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/interval.h"
#include "armguard/systems/safety/guard_model.h"
#include "armguard/systems/safety/verdict.h"

namespace armguard::safety {

/// Work done by the checks (reported in the guard's statistics), and the
/// hard bound on it (GuardSettings::max_enclosures per sample).
struct CheckCounters {
  long torque_enclosures = 0;  ///< interval evaluations of (1)
  /// No check evaluates the dynamics once torque_enclosures has reached
  /// this: it answers undecided instead, which every caller reads as "not
  /// verified" (never valid), so the bound costs optimality, never safety.
  long enclosure_limit = std::numeric_limits<long>::max();
  /// Some check answered undecided because the bound was reached.
  bool cut = false;
  /// True, and records the cut, when no enclosure is left: the caller must
  /// answer undecided without evaluating. Called before every enclosure.
  bool OutOfWork() {
    if (!Spent()) return false;
    cut = true;
    return true;
  }
  /// The bound is reached (a bisection need not go on).
  bool Spent() const { return torque_enclosures >= enclosure_limit; }
};

/// A degenerate interval [x, x].
inline Interval Point(double x) { return Interval(x, x); }

/// The intersection of two enclosures of one value: both contain it, so
/// their intersection does. An empty one, which rounding alone can make,
/// falls back to `kept`; an empty (NaN) `kept` stays empty, and an empty
/// `other` leaves `kept` as it is.
inline Interval IntersectEnclosures(const Interval& kept, const Interval& other) {
  const double lower = std::max(kept.lower(), other.lower());
  const double upper = std::min(kept.upper(), other.upper());
  return lower <= upper ? Interval(lower, upper) : kept;
}

/// A bound on the rounding of a planned position of magnitude about m:
/// four spacings of doubles there (the N-joint stop checks).
inline double RoundingOfPositions(double m) { return 4.0 * (multibody::NextUp(m) - m); }

/// valid: x inside [lower, upper]; invalid: x disjoint from it; else
/// undecided. An empty (NaN) x is undecided, never valid.
inline Verdict RangeVerdict(const Interval& x, double lower, double upper) {
  if (x.lower() >= lower && x.upper() <= upper) return Verdict::kValid;
  if (x.lower() > upper || x.upper() < lower) return Verdict::kInvalid;
  return Verdict::kUndecided;
}

/// (35)-(37) for both actuators: valid if every enclosure lies in
/// [-limit, limit], invalid if one lies wholly outside, else undecided.
inline Verdict TorqueVerdict(const Vec2<Interval>& tau, const Vec2<double>& limit) {
  Verdict verdict = Verdict::kValid;
  for (int j = 0; j < 2; ++j) {
    const Verdict joint = RangeVerdict(tau[j], -limit[j], limit[j]);
    if (joint == Verdict::kInvalid) return Verdict::kInvalid;
    if (joint == Verdict::kUndecided) verdict = Verdict::kUndecided;
  }
  return verdict;
}

/// Encloses {b^k : b in [lower_base, upper_base], k in exponent} for
/// 0 <= lower_base <= upper_base <= 1 and exponent >= 0 (a lower bound a
/// few subnormals below 0 is read as 0). b^k rises with b and falls with k
/// on [0, 1], so the bounds are lower_base^upper(k) and upper_base^lower(k).
/// std::pow is evaluated in round to nearest (glibc: error below 1 ulp) and
/// stepped 2 ulps outward, the rule interval.h uses for sin and cos; the
/// MPFR test (pow_enclosure in stop_check_test.cc) checks it. Clamped to
/// [0, 1].
inline Interval PowerOnUnit(double lower_base, double upper_base, const Interval& exponent) {
  using multibody::NextDown;
  using multibody::NextUp;
  double lower = 0.0;
  if (lower_base > 0.0) {
    if (lower_base >= 1.0) {
      lower = 1.0;
    } else {
      lower = std::max(0.0, NextDown(NextDown(std::pow(lower_base, exponent.upper()))));
    }
  }
  double upper = 1.0;
  if (upper_base < 1.0 && exponent.lower() > 0.0) {
    upper = std::min(1.0, NextUp(NextUp(std::pow(upper_base, exponent.lower()))));
  }
  return Interval(lower, upper);
}

/// c x for a double c > 0 with Boost's bounds under Interval's rounding
/// policy (interval.h: each bound the round-to-nearest product stepped one
/// double outward, an exact zero product not stepped), bit for bit,
/// without its sign analysis. An empty x stays empty.
/// interval_tools_test.cc checks it against Boost's operator*.
inline Interval ScalePositive(double c, const Interval& x) {
  if (!(x.lower() <= x.upper())) return Interval::empty();
  using R = multibody::OutwardRounding;
  return Interval(R::mul_down(c, x.lower()), R::mul_up(c, x.upper()), true);
}

/// x c for an interval c wholly above 0 (c.lower() > 0) with Boost's
/// bounds, bit for bit: the lower bound is x's lower bound times c's lower
/// bound where x's is at least 0, else times c's upper bound, and the upper
/// bound likewise. Two products instead of operator*'s four. An empty
/// operand gives empty. interval_tools_test.cc checks it against Boost's
/// operator*.
inline Interval MultiplyPositive(const Interval& x, const Interval& c) {
  const double xl = x.lower(), xu = x.upper(), cl = c.lower(), cu = c.upper();
  if (!(xl <= xu) || !(cl <= cu)) return Interval::empty();
  using R = multibody::OutwardRounding;
  const double lower_factor = xl >= 0.0 ? cl : cu, upper_factor = xu >= 0.0 ? cu : cl;
  return Interval(R::mul_down(xl, lower_factor), R::mul_up(xu, upper_factor), true);
}

/// An enclosure of the real quotient x / y of two doubles, y != 0: the
/// correctly rounded quotient stepped one double outward each way (one
/// division where DividePositive(Point(x), Point(y)) makes two).
inline Interval EncloseQuotient(double x, double y) {
  const double r = x / y;
  return Interval(multibody::NextDown(r), multibody::NextUp(r));
}

/// x / y for a divisor wholly above 0 (y.lower() > 0) with Boost's bounds,
/// bit for bit (its division of an interval by a positive one, which is
/// also its division by a positive double), without the case analysis on
/// the divisor's sign and zero. The guard divides by the period, by a
/// stop's distance and by a piece of the stop's path, each positive. An
/// empty operand gives empty. interval_tools_test.cc checks it against
/// Boost's operator/.
inline Interval DividePositive(const Interval& x, const Interval& y) {
  const double xl = x.lower(), xu = x.upper(), yl = y.lower(), yu = y.upper();
  if (!(xl <= xu) || !(yl <= yu)) return Interval::empty();
  using R = multibody::OutwardRounding;
  if (xu < 0.0) return Interval(R::div_down(xl, yl), R::div_up(xu, yu), true);
  if (xl < 0.0) return Interval(R::div_down(xl, yl), R::div_up(xu, yl), true);
  return Interval(R::div_down(xl, yu), R::div_up(xu, yl), true);
}

/// x / y for a double y > 0 (Boost's x / y, bit for bit).
inline Interval DividePositive(const Interval& x, double y) {
  return DividePositive(x, Interval(y, y, true));
}

namespace internal {

/// The sines and cosines of q1, q2 and q1 + q2 over the boxes, cos(q1 + q2)
/// from the endpoint values of q1 and q2 (interval.h: two library calls
/// fewer than cos(q[0] + q[1])). Without gravity only q2's are computed;
/// the others stay [0, 0] and nothing reads them.
inline multibody::TwoAngleSinCos EncloseAngles(const Vec2<Interval>& q, bool has_gravity) {
  multibody::TwoAngleSinCos angles;
  if (has_gravity) return multibody::SinCosOfTwoAngles(q[0], q[1]);
  multibody::SinCos(q[1], &angles.sin_y, &angles.cos_y);
  return angles;
}

/// sin q2, cos q2, cos q1 and cos(q1 + q2) over the boxes: what the torque
/// (1) needs of the positions, computed once for every set of constants.
inline multibody::ArmTrigonometry<Interval> EncloseTrigonometry(const Vec2<Interval>& q,
                                                                bool has_gravity) {
  const multibody::TwoAngleSinCos angles = EncloseAngles(q, has_gravity);
  multibody::ArmTrigonometry<Interval> trig;
  trig.sin_q2 = angles.sin_y;
  trig.cos_q2 = angles.cos_y;
  trig.cos_q1 = angles.cos_x;
  trig.cos_q12 = angles.cos_sum;
  return trig;
}

/// What the torque (1) needs of the velocities and accelerations, also
/// computed once for every set of constants: the accelerations and the
/// velocity products of C q' = [-h (2 q0' q1' + q1'^2), h q0'^2].
struct TorqueMotion {
  Vec2<Interval> a;
  Interval coriolis0;  ///< 2 q0' q1' + q1'^2
  Interval coriolis1;  ///< q0'^2
};

inline TorqueMotion EncloseMotion(const Vec2<Interval>& v, const Vec2<Interval>& a) {
  return {a, ScalePositive(2.0, v[0]) * v[1] + Square(v[1]), Square(v[0])};
}

/// The torque (1) of one set of constants, in the arrangement
/// EncloseTorque() describes.
inline Vec2<Interval> TorqueOfConstants(const multibody::ArmModel<Interval>& arm,
                                        const multibody::ArmTrigonometry<Interval>& trig,
                                        const TorqueMotion& motion, bool has_gravity) {
  const Vec2<Interval>& a = motion.a;
  const Interval bc = arm.beta * trig.cos_q2;  // beta cos q2
  const Interval h = arm.beta * trig.sin_q2;   // beta sin q2
  const Interval m11 = arm.alpha + ScalePositive(2.0, bc);
  const Interval m12 = arm.delta + bc;
  Vec2<Interval> tau{m11 * a[0] + m12 * a[1] - h * motion.coriolis0,
                     m12 * a[0] + arm.delta * a[1] + h * motion.coriolis1};
  if (has_gravity) {
    const Interval gravity12 = arm.gravity2 * trig.cos_q12;
    tau[0] += arm.gravity1 * trig.cos_q1 + gravity12;
    tau[1] += gravity12;
  }
  return tau;
}

/// The intersection of two enclosures of the same torques (NaN, an empty
/// enclosure, stays NaN: never verified).
inline Vec2<Interval> Intersect(const Vec2<Interval>& x, const Vec2<Interval>& y) {
  Vec2<Interval> both;
  for (int j = 0; j < 2; ++j) {
    both[j] = Interval(std::max(x[j].lower(), y[j].lower()), std::min(x[j].upper(), y[j].upper()));
  }
  return both;
}

}  // namespace internal

/// The torque (1) over boxes of positions, velocities and accelerations,
/// for every payload of the model; counts the enclosure. The same closed
/// form and the same arrangement as multibody::InverseDynamics (docs/method.md
/// section 1): the entries of M(q) first (narrow: they depend on cos q2
/// only), then M a with each acceleration once per row. Only faster: sin q2
/// and cos q2 from one SinCos, and gravity skipped for an arm in a
/// horizontal plane (its constants are exactly 0 there). The
/// arrangement matters: expanding M a as alpha a0 + delta a1 + beta cos q2 (2 a0 + a1)
/// uses a0 twice and is wider (with it the paper's box check stops
/// accepting the reference at 1.132 s instead of 1.160 s, see
/// stop_check_test.cc).
///
/// A payload interval P of nonzero width is also split
/// (GuardModel::payload_split, multibody::PayloadSplitModel):
/// tau = tau_base + P tau_per_kg uses P once per torque instead of once per
/// constant. At a point state that is exact up to rounding, where the folded
/// constants of GuardModel::arm can be far too wide: for the paper's arm with
/// P = [0.8, 1.3] kg, at the start of one stop, [-2.363, -1.731] N m
/// against the exact [-2.219, -1.875], with the limit 2.25 inside, so that
/// no number of pieces could verify the stop. The split form alone is used:
/// intersecting it with the folded form (each encloses the torque) left every
/// plan of the sets of guard_sets_benchmark.cc unchanged and cost a third
/// more. interval_tools_test.cc checks this function against
/// InverseDynamics, interval and double, and the split's exactness at point
/// states.
inline Vec2<Interval> EncloseTorque(const GuardModel& model, const Vec2<Interval>& q,
                                    const Vec2<Interval>& v, const Vec2<Interval>& a,
                                    CheckCounters* counters) {
  ++counters->torque_enclosures;
  const multibody::ArmTrigonometry<Interval> trig =
      internal::EncloseTrigonometry(q, model.has_gravity);
  const internal::TorqueMotion motion = internal::EncloseMotion(v, a);
  if (!model.payload_split) {
    return internal::TorqueOfConstants(model.arm, trig, motion, model.has_gravity);
  }
  const multibody::PayloadSplitModel<Interval>& split = *model.payload_split;
  const Vec2<Interval> base =
      internal::TorqueOfConstants(split.base, trig, motion, model.has_gravity);
  const Vec2<Interval> per_kg =
      internal::TorqueOfConstants(split.per_kg, trig, motion, model.has_gravity);
  return {base[0] + split.payload * per_kg[0], base[1] + split.payload * per_kg[1]};
}

/// The derivative of the torque (1) along a path, over one piece of it:
/// q, v, a enclose the path's positions, velocities and accelerations over
/// the piece and dq, dv, da their derivatives with respect to the path's
/// parameter over the same piece. By the chain rule,
///   dtau = (dM/dq2 dq2) a + M da + d(C q')/dq dq + d(C q')/dq' dv + dG/dq dq,
/// with dM11/dq2 = -2 h, dM12/dq2 = -h, dh/dq2 = beta cos q2 = bc. It
/// encloses the derivative of every member of the family at every point of
/// the piece, which is what the mean-value form needs (docs/method.md
/// section 3, "Centred forms"): tau(p) in tau(m) + dtau ([p] - m) for
/// every p of the piece and its midpoint m. On the folded constants even
/// where the payload is split: any enclosure of the derivative will do, and
/// the mean-value form multiplies it by the piece's half-width. Counts one
/// enclosure.
/// interval_tools_test.cc checks it against finite differences of the
/// double model.
inline Vec2<Interval> EncloseTorqueSlope(const GuardModel& model, const Vec2<Interval>& q,
                                         const Vec2<Interval>& dq, const Vec2<Interval>& v,
                                         const Vec2<Interval>& dv, const Vec2<Interval>& a,
                                         const Vec2<Interval>& da, CheckCounters* counters) {
  ++counters->torque_enclosures;
  const multibody::ArmModel<Interval>& arm = model.arm;
  const multibody::TwoAngleSinCos angles = internal::EncloseAngles(q, model.has_gravity);
  const Interval& sin_q2 = angles.sin_y;
  const Interval& cos_q2 = angles.cos_y;
  const Interval bc = arm.beta * cos_q2;
  const Interval h = arm.beta * sin_q2;
  const Interval m11 = arm.alpha + ScalePositive(2.0, bc);
  const Interval m12 = arm.delta + bc;
  const Interval h_dq2 = h * dq[1];    // -dM12 = -dM11 / 2
  const Interval bc_dq2 = bc * dq[1];  // dh
  const Interval coriolis0 = ScalePositive(2.0, v[0]) * v[1] + Square(v[1]);
  const Interval coriolis1 = Square(v[0]);
  // d(2 q0' q1' + q1'^2) = 2 (dq0' q1' + (q0' + q1') dq1'), d(q0'^2) = 2 q0' dq0'.
  const Interval dcoriolis0 = ScalePositive(2.0, dv[0] * v[1] + (v[0] + v[1]) * dv[1]);
  const Interval dcoriolis1 = ScalePositive(2.0, v[0] * dv[0]);
  Vec2<Interval> slope{
      -ScalePositive(2.0, h_dq2 * a[0]) + m11 * da[0] - h_dq2 * a[1] + m12 * da[1] -
          bc_dq2 * coriolis0 - h * dcoriolis0,
      -h_dq2 * a[0] + m12 * da[0] + arm.delta * da[1] + bc_dq2 * coriolis1 + h * dcoriolis1};
  if (model.has_gravity) {
    const Interval& sin_q1 = angles.sin_x;
    const Interval& sin_q12 = angles.sin_sum;
    const Interval dq12 = dq[0] + dq[1];
    slope[0] -= arm.gravity1 * sin_q1 * dq[0] + arm.gravity2 * sin_q12 * dq12;
    slope[1] -= arm.gravity2 * sin_q12 * dq12;
  }
  return slope;
}

/// The mean-value form of a torque over a piece [lower, upper] of a path's
/// parameter, intersected with its natural enclosure: `natural` encloses
/// the torque over the piece, `at_middle` at its midpoint `middle`, `slope`
/// its derivative over the piece (EncloseTorqueSlope()). Each of the two
/// encloses the torque, so their intersection does; the mean-value form's
/// overestimation shrinks with the square of the piece's width, the
/// natural form's only with the width.
inline Vec2<Interval> CentredTorque(const Vec2<Interval>& natural, const Vec2<Interval>& at_middle,
                                    const Vec2<Interval>& slope, double lower, double middle,
                                    double upper) {
  const Interval offset = Interval(lower, upper) - middle;
  return internal::Intersect(natural,
                             {at_middle[0] + slope[0] * offset, at_middle[1] + slope[1] * offset});
}

}  // namespace armguard::safety
