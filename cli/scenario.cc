#include "armguard/cli/scenario.h"

#include <cmath>
#include <numbers>

#include "armguard/cli/presets.h"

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
    case ReferenceType::kKnots: {
      const auto& knots = reference.knots;
      if (knots.empty()) break;
      if (t <= knots.front().t) {
        state.q = knots.front().q;
        // On the first knot the reference leaves along the first segment
        // (a run starting there starts with that velocity).
        if (t == knots.front().t && knots.size() > 1) {
          for (int i = 0; i < 2; ++i) {
            state.v[i] = (knots[1].q[i] - knots[0].q[i]) / (knots[1].t - knots[0].t);
          }
        }
        break;
      }
      if (t >= knots.back().t) {
        state.q = knots.back().q;
        break;
      }
      std::size_t k = 1;
      while (knots[k].t <= t) ++k;
      const Knot& a = knots[k - 1];
      const Knot& b = knots[k];
      const double s = (t - a.t) / (b.t - a.t);
      for (int i = 0; i < 2; ++i) {
        state.q[i] = a.q[i] + s * (b.q[i] - a.q[i]);
        state.v[i] = (b.q[i] - a.q[i]) / (b.t - a.t);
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
  }
  return "?";
}

}  // namespace armguard::cli
