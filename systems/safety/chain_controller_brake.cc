#include "armguard/systems/safety/chain_controller_brake.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "armguard/multibody/dual.h"
#include "armguard/systems/framework/configuration_error.h"
#include "armguard/systems/safety/brake_joint_range.h"
#include "armguard/systems/safety/interval_linear_system.h"
#include "armguard/systems/safety/interval_tools.h"

namespace armguard::safety {
namespace {

using multibody::Interval;
using multibody::JointVector;
using multibody::Lower;
using multibody::Magnitude;
using multibody::Upper;
using Chain = multibody::CanonicalChain;

// Above this many bisections of the positions an undecided torque check
// counts as exceeded.
constexpr int kMaxDepth = 12;
// The delay is enclosed in steps of at most this, s: six for the PUMA
// 560's 64 ms. The steps share the Jacobians' region (DelayDynamics), so
// a step costs a few solves. Longer steps cover more single checks at the
// guard's cap (2000 random PUMA states at 0.1, 0.6 and 1.0 of the speed
// limits, payload 0.5-1.5 kg: 11 ms covers 100, 87 and 42 %, 16.5 ms 100,
// 97 and 42 %, 35 ms 100, 94 and 34 %), but the guard on the PUMA hardware
// scenario's reference tracked it less closely with them (RMS to the
// reference within the margin-limits at a work bound of 600: 0.56, 0.78
// and 0.92 rad; 11 ms tracked closer than 16.5 ms at 300 and on a random
// reference too).
constexpr double kDelayStep = 0.011;
// Iterations for one step's a priori box: a box that has not settled
// after these is taken as unbounded.
constexpr int kBoxIterations = 8;
// A step's boxes must lie inside the region its Jacobians were formed
// over. The region is made for the rest of the delay with the step's
// guess widened (RegionGuess()): Jacobians over a wider region are only a
// little wider, since they enter multiplied by the step's own drift. At
// most kMaxRegions are made (planar3's, 15 enclosures each, cover 48 % of
// random states at 0.3 of its speed limits and held accelerations up to 5
// rad/s^2 with 3, 27 % with 2), another only while the check has the work
// of kRegionsOfWorkLeft more left: without that bound, on the PUMA
// hardware scenario's reference at a work bound of 300, the regions spent
// on the violent candidates from rest (their checks failing) left the arm
// at rest in 983 of 1000 samples.
constexpr int kMaxRegions = 3;
constexpr long kRegionsOfWorkLeft = 8;

// What the check's evaluations cost, in interval Newton-Euler passes
// (torque enclosures; a pass on Dual<Interval> counts 2, a mass matrix in
// both payload parts 2, a solve 1): the units of `evaluations`.
constexpr long kCommandWork = 3;      // a pass and a mass matrix
constexpr long kRegionSolveWork = 1;  // a solve on a region
constexpr long kTorqueWork = 3;       // a pass and a mass matrix
// A region: 2 N Dual passes, a mass matrix, the products and a solve.
constexpr long RegionWork(int joints) { return 4L * joints + 3; }

bool Finite(const Interval& x) {
  return !multibody::IsEmpty(x) && std::isfinite(Lower(x)) && std::isfinite(Upper(x));
}

// x widened on both sides by `of_magnitude` times its magnitude and
// `of_radius` times its radius.
Interval Widened(const Interval& x, double of_magnitude, double of_radius) {
  const double by = of_magnitude * Magnitude(x) + of_radius * 0.5 * multibody::Width(x) + 1e-9;
  return x + Interval(-by, by);
}

// The a priori accelerations' next guess after an iteration.
Interval NextGuess(const Interval& x) { return Widened(x, 0.1, 0.25); }

// The accelerations a region is made for: a step's guess widened more,
// by its width above all (a large acceleration of one sign moves the
// drift without widening it).
Interval RegionGuess(const Interval& x) { return Widened(x, 0.2, 2.5); }

// The torque M(q) a + C(q, v) v + G(q) over a box, in that form and split
// in the payload, (M0 a + b0) + p (M1 a + b1): a enters once per entry of
// M, so the box's accelerations (every joint's range in either direction)
// cost no overestimation, where Newton-Euler with interval accelerations
// carries them through every link's rotation (on the PUMA 560 braking from
// 0.3 rad/s: +-49 N m on the waist against +-116 N m).
JointVector<Interval> BrakeTorque(const Chain& chain, const Interval& payload,
                                  const JointVector<Interval>& q, const JointVector<Interval>& v,
                                  const JointVector<Interval>& a) {
  const int n = chain.base.joints;
  JointVector<Interval> zero{};
  zero.fill(Interval(0.0));
  const multibody::SplitTorque<Interval> bias = multibody::SplitInverseDynamics(chain, q, v, zero);
  const multibody::SplitMass<Interval> mass = multibody::SplitMassMatrix(chain, q);
  const multibody::JointMatrix<Interval>& base = mass.base;
  const multibody::JointMatrix<Interval>& per_kg = mass.per_kg;
  JointVector<Interval> tau{};
  for (int i = 0; i < n; ++i) {
    Interval t0 = bias.base[i], t1 = bias.per_kg[i];
    for (int j = 0; j < n; ++j) {
      t0 = t0 + base[i][j] * a[j];
      t1 = t1 + per_kg[i][j] * a[j];
    }
    tau[i] = t0 + payload * t1;
  }
  return tau;
}

// Is |tau_j| <= limit_j for every state of the box (q, v, a)? Bisects the
// widest position interval while undecided.
bool TorqueFits(const Chain& chain, const Interval& payload, const JointVector<double>& limit,
                JointVector<Interval> q, const JointVector<Interval>& v,
                const JointVector<Interval>& a, int depth, long evaluation_limit,
                long* evaluations) {
  const int n = chain.base.joints;
  if (*evaluations + kTorqueWork > evaluation_limit) return false;
  *evaluations += kTorqueWork;
  const JointVector<Interval> tau = BrakeTorque(chain, payload, q, v, a);
  bool inside = true, outside = false;
  int widest = 0;
  for (int j = 0; j < n; ++j) {
    inside = inside && Upper(tau[j]) <= limit[j] && Lower(tau[j]) >= -limit[j];
    outside = outside || Lower(tau[j]) > limit[j] || Upper(tau[j]) < -limit[j];
    if (multibody::Width(q[j]) > multibody::Width(q[widest])) widest = j;
  }
  if (inside) return true;
  if (outside || depth >= kMaxDepth) return false;
  Interval low, high;
  multibody::Bisect(q[widest], &low, &high);
  q[widest] = low;
  if (!TorqueFits(chain, payload, limit, q, v, a, depth + 1, evaluation_limit, evaluations)) {
    return false;
  }
  q[widest] = high;
  return TorqueFits(chain, payload, limit, q, v, a, depth + 1, evaluation_limit, evaluations);
}

// The delay's accelerations in a difference form. The plant starts in a
// state s0 = (q0, v0) of the command's box and is at s0 + (dq, dv) during
// the delay (dq, dv: the drift, narrow where the box is not). With the held
// torque M_c(q0) a_c + b_c(q0, v0) (the controller's model, payload p_c)
// and a_c = a_m + d (a_m the middle of the command's accelerations),
//   M(q) (a - a_c) = -[ID(s0 + drift, a_m) - ID(s0, a_m)] - (p - p_c) ID_kg(s0, a_m)
//                    + (M_c(q0) - M(q)) d
// for the plant's payload p (ID, M on the plant's model, ID_kg the unit
// payload's part). The first bracket is the mean-value form along the
// drift, J_q dq + J_v dv with the Jacobians over the hull of start and
// drift (multibody/dual.h): its width is the drift's, not the box's.
// Formed directly, as M(q)^-1 of the held torque less the plant's bias
// over the box, every torque width the box leaves (+-0.02 N m of gravity
// over 2 mrad) is multiplied by |M^-1| (about 300 on planar3, whose light
// wrist makes M ill-conditioned), and the enclosures of the accelerations
// were tens of rad/s^2 wide at rest. Both sides are affine in p - p_c
// (interval_linear_system.h), so with the plant's payload the
// controller's the payload terms vanish.
class DelayDynamics {
 public:
  DelayDynamics(const Chain& chain, const Interval& payload, const HeldChainCommand& command)
      : chain_(chain),
        n_(chain.base.joints),
        command_payload_(command.payload),
        payload_offset_(payload - Interval(command.payload)),
        q0_(command.q),
        v0_(command.v) {
    for (int j = 0; j < n_; ++j) {
      middle_[j] = Interval(multibody::Mid(command.a[j]));
      change_[j] = command.a[j] - middle_[j];
    }
    per_kg_at_start_ = multibody::SplitInverseDynamics(chain, q0_, v0_, middle_).per_kg;
    const multibody::SplitMass<Interval> mass = multibody::SplitMassMatrix(chain, q0_);
    const multibody::JointMatrix<Interval>& base = mass.base;
    const multibody::JointMatrix<Interval>& per_kg = mass.per_kg;
    const Interval p(command.payload);
    for (int i = 0; i < n_; ++i) {
      for (int j = 0; j < n_; ++j) command_mass_[i][j] = base[i][j] + p * per_kg[i][j];
    }
  }

