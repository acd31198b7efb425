#include "armguard/systems/safety/chain_stop_box.h"

#include <algorithm>
#include <cmath>

#include "armguard/systems/safety/chain_stop_check.h"
#include "armguard/systems/safety/depth_first_bisection.h"

namespace armguard::safety {
namespace {

// Deepest bisection of the path (as the point check's).
constexpr int kMaxDepth = 60;

// Clearance every horizon target of the box keeps from the margin-limit,
// rad: far above the rounding of q0 + v0 H, so that for every point of the
// box the plan's own comparison (the margin-limit farther than w H) holds.
constexpr double kTargetClearance = 1e-9;

// Relative rounding of the plan's w H and of its distance fl(target - q0):
// one rounding each (2u), with room.
constexpr double kRelativeRounding = 1e-15;

// Below the crawl speed (relative to the rounding psi of the positions) the
// plan's gain can be off 2 / H by more than kGainSlack: the target has
// rounded to a neighbour of q0. Above it, |w H| >= kCrawlRatio psi bounds
// the gain's relative error by about 1 / kCrawlRatio plus a few roundings.
constexpr double kCrawlRatio = 2e9;
constexpr double kGainSlack = 1e-9;

// A crawling joint's w / e' and gain / 2 stay below this times 1 / H: the
// target is then the next double or two away, and its rounding at most
// doubles the reach (docs/method.md section 8, "Verified boxes ahead").
constexpr double kCrawlGainBound = 2.5;

// One way a joint's stops from the box go, its parameters enclosed over
// the box.
struct StopForm {
  /// Within the horizon: q = q0 + reach (1 - rho), reach = d e' = v0 H up
  /// to the plan's rounding. To the margin-limit `target`: q = target +
  /// reach rho, reach = -d e', e' the distance to it. Both +- psi.
  Interval reach;
  /// The plan's w / e' (and its gain / 2, up to one rounding): q'' = -q' w / e'.
  Interval gain;
  Interval exponent;  ///< the plan's gain over the path's rate c: rho = r^exponent
};

// One joint of the box. Its moving points stop within the horizon, or at
// the margin-limit, or some each way (where q0 + v0 H is about at the
// limit): each point's stop is of one of the forms present.
struct JointBox {
  Interval q0, v0;        ///< the box
  bool within = false;    ///< some stops end at q0 + v0 H with the gain 2 / H
  bool to_limit = false;  ///< some stops end at the margin-limit `target`
  bool crawls = false;    ///< within only, and some speeds crawl (or 0 is in the box)
  StopForm within_form, limit_form;
  double target = 0.0;  ///< the margin-limit the joint moves towards (to_limit)
  double psi = 0.0;     ///< bound on the rounding of the plan's positions, rad
  double crawl = 0.0;   ///< the crawl speed, rad/s
};

Interval Widen(const Interval& x, double relative) {
  return x * Interval(1.0 - relative, 1.0 + relative);
}

// One form's (q, q', q'') at the path parameters `r` of a piece (rho over
// the whole stop for a crawling joint).
void FormAt(const JointBox& joint, const StopForm& form, bool to_limit, const Interval& r,
            Interval* q, Interval* v, Interval* a) {
  Interval rho(0.0, 1.0);
  if (!joint.crawls) {
    rho = PowerOnUnit(r.lower(), r.upper(), form.exponent);
    // Near rest the plan's position rounds to its target and it reports the
    // joint at rest there (EvaluateChainStop()): rho 0 for this joint.
    if (rho.lower() * std::min(std::fabs(form.reach.lower()), std::fabs(form.reach.upper())) <=
        2.0 * joint.psi) {
      rho = Hull(Interval(0.0), rho);
    }
  }
  const Interval rounding(-joint.psi, joint.psi);
  *q = to_limit ? Point(joint.target) + form.reach * rho + rounding
                : joint.q0 + form.reach * (Interval(1.0) - rho) + rounding;
  *v = joint.v0 * rho;
  *a = -(*v * form.gain);
}

// The joint's stops at the path parameters `r` of one piece: the hull of
// its forms'.
void JointAt(const JointBox& joint, const Interval& r, double horizon, Interval* q, Interval* v,
             Interval* a) {
  if (joint.within) FormAt(joint, joint.within_form, false, r, q, v, a);
  if (joint.to_limit) {
    Interval q_limit, v_limit, a_limit;
    FormAt(joint, joint.limit_form, true, r, &q_limit, &v_limit, &a_limit);
    *q = joint.within ? Hull(*q, q_limit) : q_limit;
    *v = joint.within ? Hull(*v, v_limit) : v_limit;
    *a = joint.within ? Hull(*a, a_limit) : a_limit;
  }
  if (joint.crawls) {
    const double crawling = kCrawlGainBound * joint.crawl / horizon;
    *a = Hull(*a, Interval(-crawling, crawling));
  }
}

// The stops of one joint's box (chain_stop_box.h), or false when some
// point's stop is of no form enclosed here: one on its margin-limit moving
// into it, or one that crawls (or the box moves each way) where a stop
// might go to the limit.
bool EncloseJoint(const ChainGuardModel& model, int i, const Interval& q0, const Interval& v0,
                  double horizon, JointBox* joint) {
  joint->q0 = q0;
  joint->v0 = v0;
  const double speed = std::max(std::fabs(v0.lower()), std::fabs(v0.upper()));
  const double magnitude =
      std::max(std::fabs(q0.lower()), std::fabs(q0.upper())) + 2.0 * speed * horizon;
  joint->psi = RoundingOfPositions(magnitude);
  joint->crawl = kCrawlRatio * joint->psi / horizon;
  // Each moving point's horizon target q0 + v0 H against the margin-limit
  // it moves towards: inside it by kTargetClearance for every point (far
  // above the rounding of the plan's own comparison), so that every stop
  // is within the horizon; else some stops may go to the limit.
  const Interval upper_reach = Point(q0.upper()) + Point(v0.upper()) * Point(horizon);
  const Interval lower_reach = Point(q0.lower()) + Point(v0.lower()) * Point(horizon);
  joint->to_limit =
      (v0.upper() > 0.0 && !(upper_reach.upper() < model.stop_upper[i] - kTargetClearance)) ||
      (v0.lower() < 0.0 && !(lower_reach.lower() > model.stop_lower[i] + kTargetClearance));
  joint->crawls = !(v0.lower() > joint->crawl || v0.upper() < -joint->crawl);
  const int direction = v0.lower() > 0.0 ? 1 : v0.upper() < 0.0 ? -1 : 0;
  if (joint->to_limit && joint->crawls) return false;
  // And those whose target lies beyond the limit by the clearance for
  // every point stop at the limit.
  const Interval nearest_reach = direction > 0 ? lower_reach : upper_reach;
  joint->within = !joint->to_limit ||
                  !(direction > 0 ? nearest_reach.lower() > model.stop_upper[i] + kTargetClearance
                                  : nearest_reach.upper() < model.stop_lower[i] - kTargetClearance);
  if (joint->within) {
    joint->within_form.reach =
        Widen(v0 * Point(horizon), kRelativeRounding) + Interval(-joint->psi, joint->psi);
    joint->within_form.gain = Interval(1.0 - kGainSlack, 1.0 + kGainSlack) / Point(horizon);
  }
  if (joint->to_limit) {
    // The stop to the limit, e = d (limit - q0) > 0 for every point.
    joint->target = direction > 0 ? model.stop_upper[i] : model.stop_lower[i];
    const Interval distance = Widen(
        direction > 0 ? Point(joint->target) - q0 : q0 - Point(joint->target), kRelativeRounding);
    if (!(distance.lower() > 0.0)) return false;
    joint->limit_form.reach = -static_cast<double>(direction) * distance;
    joint->limit_form.gain = Widen((direction > 0 ? v0 : -v0) / distance, kRelativeRounding);
  }
  return true;
}

}  // namespace

bool StopBoxHolds(const ChainStopBox& box, int joints, double horizon, const JointVector<double>& q,
                  const JointVector<double>& v) {
  if (!box.verified || box.horizon != horizon) return false;
  for (int i = 0; i < joints; ++i) {
    if (!(q[i] >= box.q[i].lower() && q[i] <= box.q[i].upper() && v[i] >= box.v[i].lower() &&
          v[i] <= box.v[i].upper())) {
      return false;
    }
  }
  return true;
}

bool VerifyChainStopBox(const ChainGuardModel& model, int max_pieces, ChainStopBox* box,
                        CheckCounters* counters) {
  box->verified = false;
  const int n = model.joints;
  const double horizon = box->horizon;
  if (!(horizon > 0.0 && std::isfinite(horizon))) return false;
  std::array<JointBox, multibody::kMaxChainJoints> joints;
  for (int i = 0; i < n; ++i) {
    const Interval& q0 = box->q[i];
    const Interval& v0 = box->v[i];
    if (RangeVerdict(q0, model.check_lower[i], model.check_upper[i]) != Verdict::kValid ||
        RangeVerdict(v0, -model.velocity_limit[i], model.velocity_limit[i]) != Verdict::kValid ||
        !EncloseJoint(model, i, q0, v0, horizon, &joints[i])) {
      return false;
    }
  }
  // The path r = u^c, u = exp(-s / 2), c the largest gain of the box (as
  // the point check's): rho_i = r^(kv_i / c), the plan's gain fl(2 w / e')
  // being 2 w / e' up to one rounding.
  double rate = 0.0;
  for (int i = 0; i < n; ++i) {
    if (joints[i].crawls) continue;
    if (joints[i].within) rate = std::max(rate, 2.0 * joints[i].within_form.gain.upper());
    if (joints[i].to_limit) rate = std::max(rate, 2.0 * joints[i].limit_form.gain.upper());
  }
  if (!std::isfinite(rate)) return false;
  for (int i = 0; i < n && rate > 0.0; ++i) {
    JointBox& joint = joints[i];
    if (joint.within) {
      joint.within_form.exponent =
          Widen(2.0 * joint.within_form.gain, kRelativeRounding) / Point(rate);
    }
    if (joint.to_limit) {
      joint.limit_form.exponent =
          Widen(2.0 * joint.limit_form.gain, kRelativeRounding) / Point(rate);
    }
  }
  const auto piece = [&](double lower, double upper) {
    if (counters->OutOfWork()) return Verdict::kUndecided;
    JointVector<Interval> q, v, a;
    for (int i = 0; i < n; ++i)
      JointAt(joints[i], Interval(lower, upper), horizon, &q[i], &v[i], &a[i]);
    ++counters->torque_enclosures;
    return ChainTorqueVerdict(n, multibody::InverseDynamics(model.arm, q, v, a),
                              model.torque_limit);
  };
  // The whole path, then its start (where the deceleration peaks), then
  // the two halves on, as the point check (chain_stop_check.h).
  const long before = counters->torque_enclosures;
  Verdict verdict = piece(0.0, 1.0);
  if (verdict == Verdict::kUndecided && max_pieces > 1) {
    if (piece(1.0, 1.0) != Verdict::kInvalid && max_pieces > 2) {
      const int spent = static_cast<int>(counters->torque_enclosures - before);
      verdict = BisectDepthFirst<kMaxDepth>(0.0, 1.0, true, spent, max_pieces, counters, piece);
    }
  }
  box->verified = verdict == Verdict::kValid;
  return box->verified;
}

}  // namespace armguard::safety
