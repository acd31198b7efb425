#include "armguard/systems/safety/chain_controller_brake_condition.h"

#include <algorithm>

namespace armguard::safety {
namespace {

using multibody::Hull;

}  // namespace

ChainMotionEnclosure StatesOf(const ChainSegment& segment) {
  const int n = segment.joints;
  ChainMotionEnclosure states;
  if (segment.kind == ChainSegmentKind::kStop) {
    JointVector<double> q0{}, v0{}, a0{}, q1{}, v1{}, a1{};
    EvaluateChainStop(segment.stop, segment.stop_elapsed, &q0, &v0, &a0);
    EvaluateChainStop(segment.stop, segment.stop_elapsed + segment.period, &q1, &v1, &a1);
    for (int i = 0; i < n; ++i) {
      // The committed end may be the rounded one: the hull takes it too.
      states.q[i] = Hull(Hull(q0[i], q1[i]), Interval(segment.q1[i]));
      states.v[i] = Hull(Hull(v0[i], v1[i]), Interval(segment.v1[i]));
      states.a[i] = Hull(Hull(a0[i], a1[i]), Interval(0.0));
    }
    return states;
  }
  // q(x) = sum of B_k(x) P_k with P = q0, q0 + T v0 / 3, q1 - T v1 / 3, q1;
  // q'(x) = sum of B_k(x) V_k, V = v0, 3 (q1 - q0) / T - v0 - v1, v1; q''
  // is linear in x, from 2 c2 / T^2 to (2 c2 + 6 c3) / T^2
  // (chain_segment.h).
  const Interval t(segment.period);
  for (int i = 0; i < n; ++i) {
    const Interval q0(segment.q0[i]), v0(segment.v0[i]), q1(segment.q1[i]), v1(segment.v1[i]);
    const Interval p1 = q0 + t * v0 / Interval(3.0), p2 = q1 - t * v1 / Interval(3.0);
    states.q[i] = Hull(Hull(q0, q1), Hull(p1, p2));
    const Interval middle = Interval(3.0) * (q1 - q0) / t - v0 - v1;
    states.v[i] = Hull(Hull(v0, v1), middle);
    const HermiteCoefficients<Interval> h = MakeHermite(q0, v0, q1, v1, segment.period);
    const Interval t2 = multibody::Square(t);
    states.a[i] =
        Hull(Interval(2.0) * h.c2 / t2, (Interval(2.0) * h.c2 + Interval(6.0) * h.c3) / t2);
  }
  return states;
}

bool ChainBrakeScreenPasses(const ChainGuardModel& model, const ChainMotionEnclosure& states) {
  const ChainControllerBrakeParameters& p = model.settings.controller_brake->brake;
  const int n = model.joints;
  const double d = p.reaction_delay;
  JointVector<double> q{}, v{}, a{};
  for (int i = 0; i < n; ++i) {
    const double q0 = multibody::Mid(states.q[i]), v0 = multibody::Mid(states.v[i]);
    const double a0 = multibody::Mid(states.a[i]);
    q[i] = q0 + v0 * d + 0.5 * a0 * d * d;
    v[i] = v0 + a0 * d;
    if (!(q[i] > p.target_lower[i] && q[i] < p.target_upper[i])) return false;
    const double ahead = v[i] >= 0.0 ? p.target_upper[i] - q[i] : q[i] - p.target_lower[i];
    const double distance = ahead - std::abs(v[i]) * p.loop_time;
    if (!(distance > kBrakeScreenShortDistance)) return false;
    const double deceleration = std::max(p.min_deceleration[i], v[i] * v[i] / (2.0 * distance));
    if (!(deceleration <= p.max_deceleration[i])) return false;
    a[i] = v[i] >= 0.0 ? -deceleration : deceleration;
  }
  const multibody::SplitTorque<double> tau =
      multibody::SplitInverseDynamics(model.canonical, q, v, a);
  const double payload = model.settings.controller_brake->command_payload;
  for (int i = 0; i < n; ++i) {
    if (!(std::abs(tau.base[i] + payload * tau.per_kg[i]) <= p.torque_limit[i])) return false;
  }
  return true;
}

bool KeepsChainControllerBrake(const ChainGuardModel& model, const ChainMotionEnclosure& states,
                               CheckCounters* counters) {
  if (!model.settings.controller_brake) return true;
  // The screen first: a segment whose middle state, held at its
  // acceleration through the delay and then braked, already fails in
  // doubles is not worth the interval check (its failures, tens of
  // enclosures each, were most of a LIMIT sample's time).
  if (!ChainBrakeScreenPasses(model, states)) return false;
  if (counters->OutOfWork()) return false;
  const ChainControllerBrakeCondition& condition = *model.settings.controller_brake;
  const int n = model.joints;
  const Interval dq(-condition.position_allowance, condition.position_allowance);
  const Interval dv(-condition.velocity_allowance, condition.velocity_allowance);
  HeldChainCommand held;
  held.payload = condition.command_payload;
  for (int i = 0; i < n; ++i) {
    held.q[i] = states.q[i] + dq;
    held.v[i] = states.v[i] + dv;
    // The controller's feedback at the allowances, on top of the plan's
    // acceleration.
    held.a[i] = states.a[i] + Interval(condition.kp[i]) * dq + Interval(condition.kv[i]) * dv;
  }
  const long left = std::max(0L, counters->enclosure_limit - counters->torque_enclosures);
  const long limit = std::min(kMaxBrakeConditionWork, left);
  if (limit == 0) {
    counters->cut = true;
    return false;
  }
  long evaluations = 0;
  const bool covered =
      CheckChainControllerBrake(model.canonical, model.brake_payload, condition.brake, held, limit,
                                &evaluations) == ControllerBrakeVerdict::kCovered;
  counters->torque_enclosures += evaluations;
  // Out of the sample's work (not of the check's own bound): a cut.
  if (!covered && counters->Spent()) counters->cut = true;
  return covered;
}

}  // namespace armguard::safety