  // The bias's Jacobians as matrices over a region of drifts (dq, dv), 2 N
  // passes on Dual<Interval> (one per column), preconditioned before they
  // meet the drift: C J dq rather than C (J dq). On an ill-conditioned M
  // the products C J are moderate where |C| |J dq| is not: one pass with
  // the drift itself as the direction (J dq as one interval vector)
  // covered 54 % of random PUMA 560 states at 0.6 of the speed limits
  // where these cover 98 %. Every matrix holds for any drift inside the
  // region (the mean-value form over the hull of start and drift, M over
  // the drifted positions), so the a priori boxes of the delay's steps are
  // then found at the cost of a solve each (RegionAccelerations()).
  struct JacobianRegion {
    JointVector<Interval> dq{}, dv{};
    multibody::JointMatrix<Interval> c_jq{}, c_jv{}, c_jq1{}, c_jv1{}, ca{};
    // The constant parts of C b's two payload parts.
    JointVector<Interval> constant0{}, constant1{};
  };

  bool PrepareRegion(const JointVector<Interval>& dq, const JointVector<Interval>& dv,
                     JacobianRegion* region) const {
    using multibody::Dual;
    using multibody::JointMatrix;
    const Interval unit(0.0, 1.0);
    JointVector<Interval> value_q{}, value_v{}, plant_q{};
    for (int j = 0; j < n_; ++j) {
      value_q[j] = q0_[j] + unit * dq[j];
      value_v[j] = v0_[j] + unit * dv[j];
      plant_q[j] = q0_[j] + dq[j];
    }
    // Columns of d ID / dq and d ID / dv over the hull of start and drift,
    // each split in the payload.
    JointMatrix<Interval> jq0{}, jq1{}, jv0{}, jv1{};
    for (int column = 0; column < 2 * n_; ++column) {
      JointVector<Dual<Interval>> q{}, v{}, acceleration{};
      for (int j = 0; j < n_; ++j) {
        q[j] = Dual<Interval>(value_q[j], Interval(column == j ? 1.0 : 0.0));
        v[j] = Dual<Interval>(value_v[j], Interval(column == n_ + j ? 1.0 : 0.0));
        acceleration[j] = Dual<Interval>(middle_[j], Interval(0.0));
      }
      const multibody::SplitTorque<Dual<Interval>> slope =
          multibody::SplitInverseDynamics(chain_, q, v, acceleration);
      JointMatrix<Interval>& base = column < n_ ? jq0 : jv0;
      JointMatrix<Interval>& per_kg = column < n_ ? jq1 : jv1;
      for (int i = 0; i < n_; ++i) {
        base[i][column % n_] = slope.base[i].slope;
        per_kg[i][column % n_] = slope.per_kg[i].slope;
      }
    }
    const multibody::SplitMass<Interval> mass = multibody::SplitMassMatrix(chain_, plant_q);
    const Interval p(command_payload_);
    AffineLinearSystem system;
    system.p = payload_offset_;
    for (int i = 0; i < n_; ++i) {
      for (int j = 0; j < n_; ++j) {
        system.a0[i][j] = mass.base[i][j] + p * mass.per_kg[i][j];
        system.a1[i][j] = mass.per_kg[i][j];
      }
    }
    JointMatrix<double> c{};
    if (!InvertMidpoint(n_, system, &c)) return false;
    // C times each matrix, and the vectors the right-hand side needs.
    auto precondition = [&](const JointMatrix<Interval>& m) {
      JointMatrix<Interval> out{};
      for (int i = 0; i < n_; ++i) {
        for (int j = 0; j < n_; ++j) {
          Interval sum(0.0);
          for (int k = 0; k < n_; ++k) sum = sum + Interval(c[i][k]) * m[k][j];
          out[i][j] = sum;
        }
      }
      return out;
    };
    JointMatrix<Interval> jq{}, jv{}, mass_change{};
    for (int i = 0; i < n_; ++i) {
      for (int j = 0; j < n_; ++j) {
        jq[i][j] = jq0[i][j] + p * jq1[i][j];
        jv[i][j] = jv0[i][j] + p * jv1[i][j];
        mass_change[i][j] = command_mass_[i][j] - system.a0[i][j];
      }
    }
    region->dq = dq;
    region->dv = dv;
    region->c_jq = precondition(jq);
    region->c_jv = precondition(jv);
    region->c_jq1 = precondition(jq1);
    region->c_jv1 = precondition(jv1);
    const JointMatrix<Interval> c_change = precondition(mass_change);
    const JointMatrix<Interval> c_a0 = precondition(system.a0), c_a1 = precondition(system.a1);
    for (int i = 0; i < n_; ++i) {
      Interval k0(0.0), k1(0.0);
      for (int j = 0; j < n_; ++j) {
        k0 = k0 + c_change[i][j] * change_[j];
        k1 = k1 - Interval(c[i][j]) * per_kg_at_start_[j] - c_a1[i][j] * change_[j];
        region->ca[i][j] = c_a0[i][j] + system.p * c_a1[i][j];
      }
      region->constant0[i] = k0;
      region->constant1[i] = k1;
    }
    return true;
  }

