#include "armguard/systems/safety/transition_check.h"

#include <algorithm>
#include <cmath>

#include "armguard/systems/safety/committed_segment.h"
#include "armguard/systems/safety/segment_enclosure.h"
#include "armguard/systems/safety/stop_check.h"

namespace armguard::safety {
namespace {

// tau(0) = M(q) (V - q') / T + f over the box V: a linear function of V in
// which each V_i appears once per row, so its natural evaluation is its
// exact range (up to the payload spread of M and f, and rounding).
Verdict StartTorqueVerdict(const GuardModel& model, const TransitionStart& start,
                           const Vec2<Interval>& velocity) {
  const Interval t = Point(start.period);
  const Interval a0 = DividePositive(velocity[0] - start.v[0], t);
  const Interval a1 = DividePositive(velocity[1] - start.v[1], t);
  const Vec2<Interval> tau{start.mass(0, 0) * a0 + start.mass(0, 1) * a1 + start.bias[0],
                           start.mass(1, 0) * a0 + start.mass(1, 1) * a1 + start.bias[1]};
  return TorqueVerdict(tau, model.torque_limit);
}

Vec2<Interval> EndPositionBox(const TransitionStart& start, const Vec2<Interval>& velocity) {
  const Interval half_t = Point(0.5 * start.period);  // exact: T / 2
  return {start.q[0] + half_t * (start.v[0] + velocity[0]),
          start.q[1] + half_t * (start.v[1] + velocity[1])};
}

Verdict EndLimitsVerdict(const GuardModel& model, const TransitionStart& start,
                         const Vec2<Interval>& velocity) {
  const Vec2<Interval> q1 = EndPositionBox(start, velocity);
  Verdict verdict = Verdict::kValid;
  for (int i = 0; i < 2; ++i) {
    verdict =
        Both(verdict, RangeVerdict(velocity[i], -model.velocity_limit[i], model.velocity_limit[i]));
    verdict = Both(verdict, RangeVerdict(q1[i], model.check_lower[i], model.check_upper[i]));
  }
  return verdict;
}

// The stop check of the end states of a box of velocities; each velocity
// interval straddling 0 is split there first, and the end positions of each
// side computed from that side (tighter than splitting the state box).
Verdict EndStopVerdict(const GuardModel& model, const TransitionStart& start,
                       const Vec2<Interval>& velocity, int stop_pieces, CheckCounters* counters) {
  Interval sides[2][2];
  int count[2];
  for (int i = 0; i < 2; ++i) {
    const Interval& v = velocity[i];
    if (v.lower() < 0.0 && v.upper() > 0.0) {
      sides[i][0] = Interval(v.lower(), 0.0);
      sides[i][1] = Interval(0.0, v.upper());
      count[i] = 2;
    } else {
      sides[i][0] = v;
      count[i] = 1;
    }
  }
  Verdict verdict = Verdict::kValid;
  bool first = true;
  for (int a = 0; a < count[0]; ++a) {
    for (int b = 0; b < count[1]; ++b) {
      const Vec2<Interval> part{sides[0][a], sides[1][b]};
      const StateBox box{EndPositionBox(start, part), part};
      const Verdict side =
          CheckStopBox(model, box, model.settings.check_method, stop_pieces, counters);
      verdict = first ? side : Union(verdict, side);
      first = false;
      if (verdict == Verdict::kUndecided) return verdict;
    }
  }
  return verdict;
}

}  // namespace

TransitionStart MakeTransitionStart(const GuardModel& model, const Vec2<double>& q,
                                    const Vec2<double>& v, CheckCounters* counters) {
  TransitionStart start;
  start.q = q;
  start.v = v;
  start.period = model.settings.period;
  const Vec2<Interval> qi{Point(q[0]), Point(q[1])};
  const Vec2<Interval> vi{Point(v[0]), Point(v[1])};
  ++counters->torque_enclosures;
  start.mass = multibody::MassMatrix(model.arm, qi);
  const Vec2<Interval> coriolis = multibody::CoriolisTimesVelocity(model.arm, qi, vi);
  if (model.has_gravity) {
    const Vec2<Interval> gravity = multibody::Gravity(model.arm, qi);
    start.bias = {coriolis[0] + gravity[0], coriolis[1] + gravity[1]};
  } else {
    start.bias = coriolis;
  }
  return start;
}

VelocityBox OnePeriodVelocityBox(const GuardModel& model, const TransitionStart& start) {
  // (39) with fix 1: v in q' + M^-1 ([-tau_max, tau_max] - f) T.
  const Vec2<Interval> q{Point(start.q[0]), Point(start.q[1])};
  const multibody::Mat2<Interval> inverse = multibody::InverseMassMatrix(model.arm, q);
  const Interval f0 = Interval(-model.torque_limit[0], model.torque_limit[0]) - start.bias[0];
  const Interval f1 = Interval(-model.torque_limit[1], model.torque_limit[1]) - start.bias[1];
  const Interval t = Point(start.period);
  const Vec2<Interval> reach{start.v[0] + (inverse(0, 0) * f0 + inverse(0, 1) * f1) * t,
                             start.v[1] + (inverse(1, 0) * f0 + inverse(1, 1) * f1) * t};
  VelocityBox box;
  for (int i = 0; i < 2; ++i) {
    // (40): q + (q' + v) T / 2 within the checked range <=> v within
    // 2 (range - q) / T - q'. Rounded outward (a search domain only needs to
    // contain the valid set; every candidate is verified).
    const double scale = 2.0 / start.period;
    const double v_low = multibody::NextDown(
        multibody::NextDown(scale * (model.check_lower[i] - start.q[i])) - start.v[i]);
    const double v_high = multibody::NextUp(
        multibody::NextUp(scale * (model.check_upper[i] - start.q[i])) - start.v[i]);
    box.lower[i] = std::max({reach[i].lower(), -model.velocity_limit[i], v_low});
    box.upper[i] = std::min({reach[i].upper(), model.velocity_limit[i], v_high});
    // A NaN bound (empty enclosure) leaves the box empty.
    if (!(box.lower[i] <= box.upper[i])) {
      box.lower[i] = 1.0;
      box.upper[i] = -1.0;
    }
  }
  return box;
}

Verdict CheckVelocityBox(const GuardModel& model, const TransitionStart& start,
                         const Vec2<Interval>& velocity, int max_pieces, CheckCounters* counters) {
  Verdict verdict = EndLimitsVerdict(model, start, velocity);
  if (verdict == Verdict::kInvalid) return verdict;
  verdict = Both(verdict, StartTorqueVerdict(model, start, velocity));
  if (verdict == Verdict::kInvalid) return verdict;
  verdict = Both(verdict, EndStopVerdict(model, start, velocity, max_pieces, counters));
  if (verdict == Verdict::kInvalid) return verdict;
  const SegmentEnclosure step =
      EncloseConstantAcceleration(start.q, start.v, velocity, start.period);
  return Both(verdict, CheckSegment(model, step, max_pieces, counters));
}

Verdict CheckVelocityPoint(const GuardModel& model, const TransitionStart& start,
                           const Vec2<double>& velocity, int stop_pieces, CheckCounters* counters) {
  for (int i = 0; i < 2; ++i) {
    if (!std::isfinite(velocity[i])) return Verdict::kInvalid;
  }
  const Vec2<Interval> v{Point(velocity[0]), Point(velocity[1])};
  if (EndLimitsVerdict(model, start, v) == Verdict::kInvalid) return Verdict::kInvalid;
  if (StartTorqueVerdict(model, start, v) == Verdict::kInvalid) return Verdict::kInvalid;
  // The torque at the end of the step, a tight point evaluation that
  // rejects most steps too violent to be valid before the full checks.
  const Vec2<double> q1 = EndPosition(start, velocity);
  const Interval t = Point(start.period);
  const Vec2<Interval> end_acceleration{DividePositive(v[0] - start.v[0], t),
                                        DividePositive(v[1] - start.v[1], t)};
  if (counters->OutOfWork()) return Verdict::kUndecided;
  if (TorqueVerdict(
          EncloseTorque(model, {Point(q1[0]), Point(q1[1])}, v, end_acceleration, counters),
          model.torque_limit) == Verdict::kInvalid) {
    return Verdict::kInvalid;
  }
  return CheckJoin(model, start.q, start.v, EndPosition(start, velocity), velocity, stop_pieces,
                   counters);
}

Verdict CheckJoin(const GuardModel& model, const Vec2<double>& q0, const Vec2<double>& v0,
                  const Vec2<double>& q1, const Vec2<double>& v1, int stop_pieces,
                  CheckCounters* counters) {
  const Verdict end =
      CheckStopPoint(model, q1, v1, model.settings.check_method, stop_pieces, counters);
  if (end != Verdict::kValid) return end;
  const SegmentEnclosure join = EncloseHermite(q0, v0, q1, v1, model.settings.period);
  const CommittedSegment screen = HermiteSegment(q0, v0, q1, v1, 0.0, model.settings.period);
  return CheckSegment(model, join, model.settings.max_step_pieces, counters, &screen);
}

}  // namespace armguard::safety
