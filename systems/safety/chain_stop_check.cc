#include "armguard/systems/safety/chain_stop_check.h"

#include "armguard/multibody/dual.h"
#include "armguard/systems/safety/depth_first_bisection.h"
#include "armguard/systems/safety/joint_stop.h"
#include "armguard/systems/safety/stop_check.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace armguard::safety {
namespace {

// Deepest bisection of the path; deeper pieces are narrower than 2^-60.
constexpr int kMaxDepth = 60;

// One joint's stop, enclosed: the two-joint check's JointStopEnclosure.
using JointStops = std::array<JointStopEnclosure, multibody::kMaxChainJoints>;

// The torque along the stops for rho in the given boxes (31).
JointVector<Interval> StopTorque(const ChainGuardModel& model, const JointStops& joints,
                                 const JointVector<Interval>& rho, CheckCounters* counters) {
  JointVector<Interval> q, v, a;
  for (int i = 0; i < model.joints; ++i) {
    const JointStopEnclosure& joint = joints[i];
    if (joint.direction == 0) {
      q[i] = joint.position;
      v[i] = a[i] = Interval(0.0);
      continue;
    }
    const double d = joint.direction;
    q[i] = joint.target - d * (joint.distance * rho[i]);
    v[i] = d * (joint.speed * rho[i]);
    a[i] = -d * (joint.deceleration * rho[i]);
  }
  ++counters->torque_enclosures;
  return multibody::InverseDynamics(model.arm, q, v, a);
}

Verdict StopPieceVerdict(const ChainGuardModel& model, const JointStops& joints,
                         const JointVector<Interval>& rho, CheckCounters* counters) {
  if (counters->OutOfWork()) return Verdict::kUndecided;
  return ChainTorqueVerdict(model.joints, StopTorque(model, joints, rho, counters),
                            model.torque_limit);
}

// The mean-value form on a piece [lower, upper] (lower > 0) of the path
// whose natural enclosure `natural` was undecided (docs/method.md section
// 8): tau([r]) lies in tau(m) + tau'([r]) ([r] - m), m the midpoint, with
// tau' the torque's derivative in r enclosed over the piece by evaluating
// the dynamics on Dual<Interval> (rho_i = r^x_i has the derivative x_i
// rho_i / r). Its overestimation shrinks with the square of the piece's
// width where the natural form's shrinks with the width. Intersected with
// `natural`. Counts three enclosures (the slope's two passes, the midpoint).
Verdict CentredStopPiece(const ChainGuardModel& model, const JointStops& joints,
                         const JointVector<Interval>& exponent, double lower, double upper,
                         const JointVector<Interval>& rho, const JointVector<Interval>& natural,
                         CheckCounters* counters) {
  using multibody::Dual;
  // The form costs three enclosures: all of them must fit the bound.
  if (counters->torque_enclosures + 3 > counters->enclosure_limit) {
    counters->cut = true;
    return Verdict::kUndecided;
  }
  const int n = model.joints;
  const Interval r(lower, upper);
  JointVector<Dual<Interval>> q, v, a;
  for (int i = 0; i < n; ++i) {
    const JointStopEnclosure& joint = joints[i];
    if (joint.direction == 0) {
      q[i] = Dual<Interval>(joint.position, Interval(0.0));
      v[i] = a[i] = Dual<Interval>(0.0);
      continue;
    }
    const double d = joint.direction;
    const Interval drho = (exponent[i] * rho[i]) / r;
    q[i] = {joint.target - d * (joint.distance * rho[i]), -d * (joint.distance * drho)};
    v[i] = {d * (joint.speed * rho[i]), d * (joint.speed * drho)};
    a[i] = {-d * (joint.deceleration * rho[i]), -d * (joint.deceleration * drho)};
  }
  counters->torque_enclosures += 2;
  const JointVector<Dual<Interval>> base = multibody::InverseDynamics(model.arm.base, q, v, a);
  const JointVector<Dual<Interval>> per_kg = multibody::InverseDynamics(model.arm.per_kg, q, v, a);
  const double middle = 0.5 * (lower + upper);
  JointVector<Interval> rho_middle;
  for (int i = 0; i < n; ++i) {
    rho_middle[i] =
        joints[i].direction == 0 ? Interval(1.0) : PowerOnUnit(middle, middle, exponent[i]);
  }
  const JointVector<Interval> at_middle = StopTorque(model, joints, rho_middle, counters);
  const Interval offset = r - Point(middle);
  JointVector<Interval> tau;
  for (int j = 0; j < n; ++j) {
    const Interval slope = base[j].slope + model.arm.payload * per_kg[j].slope;
    const Interval centred = at_middle[j] + slope * offset;
    tau[j] = IntersectEnclosures(natural[j], centred);
  }
  return ChainTorqueVerdict(n, tau, model.torque_limit);
}

JointVector<Interval> SameRho(int joints, const Interval& rho) {
  JointVector<Interval> out;
  for (int i = 0; i < joints; ++i) out[i] = rho;
  return out;
}

// The stop of a joint whose margin-limit is farther than w H ends at
// distance w H instead (docs/method.md section 8, "The stop horizon"): its
// gain is then 2 / H, not 2 w / e. Any critically damped stop that ends
// inside the margin-limits is a valid fallback, and this one decelerates at
// most w / H; but it lasts about H, not e / w, and sweeps w H, not the
// joint's whole range, which the enclosures resolve in a few pieces where
// they could not resolve a slow joint's long sweep along the fast joints'
// path parameter. A reach below the spacing of doubles at q ends at the
// next double (a joint crawling at 1e-16 rad/s would otherwise be sent to
// its far limit, the slowest stop of all).
void ShortenToHorizon(double q, double horizon, JointStop* stop) {
  if (stop->direction == 0 || !(stop->distance > stop->speed * horizon)) return;
  const double reach = stop->speed * horizon;
  const double target = stop->direction > 0
                            ? std::min(std::max(q + reach, multibody::NextUp(q)), stop->target)
                            : std::max(std::min(q - reach, multibody::NextDown(q)), stop->target);
  const double distance = stop->direction > 0 ? target - q : q - target;
  if (!(distance > 0.0)) return;
  stop->target = target;
  stop->distance = distance;
  stop->gain = 2.0 * stop->speed / distance;
}

}  // namespace