  // The accelerations while the drift is within (dq, dv), which must lie
  // inside the region; false when the solve fails.
  bool RegionAccelerations(const JacobianRegion& region, const JointVector<Interval>& dq,
                           const JointVector<Interval>& dv, JointVector<Interval>* a) const {
    JointVector<Interval> cb{};
    for (int i = 0; i < n_; ++i) {
      Interval r0 = region.constant0[i], r1 = region.constant1[i];
      for (int j = 0; j < n_; ++j) {
        r0 = r0 - region.c_jq[i][j] * dq[j] - region.c_jv[i][j] * dv[j];
        r1 = r1 - region.c_jq1[i][j] * dq[j] - region.c_jv1[i][j] * dv[j];
      }
      cb[i] = r0 + payload_offset_ * r1;
    }
    JointVector<Interval> difference{};
    if (!EnclosePreconditionedSolutions(n_, region.ca, cb, &difference)) return false;
    for (int j = 0; j < n_; ++j) (*a)[j] = middle_[j] + change_[j] + difference[j];
    return true;
  }

  // The hull of the command's accelerations and the plant's at the
  // command's middle state under the held torque, at both ends of the
  // payload interval, in doubles (multibody::ForwardDynamics): where the
  // delay's a priori box starts (a guess: the box found from it is
  // verified like any other).
  JointVector<Interval> MiddleAccelerations(const HeldChainCommand& command) const {
    JointVector<double> q{}, v{}, a{};
    for (int j = 0; j < n_; ++j) {
      q[j] = multibody::Mid(command.q[j]);
      v[j] = multibody::Mid(command.v[j]);
      a[j] = multibody::Mid(command.a[j]);
    }
    const multibody::SplitTorque<double> held = multibody::SplitInverseDynamics(chain_, q, v, a);
    JointVector<double> tau{};
    for (int j = 0; j < n_; ++j) tau[j] = held.base[j] + command_payload_ * held.per_kg[j];
    JointVector<Interval> hull = command.a;
    for (const double payload :
         {command_payload_ + Lower(payload_offset_), command_payload_ + Upper(payload_offset_)}) {
      const JointVector<double> at =
          multibody::ForwardDynamics(multibody::MakeChainModel<double>(chain_, payload), q, v, tau);
      for (int j = 0; j < n_; ++j) {
        if (std::isfinite(at[j])) hull[j] = multibody::Hull(hull[j], Interval(at[j]));
      }
    }
    return hull;
  }

