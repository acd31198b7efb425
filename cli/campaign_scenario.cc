#include "armguard/cli/campaign_scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>

#include "armguard/cli/run_random.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/multibody/arm_model.h"
#include "armguard/systems/controllers/robust_gains.h"

namespace armguard::cli {
namespace {

namespace fs = std::filesystem;

double R(double x) { return RunRandom::Round(x); }

// Torque limits scaled to the arm: gravity (vertical plane) with a factor,
// plus an acceleration capacity about each joint, both for the heaviest
// payload the guard assumes.
void DrawTorqueLimits(RunRandom& rng, Scenario* s) {
  const double payload = std::max(s->guard.payload_upper, s->arm.payload);
  const auto model = multibody::MakeArmModel<double>(s->arm, payload);
  // The largest |G| over the postures (cos = 1) and M at the stretched arm.
  const double gravity1 = model.gravity1 + model.gravity2;
  const double gravity2 = model.gravity2;
  const double m11 = model.alpha + 2.0 * model.beta;
  const double j2 = model.delta;
  const double accel1 = rng.LogUniform(3.0, 40.0);
  const double accel2 = rng.LogUniform(3.0, 40.0);
  s->limits.torque = {R(gravity1 * rng.Uniform(1.3, 3.0) + m11 * accel1),
                      R(gravity2 * rng.Uniform(1.3, 3.0) + j2 * accel2)};
}

// Where joint i leaves its range: beyond the limit on `side` (+1 upper,
// -1 lower) by an overshoot.
double Beyond(RunRandom& rng, const Scenario& s, int i, int side) {
  const double overshoot = rng.Uniform(0.1, 1.2);
  return side > 0 ? s.limits.position_upper[i] + overshoot : s.limits.position_lower[i] - overshoot;
}

double Inside(RunRandom& rng, const Scenario& s, int i) {
  const double lo = s.limits.position_lower[i], hi = s.limits.position_upper[i];
  const double range = hi - lo;
  return rng.Uniform(lo + 0.2 * range, hi - 0.2 * range);
}

void DrawReference(RunRandom& rng, Scenario* s, std::string* kind) {
  const double duration = s->simulation.duration;
  JointPair start{R(Inside(rng, *s, 0)), R(Inside(rng, *s, 1))};
  const int shape = rng.Integer(0, 3);
  ReferenceSpec& ref = s->reference;
  if (shape == 0) {
    // A sinusoid starting at rest at `start` (phase +-pi/2), swinging past
    // the far limit.
    *kind += "sinusoid";
    ref.type = ReferenceType::kSinusoid;
    for (int i = 0; i < 2; ++i) {
      const int side = rng.Chance(0.5) ? 1 : -1;  // direction of the swing
      const double target = Beyond(rng, *s, i, side);
      const double amplitude = R(std::abs(target - start[i]) / 2.0);
      ref.amplitude[i] = amplitude;
      ref.phase[i] = side > 0 ? -std::numbers::pi / 2 : std::numbers::pi / 2;
      ref.offset[i] = start[i] + side * amplitude;
      ref.frequency[i] = R(rng.Uniform(0.1, 0.8));
    }
    return;
  }
  ref.type = ReferenceType::kKnots;
  ref.knots.clear();
  const double rest = R(rng.Uniform(0.05, 0.4));
  ref.knots.push_back(Knot{0.0, start});
  ref.knots.push_back(Knot{rest, start});
  if (shape == 1 || shape == 2) {
    // A ramp (or a step: a ramp over one hundredth of a second) out past a
    // limit, a hold, and back inside.
    *kind += shape == 1 ? "ramp" : "step";
    JointPair out{Beyond(rng, *s, 0, rng.Chance(0.5) ? 1 : -1),
                  Beyond(rng, *s, 1, rng.Chance(0.5) ? 1 : -1)};
    const double rise = shape == 1 ? rng.Uniform(0.3, 1.5) : 0.01;
    const double t1 = R(rest + rise);
    const double t2 = R(t1 + rng.Uniform(0.1, 0.6));
    const double t3 = R(t2 + (shape == 1 ? rng.Uniform(0.3, 1.5) : 0.01));
    ref.knots.push_back(Knot{t1, {R(out[0]), R(out[1])}});
    ref.knots.push_back(Knot{t2, {R(out[0]), R(out[1])}});
    ref.knots.push_back(Knot{t3, {R(Inside(rng, *s, 0)), R(Inside(rng, *s, 1))}});
    return;
  }
  // Random knots over the run, about half of them outside the range.
  *kind += "knots";
  const int count = rng.Integer(3, 8);
  double t = rest;
  for (int k = 0; k < count; ++k) {
    t = R(t + std::max(0.02, rng.Uniform(0.0, 1.2 * duration / count)));
    JointPair q;
    for (int i = 0; i < 2; ++i) {
      q[i] = R(rng.Chance(0.5) ? Beyond(rng, *s, i, rng.Chance(0.5) ? 1 : -1) : Inside(rng, *s, i));
    }
    ref.knots.push_back(Knot{t, q});
  }
}

}  // namespace

MismatchEstimate EstimateMismatch(const Scenario& s) {
  const auto& a = s.arm;
  const double l1 = a.links[0].length, l2 = a.links[1].length;
  const auto model = multibody::MakeArmModel<double>(a, s.guard.payload_upper);
  // The smallest eigenvalue of M(q2) over the elbow angle.
  double smallest = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 72; ++k) {
    const double q2 = -std::numbers::pi + 2.0 * std::numbers::pi * k / 72;
    const auto m = multibody::MassMatrix(model, {0.0, q2});
    smallest = std::min(smallest,
                        0.5 * (m(0, 0) + m(1, 1)) - std::hypot(0.5 * (m(0, 0) - m(1, 1)), m(0, 1)));
  }
  // The tip's acceleration: each joint's acceleration capacity about the
  // stretched arm, plus the centripetal part at the speed limits.
  const double reach = l1 + l2;
  const double a1 = s.limits.torque[0] / (model.alpha + 2.0 * model.beta);
  const double a2 = s.limits.torque[1] / model.delta;
  const double speed = s.limits.velocity[0] + s.limits.velocity[1];
  const double tip = reach * a1 + l2 * a2 + reach * speed * speed;
  // The torque the controller's model leaves out, D |J_i| (g + |a_tip|).
  const double d = std::max(s.guard.payload_upper - s.controller.payload,
                            s.controller.payload - s.guard.payload_lower);
  const double force = d * (a.gravity + tip);
  MismatchEstimate estimate;
  estimate.tracking_error =
      force * std::hypot(reach, l2) / (smallest * std::min(s.controller.kp[0], s.controller.kp[1]));
  estimate.torque_fraction = {force * reach / s.limits.torque[0], force * l2 / s.limits.torque[1]};
  return estimate;
}

