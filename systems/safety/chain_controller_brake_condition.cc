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
    states.a[i] = Hull(Interval(2.0) * h.c2 / t2, (Interval(2.0) * h.c2 + Interval(6.0) * h.c3) / t2);
  }
  return states;
}

bool KeepsChainControllerBrake(const ChainGuardModel& model, const ChainMotionEnclosure& states,
                               CheckCounters* counters) {
  if (!model.settings.controller_brake) return true;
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
  // The payload range in pieces: a piece whose delay cannot be enclosed
  // (the solve of M(q) a = tau - C v - G fails when the payload changes M
  // too much over it: planar3's inertia is mostly its payload's) is split
  // in two, down to 1 / kMaxBrakePayloadPieces of the whole.
  const long limit = std::min(kMaxBrakeConditionEvaluations,
                              std::max(0L, counters->enclosure_limit - counters->torque_enclosures));
  const double smallest = multibody::Width(model.brake_payload) / kMaxBrakePayloadPieces;
  // Depth first: at most one pending piece per halving.
  Interval pending[kMaxBrakePayloadHalvings + 1];
  int count = 0;
  pending[count++] = model.brake_payload;
  long evaluations = 0;
  bool covered = true;
  while (covered && count > 0) {
    const Interval payload = pending[--count];
    const ControllerBrakeVerdict verdict = CheckChainControllerBrake(
        model.canonical, payload, condition.brake, held, limit, &evaluations);
    if (verdict == ControllerBrakeVerdict::kCovered) continue;
    covered = verdict == ControllerBrakeVerdict::kDelayUnbounded && evaluations < limit &&
              multibody::Width(payload) > smallest;
    if (covered) {
      multibody::Bisect(payload, &pending[count], &pending[count + 1]);
      count += 2;
    }
  }
  counters->torque_enclosures += evaluations;
  // Out of the sample's work (not of the check's own bound): a cut.
  if (!covered && counters->Spent()) counters->cut = true;
  return covered;
}

}  // namespace armguard::safety