Verdict ChainTorqueVerdict(int joints, const JointVector<Interval>& tau,
                           const JointVector<double>& limit) {
  Verdict verdict = Verdict::kValid;
  for (int j = 0; j < joints; ++j) {
    const Verdict joint = RangeVerdict(tau[j], -limit[j], limit[j]);
    if (joint == Verdict::kInvalid) return Verdict::kInvalid;
    if (joint == Verdict::kUndecided) verdict = Verdict::kUndecided;
  }
  return verdict;
}

ChainStopPlan MakeChainStopPlan(const ChainGuardModel& model, const JointVector<double>& q,
                                const JointVector<double>& v, double horizon) {
  ChainStopPlan plan;
  plan.joints = model.joints;
  for (int i = 0; i < model.joints; ++i) {
    JointStop stop = PlanJointStop(q[i], v[i], model.stop_lower[i], model.stop_upper[i]);
    ShortenToHorizon(q[i], horizon, &stop);
    plan.position[i] = q[i];
    plan.direction[i] = stop.direction;
    plan.target[i] = stop.target;
    plan.distance[i] = stop.distance;
    plan.speed[i] = stop.speed;
    plan.gain[i] = stop.gain;
  }
  return plan;
}

void EvaluateChainStop(const ChainStopPlan& plan, double s, JointVector<double>* q,
                       JointVector<double>* v, JointVector<double>* a) {
  for (int i = 0; i < plan.joints; ++i) {
    const int d = plan.direction[i];
    if (d == 0 || !(plan.distance[i] > 0.0)) {
      (*q)[i] = d == 0 ? plan.position[i] : plan.target[i];
      (*v)[i] = (*a)[i] = 0.0;
      continue;
    }
    const double rho = std::exp(-0.5 * plan.gain[i] * std::max(0.0, s));
    const double e = plan.distance[i], w = plan.speed[i];
    // At its start the stop is exactly where it starts: qo - d e is q only
    // up to the rounding of e = fl(d (qo - q)), and the committed segment
    // before it ends at q (the stop check verifies q itself).
    (*q)[i] = s > 0.0 ? plan.target[i] - d * (e * rho) : plan.position[i];
    if ((*q)[i] == plan.target[i]) {
      // The distance left has rounded to 0: the joint is at rest on its
      // margin-limit (docs/method.md section 3), not moving into it, so
      // that the state stays one the stop check can verify.
      (*v)[i] = (*a)[i] = 0.0;
      continue;
    }
    (*v)[i] = d * (w * rho);
    (*a)[i] = -d * ((w * w / e) * rho);
  }
}

