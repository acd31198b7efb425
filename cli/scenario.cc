#include "armguard/cli/scenario.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "armguard/cli/presets.h"
#include "armguard/systems/primitives/trajectory.h"

namespace armguard::cli {

JointState EvaluateReference(const ReferenceSpec& reference, double t) {
  JointState state;
  switch (reference.type) {
    case ReferenceType::kPaper:
      // (51)-(52): a ramp out of the allowed region, then a slower ramp back.
      if (t < 1.6) {
        state.q = {-0.5 + 2.0 * t, 0.4 + 1.4 * t};
        state.v = {2.0, 1.4};
      } else {
        state.q = {2.7 - (t - 1.6) / 2.0, 2.64 - (t - 1.6) / 3.0};
        state.v = {-0.5, -1.0 / 3.0};
      }
      break;
    case ReferenceType::kKnots:
    case ReferenceType::kCsv: {
      const auto& knots = reference.knots;
      if (knots.size() < 2) break;
      const bool cubic = reference.velocities.size() == knots.size();
      if (t < knots.front().t) {
        state.q = knots.front().q;
        break;
      }
      if (t >= knots.back().t) {
        state.q = knots.back().q;
        break;
      }
      // The segment [a, b) holding t; on the first knot the reference
      // leaves along the first segment (a run starting there starts with
      // its velocity).
      const auto after = std::upper_bound(knots.begin(), knots.end(), t,
                                          [](double time, const Knot& k) { return time < k.t; });
      const std::size_t k = static_cast<std::size_t>(after - knots.begin());
      const Knot& a = knots[k - 1];
      const Knot& b = knots[k];
      const double h = b.t - a.t;
      const double s = (t - a.t) / h;
      for (int i = 0; i < 2; ++i) {
        if (!cubic) {
          state.q[i] = a.q[i] + s * (b.q[i] - a.q[i]);
          state.v[i] = (b.q[i] - a.q[i]) / h;
          continue;
        }
        // The cubic Hermite segment (MakeCubicHermiteTrajectory's).
        const auto c = systems::CubicHermiteCoefficients(
            a.q[i], b.q[i], reference.velocities[k - 1][i], reference.velocities[k][i], h);
        const double d = t - a.t;
        state.q[i] = c[0] + d * (c[1] + d * (c[2] + d * c[3]));
        state.v[i] = c[1] + d * (2.0 * c[2] + 3.0 * d * c[3]);
      }
      break;
    }
    case ReferenceType::kSinusoid:
      for (int i = 0; i < 2; ++i) {
        const double w = 2.0 * std::numbers::pi * reference.frequency[i];
        state.q[i] =
            reference.offset[i] + reference.amplitude[i] * std::sin(w * t + reference.phase[i]);
        state.v[i] = reference.amplitude[i] * w * std::cos(w * t + reference.phase[i]);
      }
      break;
  }
  return state;
}

JointState InitialState(const Scenario& scenario) {
  if (scenario.initial_state.on_reference) return EvaluateReference(scenario.reference, 0.0);
  return JointState{scenario.initial_state.q, scenario.initial_state.v};
}

Scenario DefaultScenario() {
  Scenario scenario;
  scenario.preset = ArmPreset::kPaper;
  scenario.arm = PresetArm(ArmPreset::kPaper);
  scenario.limits = PresetLimits(ArmPreset::kPaper);
  scenario.guard.payload_lower = scenario.arm.payload;
  scenario.guard.payload_upper = scenario.arm.payload;
  scenario.controller.payload = scenario.arm.payload;
  for (int i = 0; i < 2; ++i) {
    scenario.controller.kp[i] = scenario.controller.kv[i] * scenario.controller.kv[i] / 4.0;
  }
  return scenario;
}

const char* ToString(ArmPreset preset) {
  switch (preset) {
    case ArmPreset::kNone:
      return "none";
    case ArmPreset::kPaper:
      return "paper";
    case ArmPreset::kVertical:
      return "vertical";
  }
  return "?";
}

const char* ToString(ReferenceType type) {
  switch (type) {
    case ReferenceType::kPaper:
      return "paper";
    case ReferenceType::kKnots:
      return "knots";
    case ReferenceType::kSinusoid:
      return "sinusoid";
    case ReferenceType::kCsv:
      return "csv";
  }
  return "?";
}

}  // namespace armguard::cli