Scenario DefaultCampaignBase() {
  Scenario base = DefaultScenario();
  base.simulation.plant = diagrams::PlantKind::kAnalytic;
  base.simulation.duration = 3.0;
  // The analytic plant has no contact stiffness and the linearised loop's
  // poles are those of the gains, so the runs are not stiff: Adams with
  // fixed-point iteration takes fewer steps than BDF at the same tolerances
  // and builds no Newton matrix after each guard sample's restart
  // (docs/campaigns.md, "The default base's integrator").
  base.simulation.integrator = systems::IntegratorKind::kCvodeAdams;
  // Even with an exact model the feedback answers the integration error:
  // planned with the whole torque, the command ends up to 1e-6 above it.
  base.guard.torque_reserve = 0.01;
  return base;
}

Scenario CampaignScenario(const Scenario& base, std::uint64_t seed, long long index,
                          std::string* kind) {
  RunRandom rng(seed, index);
  Scenario s = base;
  std::string description;
  const bool vertical = rng.Chance(0.5);
  description += vertical ? "vertical " : "horizontal ";
  s.preset = ArmPreset::kNone;
  s.arm.gravity = vertical ? 9.81 : 0.0;
  for (auto& link : s.arm.links) {
    link.mass = R(rng.LogUniform(0.5, 8.0));
    link.length = R(rng.Uniform(0.12, 0.6));
    link.com = R(link.length * rng.Uniform(0.3, 0.7));
    link.inertia = R(link.mass * link.length * link.length * rng.Uniform(1.0 / 30.0, 1.0 / 8.0));
  }
  // The payload: what the arm carries, what the guard assumes, what the
  // controller's model uses.
  const double payload = rng.Chance(0.3) ? 0.0 : R(rng.Uniform(0.0, 0.6 * s.arm.links[1].mass));
  s.arm.payload = payload;
  if (rng.Chance(0.5)) {
    description += "mismatch ";
    const double width = rng.Uniform(0.05, 0.5) * std::max(payload, 0.3);
    const double lower = R(std::max(0.0, payload - rng.Uniform(0.0, width)));
    const double upper = R(std::max(payload, lower + width));
    s.guard.payload_lower = lower;
    s.guard.payload_upper = upper;
    s.controller.payload = R(rng.Uniform(lower, upper));
  } else {
    s.guard.payload_lower = payload;
    s.guard.payload_upper = payload;
    s.controller.payload = payload;
  }
  for (int i = 0; i < 2; ++i) {
    s.limits.position_lower[i] = R(-rng.Uniform(0.6, 2.8));
    s.limits.position_upper[i] = R(rng.Uniform(0.6, 2.8));
    s.limits.velocity[i] = R(rng.Uniform(1.0, 5.0));
  }
  DrawTorqueLimits(rng, &s);
  DrawReference(rng, &s, &description);
  s.guard.period = R(rng.LogUniform(0.005, 0.2));
  if (s.guard.payload_lower < s.guard.payload_upper) {
    // The controller's model is off: gains non-oscillatory over the whole
    // interval, and room for the tracking error the mismatch causes (as the
    // paper's payload runs, diagrams/paper_scenario.h).
    s.guard.torque_reserve = std::max(s.guard.torque_reserve, kMismatchTorqueReserve);
    s.guard.margin = std::max(s.guard.margin, R(rng.Uniform(kMismatchMargin, 4 * kMismatchMargin)));
    const auto robust_kp = [&s] {
      return controllers::RobustCriticallyDampedGains(s.arm, s.controller.payload,
                                                      s.guard.payload_lower, s.guard.payload_upper,
                                                      s.controller.kv)
          .kp;
    };
    s.controller.kp = robust_kp();
    // Shrink the interval about the true payload until the tracking error
    // and the feedback torque it can cause fit in half the margin and half
    // the reserve (EstimateMismatch). The estimate depends a little on the
    // interval itself, hence a few rounds.
    for (int round = 0; round < 8; ++round) {
      const MismatchEstimate estimate = EstimateMismatch(s);
      double k = 0.5 * s.guard.margin / (kMismatchErrorFraction * estimate.tracking_error);
      for (double fraction : estimate.torque_fraction) {
        k = std::min(k, 0.5 * s.guard.torque_reserve / (kMismatchTorqueFraction * fraction));
      }
      if (!(k < 1.0)) break;
      k *= 0.98;
      const double p = s.arm.payload;
      s.guard.payload_lower = R(std::max(0.0, p - k * (p - s.guard.payload_lower)));
      s.guard.payload_upper = R(p + k * (s.guard.payload_upper - p));
      s.guard.payload_lower = std::min(s.guard.payload_lower, p);
      s.guard.payload_upper = std::max(s.guard.payload_upper, p);
      s.controller.payload = std::clamp(R(p + k * (s.controller.payload - p)),
                                        s.guard.payload_lower, s.guard.payload_upper);
      s.controller.kp = robust_kp();
    }
  } else {
    for (int i = 0; i < 2; ++i) s.controller.kp[i] = s.controller.kv[i] * s.controller.kv[i] / 4.0;
  }
  s.initial_state = InitialStateSpec{};  // on the reference, at rest
  ValidateScenario(s);
  if (kind) *kind = description;
  return s;
}

}  // namespace armguard::cli