Verdict CheckChainStopPoint(const ChainGuardModel& model, const JointVector<double>& q,
                            const JointVector<double>& v, double horizon, int max_pieces,
                            CheckCounters* counters) {
  const int n = model.joints;
  for (int i = 0; i < n; ++i) {
    if (!(q[i] >= model.check_lower[i] && q[i] <= model.check_upper[i])) return Verdict::kInvalid;
    if (!(std::fabs(v[i]) <= model.velocity_limit[i])) return Verdict::kInvalid;
  }
  const ChainStopPlan plan = MakeChainStopPlan(model, q, v, horizon);
  JointStops joints;
  bool moving = false;
  for (int i = 0; i < n; ++i) {
    JointStopEnclosure& joint = joints[i];
    joint.direction = plan.direction[i];
    joint.target = plan.target[i];
    joint.position = Point(q[i]);
    if (joint.direction == 0) continue;
    moving = true;
    if (!(plan.distance[i] > 0.0)) return Verdict::kInvalid;  // on the limit, moving out
    const Interval exact_distance =
        joint.direction > 0 ? joint.target - Point(q[i]) : Point(q[i]) - joint.target;
    if (!(exact_distance.lower() > 0.0)) return Verdict::kInvalid;
    // The enclosures hold both the exact values and the plan's doubles.
    joint.distance = Hull(exact_distance, Point(plan.distance[i]));
    joint.speed = Point(plan.speed[i]);
    joint.gain = Hull(2.0 * joint.speed / joint.distance, Point(plan.gain[i]));
    joint.deceleration = Square(joint.speed) / joint.distance;
  }
  if (!moving) return StopPieceVerdict(model, joints, SameRho(n, Interval(1.0)), counters);
  const long before_path = counters->torque_enclosures;
  const Verdict whole = StopPieceVerdict(model, joints, SameRho(n, Interval(0.0, 1.0)), counters);
  if (whole != Verdict::kUndecided || max_pieces <= 1) return whole;
  const Verdict at_start = StopPieceVerdict(model, joints, SameRho(n, Interval(1.0)), counters);
  if (at_start == Verdict::kInvalid) return Verdict::kInvalid;
  if (max_pieces <= 2) return Verdict::kUndecided;
  // r = u^c with c the smallest gain, so that the slowest joint's rho is r
  // itself and rho_i = r^(kv_i / c), every exponent >= 1: a joint with
  // exponent x does its stop within r in [1 - a few / x, 1], log2(x)
  // halvings deeper. With exponents below 1 (c the largest gain, as for
  // two joints: stop_check.h) a joint does its stop within r in
  // [0, 2^(-1 / x)], 1 / x halvings per halving of its rho: a joint
  // stopping to a limit 0.5 mrad away at 0.1 rad/s (kv = 400) left the
  // PUMA's other joints (kv = 2 / H = 4) undecided at any depth. Crawling
  // joints, whose stop moves them by a few doubles, are left out of the
  // smallest: within the horizon every other joint's gain is at least 2 / H
  // (section 8, "The stop horizon"), and c is at least 2^-10 of the largest
  // gain, so that no exponent is above 1024. Those below take exponents
  // under 1 and sweep nothing that matters.
  constexpr double kMaxExponent = 1024.0;
  double fastest = 0.0, scale = INFINITY;
  for (int i = 0; i < n; ++i) {
    if (joints[i].direction == 0) continue;
    fastest = std::max(fastest, joints[i].gain.upper());
    scale = std::min(scale, joints[i].gain.lower());
  }
  scale = std::max({scale, 2.0 / horizon, fastest / kMaxExponent});
  JointVector<Interval> exponent;
  for (int i = 0; i < n; ++i) {
    exponent[i] = joints[i].direction != 0 && std::isfinite(scale) && scale > 0.0
                      ? joints[i].gain / Point(scale)
                      : joints[i].gain;
  }
  // The mean-value form only for the stop to the margin-limits: a stop
  // within the horizon sweeps at most w H, where the natural form is
  // already tight and the form's three enclosures seldom decide a piece
  // (docs/method.md section 8, "The mean-value form and the horizon").
  const bool mean_value_form = std::isinf(horizon);
  // The whole path and its start are spent: bisect from the two halves on,
  // the start of the stop first.
  const long spent = counters->torque_enclosures - before_path;
  return BisectDepthFirst<kMaxDepth>(
      0.0, 1.0, true, static_cast<int>(spent), max_pieces, counters,
      [&](double lower, double upper) {
        if (counters->OutOfWork()) return Verdict::kUndecided;
        JointVector<Interval> rho;
        bool rests = false;  // a joint the plan may report at rest on this piece
        for (int i = 0; i < n; ++i) {
          rho[i] =
              joints[i].direction == 0 ? Interval(1.0) : PowerOnUnit(lower, upper, exponent[i]);
          // Near rest the plan's position rounds to its target, and
          // EvaluateChainStop() reports the joint at rest there while the
          // others still move: rho 0 for this joint, as in the box check
          // (chain_stop_box.cc). 2 psi bounds the distance left below which
          // target - d (e rho) can round to the target.
          const double psi = RoundingOfPositions(std::fabs(joints[i].target));
          if (joints[i].direction != 0 &&
              !(rho[i].lower() * joints[i].distance.upper() > 2.0 * psi)) {
            rho[i] = Hull(Interval(0.0), rho[i]);
            rests = true;
          }
        }
        const JointVector<Interval> natural = StopTorque(model, joints, rho, counters);
        Verdict verdict = ChainTorqueVerdict(n, natural, model.torque_limit);
        // The mean-value form follows the smooth path, not a joint at rest
        // off it.
        if (verdict == Verdict::kUndecided && lower > 0.0 && mean_value_form && !rests) {
          verdict = CentredStopPiece(model, joints, exponent, lower, upper, rho, natural, counters);
        }
        return verdict;
      });
}

}  // namespace armguard::safety
