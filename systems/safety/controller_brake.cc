#include "armguard/systems/safety/controller_brake.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "armguard/systems/framework/configuration_error.h"
#include "armguard/systems/safety/brake_joint_range.h"

namespace armguard::safety {
namespace {

using multibody::Interval;
using multibody::Lower;
using multibody::Magnitude;
using multibody::Upper;
using multibody::Vec2;

// Above this many bisections of the positions an undecided torque check
// counts as exceeded.
constexpr int kMaxDepth = 8;
// The delay is enclosed in steps of at most this, s.
constexpr double kDelayStep = 0.005;

// Is |tau_j| <= limit_j for every state of the box (q, v, a)? Bisects the
// wider position interval while undecided.
bool TorqueFits(const multibody::ArmModel<Interval>& model, const std::array<double, 2>& limit,
                const Vec2<Interval>& q, const Vec2<Interval>& v, const Vec2<Interval>& a,
                int depth, long* evaluations) {
  ++*evaluations;
  const Vec2<Interval> tau = multibody::InverseDynamics(model, q, v, a);
  bool inside = true, outside = false;
  for (int j = 0; j < 2; ++j) {
    inside = inside && Upper(tau[j]) <= limit[j] && Lower(tau[j]) >= -limit[j];
    outside = outside || Lower(tau[j]) > limit[j] || Upper(tau[j]) < -limit[j];
  }
  if (inside) return true;
  if (outside || depth >= kMaxDepth) return false;
  const int k = multibody::Width(q[1]) >= multibody::Width(q[0]) ? 1 : 0;
  Interval low, high;
  multibody::Bisect(q[k], &low, &high);
  Vec2<Interval> q_low = q, q_high = q;
  q_low[k] = low;
  q_high[k] = high;
  return TorqueFits(model, limit, q_low, v, a, depth + 1, evaluations) &&
         TorqueFits(model, limit, q_high, v, a, depth + 1, evaluations);
}

// The joint accelerations M^-1 (tau - C v - G) over a box.
Vec2<Interval> Accelerations(const multibody::ArmModel<Interval>& model, const Vec2<Interval>& q,
                             const Vec2<Interval>& v, const Vec2<Interval>& tau) {
  const auto inverse = multibody::InverseMassMatrix(model, q);
  const auto coriolis = multibody::CoriolisTimesVelocity(model, q, v);
  const auto gravity = multibody::Gravity(model, q);
  const Interval f0 = tau[0] - coriolis[0] - gravity[0];
  const Interval f1 = tau[1] - coriolis[1] - gravity[1];
  return {inverse(0, 0) * f0 + inverse(0, 1) * f1, inverse(1, 0) * f0 + inverse(1, 1) * f1};
}

}  // namespace

const char* ToString(ControllerBrakeVerdict verdict) {
  switch (verdict) {
    case ControllerBrakeVerdict::kCovered:
      return "covered";
    case ControllerBrakeVerdict::kDelayUnbounded:
      return "delay_unbounded";
    case ControllerBrakeVerdict::kLeavesTargets:
      return "leaves_targets";
    case ControllerBrakeVerdict::kDecelerationCapped:
      return "deceleration_capped";
    case ControllerBrakeVerdict::kTorqueExceeded:
      return "torque_exceeded";
    case ControllerBrakeVerdict::kTooSlow:
      return "too_slow";
  }
  return "unknown";
}

void Validate(const ControllerBrakeParameters& p) {
  const char* object = "ControllerBrakeParameters";
  for (int j = 0; j < 2; ++j) {
    const std::string i = "[" + std::to_string(j) + "]";
    ValidateBrakeJoint(object, i, p.target_lower[j], p.target_upper[j], p.min_deceleration[j],
                       p.max_deceleration[j], p.torque_limit[j]);
    if (multibody::IsEmpty(p.held_torque[j]) || !std::isfinite(Lower(p.held_torque[j])) ||
        !std::isfinite(Upper(p.held_torque[j]))) {
      systems::RejectValue(object, "held_torque" + i, Lower(p.held_torque[j]),
                           "a finite, non-empty interval");
    }
  }
  ValidateBrakeTiming(object, p.rest_speed, p.damping,
                      std::min(p.min_deceleration[0], p.min_deceleration[1]), p.reaction_delay,
                      p.loop_time, p.timeout, p.rest_hold);
}

ControllerBrakeVerdict CheckControllerBrake(const multibody::ArmModel<Interval>& model,
                                            const ControllerBrakeParameters& parameters,
                                            const std::array<double, 2>& q,
                                            const std::array<double, 2>& v) {
  long evaluations = 0;
  return CheckControllerBrake(model, parameters, {Interval(q[0]), Interval(q[1])},
                              {Interval(v[0]), Interval(v[1])}, &evaluations);
}

ControllerBrakeVerdict CheckControllerBrake(const multibody::ArmModel<Interval>& model,
                                            const ControllerBrakeParameters& p,
                                            const Vec2<Interval>& q0, const Vec2<Interval>& v0,
                                            long* evaluations) {
  using V = ControllerBrakeVerdict;
  for (int j = 0; j < 2; ++j) {
    if (multibody::IsEmpty(q0[j]) || multibody::IsEmpty(v0[j]) || !std::isfinite(Lower(q0[j])) ||
        !std::isfinite(Upper(q0[j])) || !std::isfinite(Lower(v0[j])) ||
        !std::isfinite(Upper(v0[j]))) {
      return V::kLeavesTargets;
    }
    if (!(Lower(q0[j]) > p.target_lower[j] && Upper(q0[j]) < p.target_upper[j])) {
      return V::kLeavesTargets;
    }
  }
  const Vec2<Interval> tau{p.held_torque[0], p.held_torque[1]};

  // 1. The delay, in steps of at most kDelayStep: on each, an a priori
  //    velocity box V = v_k + [-r, r] such that the accelerations A over
  //    (q_k + [0, h] V, V) satisfy [0, h] A inside [-r, r] (found by
  //    iteration); then over the step v in v_k + [0, h] A and q in q_k +
  //    [0, h] v_k + [0, h^2/2] A. The brake may start at any instant: its
  //    start box is the hull over every step.
  const int steps = std::max(1, static_cast<int>(std::ceil(p.reaction_delay / kDelayStep)));
  const double h = p.reaction_delay / steps;
  const Interval step(0.0, h);
  const Interval half_step_squared = Interval(0.0, 0.5) * multibody::Square(Interval(h));
  Vec2<Interval> q_k = q0;
  Vec2<Interval> v_k = v0;
  Vec2<Interval> q_start = q_k, v_start = v_k;
  for (int k = 0; k < steps; ++k) {
    std::array<double, 2> radius{0.0, 0.0};
    Vec2<Interval> accel{};
    bool bounded = false;
    for (int iteration = 0; iteration < 12 && !bounded; ++iteration) {
      Vec2<Interval> v_box{}, q_box{};
      for (int j = 0; j < 2; ++j) {
        v_box[j] = v_k[j] + Interval(-radius[j], radius[j]);
        q_box[j] = q_k[j] + step * v_box[j];
      }
      ++*evaluations;
      accel = Accelerations(model, q_box, v_box, tau);
      bounded = true;
      for (int j = 0; j < 2; ++j) {
        const double needed = Upper(Interval(h) * Interval(Magnitude(accel[j])));
        if (!(needed <= radius[j])) {
          bounded = false;
          radius[j] = std::isfinite(needed) ? 1.25 * needed + 1e-9 : needed;
        }
      }
      if (!std::isfinite(radius[0]) || !std::isfinite(radius[1])) break;
    }
    if (!bounded) return V::kDelayUnbounded;
    for (int j = 0; j < 2; ++j) {
      const Interval v_range = v_k[j] + step * accel[j];
      const Interval q_range = q_k[j] + step * v_k[j] + half_step_squared * accel[j];
      if (!(Lower(q_range) > p.target_lower[j] && Upper(q_range) < p.target_upper[j])) {
        return V::kLeavesTargets;
      }
      q_start[j] = multibody::Hull(q_start[j], q_range);
      v_start[j] = multibody::Hull(v_start[j], v_range);
      q_k[j] = q_k[j] + Interval(h) * v_k[j] +
               (Interval(0.5) * multibody::Square(Interval(h))) * accel[j];
      v_k[j] = v_k[j] + Interval(h) * accel[j];
    }
  }

  // 2. The brake from any state of (q_start, v_start). Each joint brakes
  //    in the direction it moves when the brake starts (or is at rest and
  //    damped): a joint whose start speeds have both signs is two cases,
  //    each with its own distance, deceleration and box, and the torque
  //    must fit for every combination of the joints' cases. (One box for
  //    both directions would pair a speed towards one target with the
  //    deceleration against the other and hold the whole range of
  //    positions: far wider than any brake.)
  std::array<std::array<BrakeJointRange, 2>, 2> cases{};
  std::array<int, 2> case_count{0, 0};
  double longest = 0.0;
  for (int j = 0; j < 2; ++j) {
    const BrakeJointConstants joint = BrakeJointConstantsOf(p, j);
    const V answer =
        BrakeJointRanges(joint, q_start[j], v_start[j], cases[j].data(), &case_count[j]);
    if (answer != V::kCovered) return answer;
    for (int k = 0; k < case_count[j]; ++k) longest = std::max(longest, cases[j][k].seconds);
  }
  // Delay, brake, the last loops and the hold (held again once if the
  // encoders crept by a count) within the program's timeout.
  if (!(Upper(Interval(p.reaction_delay) + Interval(longest) +
              Interval(4.0) * Interval(p.loop_time) + Interval(2.0) * Interval(p.rest_hold)) <
        p.timeout)) {
    return V::kTooSlow;
  }
  for (int first = 0; first < case_count[0]; ++first) {
    for (int second = 0; second < case_count[1]; ++second) {
      const BrakeJointRange& c0 = cases[0][first];
      const BrakeJointRange& c1 = cases[1][second];
      if (!TorqueFits(model, p.torque_limit, {c0.q, c1.q}, {c0.v, c1.v}, {c0.a, c1.a}, 0,
                      evaluations)) {
        return V::kTorqueExceeded;
      }
    }
  }
  return V::kCovered;
}

}  // namespace armguard::safety