 private:
  const Chain& chain_;
  int n_;
  double command_payload_;
  Interval payload_offset_;  // p - p_c
  JointVector<Interval> q0_, v0_;
  JointVector<Interval> middle_{}, change_{}, per_kg_at_start_{};
  multibody::JointMatrix<Interval> command_mass_{};
};

// 1. The delay, in steps of at most kDelayStep, as the drift (dq, dv) from
//    the start box (q0, v0) = the command's: on each step of length h a
//    priori accelerations G (an interval per joint) such that the
//    accelerations A over the drift (dq_k + [0, h] (v0 + dV), dV) with
//    dV = dv_k + [0, h] G satisfy [0, h] A inside [0, h] G: then the
//    drift's velocities stay in dV over the step (found by iteration, the
//    first guess from the plant's accelerations at the command's middle,
//    the others from the last step's). Over the step dv is in
//    dv_k + [0, h] A and dq in dq_k + [0, h] (v0 + dv_k) + [0, h^2/2] A.
//    The brake may start at any instant: its start box is the hull over
//    every step. Fills (*q_start, *v_start) when covered.
ControllerBrakeVerdict EncloseDelay(const DelayDynamics& dynamics,
                                    const ChainControllerBrakeParameters& p,
                                    const HeldChainCommand& command, long evaluation_limit,
                                    long* evaluations, JointVector<Interval>* q_start,
                                    JointVector<Interval>* v_start) {
  using V = ControllerBrakeVerdict;
  const int n = p.joints;
  const int steps = std::max(1, static_cast<int>(std::ceil(p.reaction_delay / kDelayStep)));
  const double h = p.reaction_delay / steps;
  const Interval step(0.0, h);
  const Interval half_step_squared = Interval(0.0, 0.5) * multibody::Square(Interval(h));
  const JointVector<Interval>& q0 = command.q;
  const JointVector<Interval>& v0 = command.v;
  *q_start = q0;
  *v_start = v0;
  JointVector<Interval> dq_k{}, dv_k{};
  dq_k.fill(Interval(0.0));
  dv_k.fill(Interval(0.0));
  const JointVector<Interval> start = dynamics.MiddleAccelerations(command);
  JointVector<Interval> guess{};
  for (int j = 0; j < n; ++j) guess[j] = NextGuess(start[j]);
  // The Jacobians' region, for the rest of the delay from where it was made.
  DelayDynamics::JacobianRegion region;
  int regions = 0;
  for (int k = 0; k < steps && h > 0.0; ++k) {
    const Interval rest_of_delay(0.0, h * (steps - k));
    JointVector<Interval> accel{};
    bool bounded = false;
    for (int iteration = 0; iteration < kBoxIterations && !bounded; ++iteration) {
      JointVector<Interval> dv_box{}, dq_box{};
      for (int j = 0; j < n; ++j) {
        dv_box[j] = dv_k[j] + step * guess[j];
        dq_box[j] = dq_k[j] + step * (v0[j] + dv_box[j]);
      }
      bool inside = regions > 0;
      for (int j = 0; j < n && inside; ++j) {
        inside = multibody::Contains(region.dq[j], dq_box[j]) &&
                 multibody::Contains(region.dv[j], dv_box[j]);
      }
      if (!inside) {
        if (regions == kMaxRegions) return V::kDelayUnbounded;
        if (regions > 0 && evaluation_limit - *evaluations < kRegionsOfWorkLeft * RegionWork(n)) {
          return V::kDelayUnbounded;
        }
        JointVector<Interval> dq_region{}, dv_region{};
        for (int j = 0; j < n; ++j) {
          dv_region[j] = dv_k[j] + rest_of_delay * RegionGuess(guess[j]);
          dq_region[j] = dq_k[j] + rest_of_delay * (v0[j] + dv_region[j]);
        }
        if (*evaluations + RegionWork(n) > evaluation_limit) return V::kDelayUnbounded;
        *evaluations += RegionWork(n);
        if (!dynamics.PrepareRegion(dq_region, dv_region, &region)) return V::kDelayUnbounded;
        ++regions;
      }
      if (*evaluations + kRegionSolveWork > evaluation_limit) return V::kDelayUnbounded;
      *evaluations += kRegionSolveWork;
      const bool solved = dynamics.RegionAccelerations(region, dq_box, dv_box, &accel);
      if (!solved) return V::kDelayUnbounded;
      bounded = true;
      for (int j = 0; j < n; ++j) {
        if (!Finite(accel[j])) return V::kDelayUnbounded;
        if (!multibody::Contains(step * guess[j], step * accel[j])) {
          bounded = false;
          guess[j] = NextGuess(multibody::Hull(guess[j], accel[j]));
        }
      }
    }
    if (!bounded) return V::kDelayUnbounded;
    for (int j = 0; j < n; ++j) {
      const Interval v_k = v0[j] + dv_k[j];
      const Interval q_range = q0[j] + (dq_k[j] + step * v_k + half_step_squared * accel[j]);
      if (!(Lower(q_range) > p.target_lower[j] && Upper(q_range) < p.target_upper[j])) {
        return V::kLeavesTargets;
      }
      (*q_start)[j] = multibody::Hull((*q_start)[j], q_range);
      (*v_start)[j] = multibody::Hull((*v_start)[j], v_k + step * accel[j]);
      dq_k[j] =
          dq_k[j] + Interval(h) * v_k + (Interval(0.5) * multibody::Square(Interval(h))) * accel[j];
      dv_k[j] = dv_k[j] + Interval(h) * accel[j];
    }
  }
  return V::kCovered;
}

}  // namespace

void Validate(const ChainControllerBrakeParameters& p) {
  const char* object = "ChainControllerBrakeParameters";
  if (!(p.joints >= 1 && p.joints <= multibody::kMaxChainJoints)) {
    systems::RejectValue(object, "joints", p.joints, "1 to 8");
  }
  double least = std::numeric_limits<double>::infinity();
  for (int j = 0; j < p.joints; ++j) {
    ValidateBrakeJoint(object, "[" + std::to_string(j) + "]", p.target_lower[j], p.target_upper[j],
                       p.min_deceleration[j], p.max_deceleration[j], p.torque_limit[j]);
    least = std::min(least, p.min_deceleration[j]);
  }
  ValidateBrakeTiming(object, p.rest_speed, p.damping, least, p.reaction_delay, p.loop_time,
                      p.timeout, p.rest_hold);
}

void Validate(const ChainControllerBrakeCondition& c) {
  Validate(c.brake);
  auto require = [](const std::string& field, double value) {
    if (!(value >= 0.0 && std::isfinite(value))) {
      systems::RejectValue("ChainControllerBrakeCondition", field, value, "finite and >= 0");
    }
  };
  require("position_allowance", c.position_allowance);
  require("velocity_allowance", c.velocity_allowance);
  require("command_payload", c.command_payload);
  for (int j = 0; j < c.brake.joints; ++j) {
    require("kp[" + std::to_string(j) + "]", c.kp[j]);
    require("kv[" + std::to_string(j) + "]", c.kv[j]);
  }
}

ControllerBrakeVerdict CheckChainControllerBrake(const Chain& chain, const Interval& payload,
                                                 const ChainControllerBrakeParameters& p,
                                                 const HeldChainCommand& command,
                                                 long evaluation_limit, long* evaluations) {
  using V = ControllerBrakeVerdict;
  const int n = p.joints;
  for (int j = 0; j < n; ++j) {
    if (!Finite(command.q[j]) || !Finite(command.v[j]) || !Finite(command.a[j])) {
      return V::kLeavesTargets;
    }
    if (!(Lower(command.q[j]) > p.target_lower[j] && Upper(command.q[j]) < p.target_upper[j])) {
      return V::kLeavesTargets;
    }
  }

  if (!std::isfinite(command.payload)) return V::kLeavesTargets;
  if (*evaluations + kCommandWork > evaluation_limit) return V::kDelayUnbounded;
  *evaluations += kCommandWork;  // the command's torque and mass matrix
  const DelayDynamics dynamics(chain, payload, command);
  JointVector<Interval> q_start{}, v_start{};
  const V delay =
      EncloseDelay(dynamics, p, command, evaluation_limit, evaluations, &q_start, &v_start);
  if (delay != V::kCovered) return delay;

  // 2. The brake from any state of (q_start, v_start): each joint's range
  //    (the hull of its directions), and the torque over their box.
  JointVector<Interval> q_brake{}, v_brake{}, a_brake{};
  double longest = 0.0;
  for (int j = 0; j < n; ++j) {
    const BrakeJointConstants joint = BrakeJointConstantsOf(p, j);
    BrakeJointRange ranges[2];
    int count = 0;
    const V answer = BrakeJointRanges(joint, q_start[j], v_start[j], ranges, &count);
    if (answer != V::kCovered) return answer;
    for (int k = 0; k < count; ++k) {
      // Short of the target when the joint is slow for it: its travel at
      // BMN or more (a box to the target would hold postures far from
      // any the brake passes through).
      const double travel = BrakeTravel(joint, Magnitude(ranges[k].v));
      const Interval reach =
          IntersectEnclosures(ranges[k].q, q_start[j] + Interval(-travel, travel));
      q_brake[j] = k == 0 ? reach : multibody::Hull(q_brake[j], reach);
      v_brake[j] = k == 0 ? ranges[k].v : multibody::Hull(v_brake[j], ranges[k].v);
      a_brake[j] = k == 0 ? ranges[k].a : multibody::Hull(a_brake[j], ranges[k].a);
      longest = std::max(longest, ranges[k].seconds);
    }
  }
  // Delay, brake, the last loops and the hold (held again once if the
  // encoders crept by a count) within the program's timeout.
  if (!(Upper(Interval(p.reaction_delay) + Interval(longest) +
              Interval(4.0) * Interval(p.loop_time) + Interval(2.0) * Interval(p.rest_hold)) <
        p.timeout)) {
    return V::kTooSlow;
  }
  if (!TorqueFits(chain, payload, p.torque_limit, q_brake, v_brake, a_brake, 0, evaluation_limit,
                  evaluations)) {
    return V::kTorqueExceeded;
  }
  return V::kCovered;
}

}  // namespace armguard::safety
