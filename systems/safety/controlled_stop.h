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
/// |v0| / (e tau) (at s = tau), and it comes to rest at q0 + 2 v0 tau. It is
/// only a reference: the guard verifies every period of it as it verifies
/// any other (TRACK when the join is torque-feasible and its end can still
/// stop inside the limits, else LIMIT or BRAKE), so a stop that would run
/// into a limit or need too much torque is cut short safely.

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

/// Starts a controlled stop with time constant `time_constant` in a
/// guard's state (the two-joint GuardState or the N-joint
/// ChainGuardState): from the committed state, where the committed segment
/// ends. Nothing while one is under way. Throws std::invalid_argument for a
/// time constant that is not finite and > 0.
template <typename GuardStateType>
void StartControlledStop(double time_constant, GuardStateType* state) {
  ValidateControlledStopTimeConstant(time_constant);
  if (state->stopping) return;
  state->stopping = true;
  state->controlled_stop.start_time = state->segment.start_time + state->segment.period;
  state->controlled_stop.q = state->q;
  state->controlled_stop.v = state->v;
  state->controlled_stop.time_constant = time_constant;
}

}  // namespace armguard::safety
