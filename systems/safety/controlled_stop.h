#pragma once
/// @file
/// The controlled stop: the reference the guard follows once a stop is
/// requested (IntervalGuard::RequestStop), e.g. before a hardware run turns
/// its motors off. From the state (q0, v0) at time t0 each joint's speed
/// decays critically damped with time constant tau:
///
///   q(s)   = q0 + 2 v0 tau - (2 v0 tau + v0 s) e^(-s/tau),   s = t - t0 >= 0
///   q'(s)  = v0 (1 + s/tau) e^(-s/tau)
///   q''(s) = -v0 (s / tau^2) e^(-s/tau)
///
/// It starts with the state's velocity and zero acceleration, so a join from
/// a cruising reference needs no jump; its largest deceleration is
/// |v0| / (e tau) (at s = tau), and it comes to rest at q0 + 2 v0 tau (a
/// request shortens tau where that lies beyond a margin-limit:
/// ControlledStopTimeConstant()). It is only a reference: the guard verifies every period of it as
/// it verifies any other (TRACK when the join is torque-feasible and its end can still stop inside
/// the limits, else LIMIT or BRAKE), so a stop that would run into a limit or need too much torque
/// is cut short safely.

#include "armguard/systems/safety/guard_model.h"
#include "armguard/systems/safety/reference_sample.h"

namespace armguard::safety {

/// Where and when a controlled stop starts, and how fast it is.
struct ControlledStop {
  double start_time = 0.0;     ///< t0, s
  Vec2<double> q{};            ///< q0, rad
  Vec2<double> v{};            ///< v0, rad/s
  double time_constant = 0.1;  ///< tau, s (> 0)
};

/// The stop's reference at time `time` (before t0: its start state).
ReferenceSample EvaluateControlledStop(const ControlledStop& stop, double time);

/// One joint of a controlled stop: position, velocity and acceleration at
/// s = t - t0 (s < 0 reads as 0) from (q0, v0) with time constant `tau`.
/// The two-joint stop above and the N-joint guard's (chain_guard_step.h)
/// both evaluate it.
struct ControlledStopJoint {
  double q = 0.0, v = 0.0, a = 0.0;
};
ControlledStopJoint EvaluateControlledStopJoint(double q0, double v0, double tau, double s);

/// Throws std::invalid_argument unless `time_constant` is finite and > 0.
void ValidateControlledStopTimeConstant(double time_constant);

/// The share of a joint's room (its distance to the margin-limit it moves
/// towards) within which a controlled stop comes to rest.
inline constexpr double kControlledStopRoomShare = 0.9;

/// The time constant a controlled stop from the committed state (q, v) of
/// `joints` joints uses: `requested`, or less where that stop would come to
/// rest (at q + 2 v tau) beyond kControlledStopRoomShare of a moving joint's
/// room to its margin-limit (lower[i], upper[i]). A stop asked to end
/// beyond a margin-limit is a reference the guard must cut short (LIMIT),
/// and with the controller-brake condition LIMIT cannot hold a joint at
/// rest on its margin-limit: on the paper arm the plan swung by up to
/// 0.07 rad/s there until the stop timed out and the motors went off on a
/// moving arm (ControllerBrakeCondition.AControlledStopNearAMarginLimitComesToRestInsideIt
/// in tests/safety/controller_brake_condition_test.cc). With tau_i =
/// share x room / (2 |v_i|) the stop's largest deceleration, |v_i| / (e
/// tau_i), is 2 / (e share) = 0.82 of w^2 / e, the initial deceleration of
/// the guard's own stop from that state, which the state's verification
/// found feasible. A joint at rest, or with no room (not a valid committed
/// state), leaves `requested` as it is.
double ControlledStopTimeConstant(double requested, int joints, const double* q, const double* v,
                                  const double* lower, const double* upper);

/// Starts a controlled stop with time constant `time_constant` in a
/// guard's state (the two-joint GuardState or the N-joint
/// ChainGuardState): from the committed state, where the committed segment
/// ends, with the time constant shortened as ControlledStopTimeConstant()
/// says for the margin-limits `lower`, `upper` of its `joints` joints.
/// Nothing while one is under way. Throws std::invalid_argument for a time
/// constant that is not finite and > 0.
template <typename GuardStateType>
void StartControlledStop(double time_constant, int joints, const double* lower, const double* upper,
                         GuardStateType* state) {
  ValidateControlledStopTimeConstant(time_constant);
  if (state->stopping) return;
  state->stopping = true;
  state->controlled_stop.start_time = state->segment.start_time + state->segment.period;
  state->controlled_stop.q = state->q;
  state->controlled_stop.v = state->v;
  state->controlled_stop.time_constant = ControlledStopTimeConstant(
      time_constant, joints, state->q.data(), state->v.data(), lower, upper);
}

}  // namespace armguard::safety
