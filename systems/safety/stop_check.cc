#include "armguard/systems/safety/stop_check.h"

#include "armguard/systems/safety/candidate_screen.h"
#include "armguard/systems/safety/joint_stop.h"

#include <array>
#include <cmath>

namespace armguard::safety {
namespace {

// Deepest bisection of u; deeper pieces are narrower than 2^-60 and only
// rounding could still decide them.
constexpr int kMaxDepth = 60;

struct UPiece {
  double lower;
  double upper;
  int depth;
};

// The stop's states for rho in the given boxes: q_i = qo_i - d_i e_i rho_i,
// q_i' = d_i w_i rho_i, q_i'' = -d_i (w_i^2 / e_i) rho_i. With drho, the
// derivatives of rho with respect to the path's parameter, the same
// formulas give the states' derivatives (a joint at rest has none).
void StopStates(const Vec2<JointStopEnclosure>& joints, const Vec2<Interval>& rho,
                Vec2<Interval>* q, Vec2<Interval>* v, Vec2<Interval>* a, bool derivative) {
  for (int i = 0; i < 2; ++i) {
    const JointStopEnclosure& joint = joints[i];
    if (joint.direction == 0) {
      (*q)[i] = derivative ? Interval(0.0) : joint.position;
      (*v)[i] = Interval(0.0);
      (*a)[i] = Interval(0.0);
      continue;
    }
    const Interval travel = joint.distance * rho[i];  // e rho, from qo back to q
    const Interval speed = joint.speed * rho[i];
    const Interval deceleration = joint.deceleration * rho[i];
    const Interval origin = derivative ? Interval(0.0) : Interval(joint.target);
    if (joint.direction > 0) {
      (*q)[i] = origin - travel;
      (*v)[i] = speed;
      (*a)[i] = -deceleration;
    } else {
      (*q)[i] = origin + travel;
      (*v)[i] = -speed;
      (*a)[i] = deceleration;
    }
  }
}

// The torque along the stops for rho in the given boxes (31).
Vec2<Interval> StopTorque(const GuardModel& model, const Vec2<JointStopEnclosure>& joints,
                          const Vec2<Interval>& rho, CheckCounters* counters) {
  Vec2<Interval> q, v, a;
  StopStates(joints, rho, &q, &v, &a, false);
  return EncloseTorque(model, q, v, a, counters);
}

// The torque along the stops for rho in the given boxes (31), and its
// verdict.
Verdict EvaluateStopPiece(const GuardModel& model, const Vec2<JointStopEnclosure>& joints,
                          const Vec2<Interval>& rho, CheckCounters* counters) {
  if (counters->OutOfWork()) return Verdict::kUndecided;
  return TorqueVerdict(StopTorque(model, joints, rho, counters), model.torque_limit);
}

// A piece [lower, upper] of the path, lower > 0, whose natural enclosure
// `natural` was undecided: the torque's derivative in r over the piece
// (rho_i = r^x_i has the derivative x_i rho_i / r, finite for r >= lower >
// 0), then for each torque (docs/method.md section 3, "Centred forms"):
// where the derivative has one sign the torque is monotone on the piece and
// lies between its values at the ends (evaluated at points of the path, so
// tight); elsewhere the mean-value form about the midpoint. Each is
// intersected with the natural enclosure. Costs the slope and one to three
// point evaluations.
Verdict CentredStopPiece(const GuardModel& model, const Vec2<JointStopEnclosure>& joints,
                         const Vec2<Interval>& exponent, double lower, double upper,
                         const Vec2<Interval>& rho, const Vec2<Interval>& natural,
                         CheckCounters* counters) {
  if (counters->OutOfWork()) return Verdict::kUndecided;
  const Interval r(lower, upper);
  Vec2<Interval> drho;
  for (int i = 0; i < 2; ++i) {
    drho[i] = joints[i].direction != 0 ? DividePositive(exponent[i] * rho[i], r) : Interval(0.0);
  }
  Vec2<Interval> q, v, a, dq, dv, da;
  StopStates(joints, rho, &q, &v, &a, false);
  StopStates(joints, drho, &dq, &dv, &da, true);
  const Vec2<Interval> slope = EncloseTorqueSlope(model, q, dq, v, dv, a, da, counters);
  const auto rho_at = [&](double x) {
    Vec2<Interval> at;
    for (int i = 0; i < 2; ++i) {
      at[i] = joints[i].direction != 0 ? PowerOnUnit(x, x, exponent[i]) : Interval(1.0);
    }
    return at;
  };
  Vec2<bool> monotone;
  bool any_monotone = false, all_monotone = true;
  for (int j = 0; j < 2; ++j) {
    monotone[j] = slope[j].lower() > 0.0 || slope[j].upper() < 0.0;  // NaN: false
    any_monotone = any_monotone || monotone[j];
    all_monotone = all_monotone && monotone[j];
  }
  Vec2<Interval> tau = natural;
  if (any_monotone) {
    if (counters->OutOfWork()) return Verdict::kUndecided;
    const Vec2<Interval> at_lower = StopTorque(model, joints, rho_at(lower), counters);
    if (counters->OutOfWork()) return Verdict::kUndecided;
    const Vec2<Interval> at_upper = StopTorque(model, joints, rho_at(upper), counters);
    for (int j = 0; j < 2; ++j) {
      if (monotone[j]) tau[j] = Hull(at_lower[j], at_upper[j]);
    }
    tau = internal::Intersect(natural, tau);
  }
  if (!all_monotone) {
    if (counters->OutOfWork()) return Verdict::kUndecided;
    const double middle = 0.5 * (lower + upper);
    const Vec2<Interval> at_middle = StopTorque(model, joints, rho_at(middle), counters);
    const Vec2<Interval> centred = CentredTorque(natural, at_middle, slope, lower, middle, upper);
    for (int j = 0; j < 2; ++j) {
      if (!monotone[j]) tau[j] = centred[j];
    }
  }
  return TorqueVerdict(tau, model.torque_limit);
}

Verdict LimitsVerdict(const GuardModel& model, const StateBox& box) {
  Verdict verdict = Verdict::kValid;
  for (int i = 0; i < 2; ++i) {
    verdict = Both(verdict, RangeVerdict(box.q[i], model.check_lower[i], model.check_upper[i]));
    verdict =
        Both(verdict, RangeVerdict(box.v[i], -model.velocity_limit[i], model.velocity_limit[i]));
  }
  return verdict;
}

// A box whose velocities have one sign per joint (an end may be 0).
Verdict CheckSignedBox(const GuardModel& model, const StateBox& box, CheckMethod method,
                       int max_pieces, CheckCounters* counters) {
  Vec2<JointStopEnclosure> joints;
  for (int i = 0; i < 2; ++i) {
    JointStopEnclosure& joint = joints[i];
    const Interval& v = box.v[i];
    joint.position = box.q[i];
    if (v.lower() == 0.0 && v.upper() == 0.0) {
      joint.direction = 0;
      continue;
    }
    joint.direction = v.lower() >= 0.0 ? 1 : -1;
    joint.target = joint.direction > 0 ? model.stop_upper[i] : model.stop_lower[i];
    joint.speed = joint.direction > 0 ? v : -v;
    joint.distance = joint.direction > 0 ? joint.target - box.q[i] : box.q[i] - joint.target;
    if (joint.distance.upper() <= 0.0) {
      // At or beyond the margin-limit and moving out: only the states at
      // rest (w = 0) might be valid.
      return joint.speed.lower() > 0.0 ? Verdict::kInvalid : Verdict::kUndecided;
    }
    if (joint.distance.lower() <= 0.0) {
      // kv = 2w/e is unbounded on this box. Necessary condition: the
      // deceleration w^2/e must be reachable at the start with the available
      // torque; its smallest value over the box is w_lo^2 / e_hi.
      const Vec2<Interval> tau_box{Interval(-model.torque_limit[0], model.torque_limit[0]),
                                   Interval(-model.torque_limit[1], model.torque_limit[1])};
      if (counters->OutOfWork()) return Verdict::kUndecided;
      ++counters->torque_enclosures;
      const Vec2<Interval> reachable = multibody::ForwardDynamics(model.arm, box.q, box.v, tau_box);
      const Interval least =
          Square(Interval(joint.speed.lower())) / Interval(joint.distance.upper());
      // Moving up (d = +1) the stop needs q'' = -w^2/e >= lower(reachable).
      const double available = joint.direction > 0 ? -reachable[i].lower() : reachable[i].upper();
      if (least.lower() > available) return Verdict::kInvalid;
      return Verdict::kUndecided;
    }
    joint.gain = 2.0 * joint.speed / joint.distance;
    joint.deceleration = Square(joint.speed) / joint.distance;
  }
  return CheckStopTorque(model, joints, method, max_pieces, counters);
}

}  // namespace

StopPlan MakeStopPlan(const GuardModel& model, const Vec2<double>& q, const Vec2<double>& v) {
  StopPlan plan;
  for (int i = 0; i < 2; ++i) {
    const JointStop stop = PlanJointStop(q[i], v[i], model.stop_lower[i], model.stop_upper[i]);
    plan.position[i] = q[i];
    plan.direction[i] = stop.direction;
    plan.target[i] = stop.target;
    plan.distance[i] = stop.distance;
    plan.speed[i] = stop.speed;
    plan.gain[i] = stop.gain;
  }
  return plan;
}

void EvaluateStop(const StopPlan& plan, double s, Vec2<double>* q, Vec2<double>* v,
                  Vec2<double>* a) {
  for (int i = 0; i < 2; ++i) {
    const int d = plan.direction[i];
    if (d == 0 || !(plan.distance[i] > 0.0)) {
      (*q)[i] = d == 0 ? plan.position[i] : plan.target[i];
      (*v)[i] = 0.0;
      (*a)[i] = 0.0;
      continue;
    }
    const double rho = std::exp(-0.5 * plan.gain[i] * std::max(0.0, s));
    const double e = plan.distance[i];
    const double w = plan.speed[i];
    (*q)[i] = plan.target[i] - d * (e * rho);
    (*v)[i] = d * (w * rho);
    (*a)[i] = -d * ((w * w / e) * rho);
  }
}

Verdict CheckStopPoint(const GuardModel& model, const Vec2<double>& q, const Vec2<double>& v,
                       CheckMethod method, int max_pieces, CheckCounters* counters) {
  if (!WithinCheckLimits(model, q, v)) return Verdict::kInvalid;
  const StopPlan plan = MakeStopPlan(model, q, v);
  Vec2<JointStopEnclosure> joints;
  for (int i = 0; i < 2; ++i) {
    JointStopEnclosure& joint = joints[i];
    joint.direction = plan.direction[i];
    joint.target = plan.target[i];
    joint.position = Point(q[i]);
    if (joint.direction == 0) continue;
    if (!(plan.distance[i] > 0.0)) return Verdict::kInvalid;  // on the limit, moving out
    const Interval exact_distance =
        joint.direction > 0 ? joint.target - Point(q[i]) : Point(q[i]) - joint.target;
    if (!(exact_distance.lower() > 0.0)) return Verdict::kInvalid;
    // The enclosures contain both the exact values and the plan's doubles
    // (outward stepping already covers a faithful evaluation; the hulls make
    // it explicit).
    joint.distance = Hull(exact_distance, Point(plan.distance[i]));
    joint.speed = Point(plan.speed[i]);
    // The distance is positive (checked above): the quotients of
    // interval_tools.h, Boost's bounds bit for bit.
    joint.gain =
        Hull(DividePositive(ScalePositive(2.0, joint.speed), joint.distance), Point(plan.gain[i]));
    joint.deceleration = DividePositive(Square(joint.speed), joint.distance);
  }
  return CheckStopTorque(model, joints, method, max_pieces, counters, &plan);
}

Verdict CheckStopBox(const GuardModel& model, const StateBox& box, CheckMethod method,
                     int max_pieces, CheckCounters* counters) {
  const Verdict limits = LimitsVerdict(model, box);
  if (limits == Verdict::kInvalid) return Verdict::kInvalid;
  // Split each velocity that straddles 0 into its two signed sides.
  std::array<Interval, 2> sides0, sides1;
  int count0 = 1, count1 = 1;
  sides0[0] = box.v[0];
  sides1[0] = box.v[1];
  if (box.v[0].lower() < 0.0 && box.v[0].upper() > 0.0) {
    sides0 = {Interval(box.v[0].lower(), 0.0), Interval(0.0, box.v[0].upper())};
    count0 = 2;
  }
  if (box.v[1].lower() < 0.0 && box.v[1].upper() > 0.0) {
    sides1 = {Interval(box.v[1].lower(), 0.0), Interval(0.0, box.v[1].upper())};
    count1 = 2;
  }
  Verdict torque = Verdict::kValid;
  bool first = true;
  for (int a = 0; a < count0; ++a) {
    for (int b = 0; b < count1; ++b) {
      StateBox part{box.q, {sides0[a], sides1[b]}};
      const Verdict verdict = CheckSignedBox(model, part, method, max_pieces, counters);
      torque = first ? verdict : Union(torque, verdict);
      first = false;
      if (torque == Verdict::kUndecided) return Both(limits, torque);
    }
  }
  return Both(limits, torque);
}

Verdict CheckStopTorque(const GuardModel& model, const Vec2<JointStopEnclosure>& joints,
                        CheckMethod method, int max_pieces, CheckCounters* counters,
                        const StopPlan* screen) {
  if (joints[0].direction == 0 && joints[1].direction == 0) {
    // At rest: the stop is the state itself; rho plays no part.
    return EvaluateStopPiece(model, joints, {Interval(1.0), Interval(1.0)}, counters);
  }
  if (method == CheckMethod::kPaperBox) {
    // (32): rho in [0, 1] for each joint independently, one evaluation.
    return EvaluateStopPiece(model, joints, {Interval(0.0, 1.0), Interval(0.0, 1.0)}, counters);
  }
  // The whole path first: this is the paper's box, so whatever it accepts
  // the path method accepts too.
  const Verdict whole =
      EvaluateStopPiece(model, joints, {Interval(0.0, 1.0), Interval(0.0, 1.0)}, counters);
  if (whole != Verdict::kUndecided || max_pieces <= 1) return whole;
  // Then the start of the stop alone (u = 1, rho = 1): where the
  // deceleration peaks, so most invalid states are proven invalid here, by a
  // tight evaluation at a point of the path.
  const Verdict at_start =
      EvaluateStopPiece(model, joints, {Interval(1.0), Interval(1.0)}, counters);
  if (at_start == Verdict::kInvalid || max_pieces <= 2) {
    return at_start == Verdict::kInvalid ? Verdict::kInvalid : Verdict::kUndecided;
  }
  // A point state the two evaluations left open: the screen first
  // (candidate_screen.h). A stop that exceeds a limit somewhere cannot be
  // verified, and proving it invalid by bisection is what costs most.
  if (screen != nullptr && !StopPasses(model, *screen)) return Verdict::kUndecided;
  // Depth-first bisection of the path; the start of the stop is examined
  // first. The path is parametrised by r = u^c with c the largest gain
  // (upper bound), so that the fastest joint's rho = r^(kv / c) is about r:
  // with u itself, a joint with kv = 100 would cover most of its stop within
  // u in [0.98, 1] and need many more pieces. For every state of the box,
  // rho_i = exp(-kv_i s / 2) = r^(kv_i / c) with r = exp(-c s / 2) in (0, 1].
  double scale = 0.0;
  for (int i = 0; i < 2; ++i) {
    if (joints[i].direction != 0) scale = std::max(scale, joints[i].gain.upper());
  }
  Vec2<Interval> exponent;
  for (int i = 0; i < 2; ++i) {
    exponent[i] = joints[i].direction != 0 && std::isfinite(scale) && scale > 0.0
                      ? joints[i].gain / Point(scale)
                      : joints[i].gain;
  }
  std::array<UPiece, kMaxDepth + 2> stack;
  int size = 0;
  const double middle0 = 0.5;
  stack[size++] = {0.0, middle0, 1};
  stack[size++] = {middle0, 1.0, 1};
  int evaluations = 2;
  while (size > 0) {
    if (evaluations >= max_pieces) return Verdict::kUndecided;
    const UPiece piece = stack[--size];
    Vec2<Interval> rho;
    for (int i = 0; i < 2; ++i) {
      rho[i] = joints[i].direction == 0 ? Interval(1.0)
                                        : PowerOnUnit(piece.lower, piece.upper, exponent[i]);
    }
    if (counters->OutOfWork()) return Verdict::kUndecided;
    const long before = counters->torque_enclosures;
    const Vec2<Interval> natural = StopTorque(model, joints, rho, counters);
    Verdict verdict = TorqueVerdict(natural, model.torque_limit);
    // The centred forms for a point state's stop: over a box of states its
    // spread, not the path's curvature, dominates, and the box is split by
    // the search instead.
    if (verdict == Verdict::kUndecided && screen != nullptr && piece.lower > 0.0) {
      verdict = CentredStopPiece(model, joints, exponent, piece.lower, piece.upper, rho, natural,
                                 counters);
    }
    evaluations += static_cast<int>(counters->torque_enclosures - before);
    if (verdict == Verdict::kInvalid) return Verdict::kInvalid;
    if (verdict == Verdict::kValid) continue;
    if (counters->Spent()) return Verdict::kUndecided;
    const double middle = 0.5 * (piece.lower + piece.upper);
    if (piece.depth >= kMaxDepth || !(piece.lower < middle && middle < piece.upper)) {
      return Verdict::kUndecided;
    }
    stack[size++] = {piece.lower, middle, piece.depth + 1};
    stack[size++] = {middle, piece.upper, piece.depth + 1};
  }
  return Verdict::kValid;
}

}  // namespace armguard::safety
