#pragma once
/// @file
/// Algorithm F (paper section 4.3) on candidate next velocities, with the
/// two rigour fixes of docs/method.md section 4:
///  1. the one-period velocity range (39) is M^-1 ([-tau_max, tau_max] - f) T
///     evaluated with intervals (the hull of a parallelogram), not the
///     componentwise (19)-(20);
///  2. the transition itself, the constant-acceleration step (16)-(17) from
///     the committed state, is checked over the whole period: its torque,
///     and its positions and speeds, not only its end.
/// A candidate is valid when its transition is and its end state passes the
/// stop check (41).

#include "armguard/multibody/arm_model.h"
#include "armguard/systems/safety/guard_model.h"
#include "armguard/systems/safety/interval_tools.h"
#include "armguard/systems/safety/verdict.h"

namespace armguard::safety {

/// A box of candidate velocities, as double bounds (lower <= upper).
struct VelocityBox {
  Vec2<double> lower{};  ///< lower bound of each joint's velocity, rad/s
  Vec2<double> upper{};  ///< upper bound of each joint's velocity, rad/s
  /// True when some joint has lower > upper (or a NaN bound): no velocity.
  bool IsEmpty() const { return !(lower[0] <= upper[0] && lower[1] <= upper[1]); }
  /// The box as one interval per joint.
  Vec2<Interval> ToIntervals() const {
    return {Interval(lower[0], upper[0]), Interval(lower[1], upper[1])};
  }
};

/// What every check of one sample shares: the committed state and the
/// dynamics enclosed there once.
struct TransitionStart {
  Vec2<double> q{};                ///< committed position
  Vec2<double> v{};                ///< committed velocity
  double period = 0.0;             ///< T
  multibody::Mat2<Interval> mass;  ///< M(q)
  Vec2<Interval> bias;             ///< f = C(q, q') q' + G(q)
};

/// Encloses M and f at the committed state (one torque-sized evaluation).
TransitionStart MakeTransitionStart(const GuardModel& model, const Vec2<double>& q,
                                    const Vec2<double>& v, CheckCounters* counters);

/// q(t+T) = q + (q' + v) T / 2 (16), in doubles: the committed end position
/// of a constant-acceleration step. Every caller uses this one formula.
inline Vec2<double> EndPosition(const TransitionStart& start, const Vec2<double>& v) {
  return {start.q[0] + 0.5 * start.period * (start.v[0] + v[0]),
          start.q[1] + 0.5 * start.period * (start.v[1] + v[1])};
}

/// The initial box of the search: the one-period velocity range (39), fix 1,
/// intersected with the speed limits and with the end positions (40)
/// inside the margin-limits (+ slack). Contains every valid next velocity
/// (the transition check includes its start, where the torque is exactly
/// M(q) (v - q') / T + f). May be empty.
VelocityBox OnePeriodVelocityBox(const GuardModel& model, const TransitionStart& start);

/// F(Q) on a box of next velocities: valid when every v in it gives a valid
/// transition and a valid end state, invalid when none does, else
/// undecided. Cheap tests first: speeds and end positions, the start torque
/// (exact for the box up to the model's payload spread; it rejects the
/// corners of the parallelogram), then the end states' stop check, then the
/// whole step. Each of the last two checks gets max_pieces enclosures.
Verdict CheckVelocityBox(const GuardModel& model, const TransitionStart& start,
                         const Vec2<Interval>& velocity, int max_pieces, CheckCounters* counters);

/// F on one next velocity, in the exact form the guard commits: the cubic
/// Hermite segment from the committed state to (EndPosition(v), v) (the
/// constant-acceleration step, with its end rounded to doubles) over the
/// whole period, and the stop check of that end state.
Verdict CheckVelocityPoint(const GuardModel& model, const TransitionStart& start,
                           const Vec2<double>& velocity, int stop_pieces, CheckCounters* counters);

/// The check of any committed segment given by its ends: the Hermite join
/// (q0, v0) -> (q1, v1) over T is valid over the whole period and (q1, v1)
/// passes the stop check. Used for TRACK joins.
Verdict CheckJoin(const GuardModel& model, const Vec2<double>& q0, const Vec2<double>& v0,
                  const Vec2<double>& q1, const Vec2<double>& v1, int stop_pieces,
                  CheckCounters* counters);

}  // namespace armguard::safety
