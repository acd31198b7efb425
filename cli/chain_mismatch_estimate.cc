#include "armguard/cli/chain_mismatch_estimate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "armguard/cli/scenario_parser.h"
#include "armguard/multibody/chain_dynamics.h"
#include "armguard/multibody/chain_model.h"

namespace armguard::cli {
namespace {

// Poses over which the largest per-kg torque and the smallest M_ii are
// taken (as chain_campaign_arms.h sizes torque limits), from a fixed seed so
// that a scenario has one estimate.
constexpr int kPoses = 200;
constexpr std::uint64_t kPoseSeed = 20261224;

// The deceleration of the guard's stop from joint i's speed limit: w / H
// with the stop horizon H (docs/method.md section 8), or w^2 over the
// joint's range for stops to the margin-limits (H = +inf).
double StopDeceleration(const ChainScenario& s, int i) {
  const multibody::ChainJointLimits& l = s.chain.limits[i];
  const double horizon = s.guard.stop_horizon;
  return std::isfinite(horizon) ? l.velocity / horizon
                                : l.velocity * l.velocity / (l.position_upper - l.position_lower);
}

// Three significant digits: an estimate, not a measurement.
std::string Rounded(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", x);
  return text;
}

}  // namespace

ChainMismatchEstimate EstimateChainMismatch(const ChainScenario& s) {
  const multibody::SerialChain& chain = s.chain;
  const int n = chain.size();
  ChainMismatchEstimate estimate;
  estimate.payload_error = std::max(s.guard.payload_upper - s.controller_payload,
                                    s.controller_payload - s.guard.payload_lower);
  estimate.payload_error = std::max(estimate.payload_error, 0.0);
  const multibody::CanonicalChain canonical = multibody::MakeCanonicalChain(chain);
  const multibody::ChainModel<double> lightest =
      multibody::MakeChainModel<double>(canonical, s.guard.payload_lower);
  std::mt19937_64 rng(kPoseSeed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  multibody::JointVector<double> per_kg_torque{}, least_inertia{};
  least_inertia.fill(INFINITY);
  for (int pose = 0; pose < kPoses; ++pose) {
    multibody::JointVector<double> q{}, v{}, a{};
    for (int i = 0; i < n; ++i) {
      const multibody::ChainJointLimits& l = chain.limits[i];
      q[i] = l.position_lower + unit(rng) * (l.position_upper - l.position_lower);
      v[i] = (unit(rng) < 0.5 ? -1.0 : 1.0) * l.velocity;
    }
    const multibody::JointMatrix<double> light = multibody::MassMatrix(lightest, q);
    for (int i = 0; i < n; ++i) {
      least_inertia[i] = std::min(least_inertia[i], light[i][i]);
      a[i] = (unit(rng) < 0.5 ? -1.0 : 1.0) * StopDeceleration(s, i);
    }
    const multibody::JointVector<double> tau =
        multibody::InverseDynamics(canonical.per_kg, q, v, a);
    for (int i = 0; i < n; ++i) per_kg_torque[i] = std::max(per_kg_torque[i], std::fabs(tau[i]));
  }
  for (int i = 0; i < n; ++i) {
    const double kp = 0.25 * s.kv[i] * s.kv[i];
    const double missed = estimate.payload_error * per_kg_torque[i];
    estimate.tracking_error.push_back(missed / (least_inertia[i] * kp));
    estimate.largest_tracking_error =
        std::max(estimate.largest_tracking_error, estimate.tracking_error.back());
  }
  return estimate;
}

std::string ChainMismatchWarning(const ChainScenario& scenario) {
  const double arm = scenario.chain.payload, model = scenario.controller_payload;
  if (arm == model) return "";
  // The payload error of this scenario, as an interval about the model's.
  ChainScenario actual = scenario;
  actual.guard.payload_lower = std::min(arm, model);
  actual.guard.payload_upper = std::max(arm, model);
  const ChainMismatchEstimate estimate = EstimateChainMismatch(actual);
  if (!(estimate.largest_tracking_error > scenario.guard.margin)) return "";
  const auto joint =
      std::max_element(estimate.tracking_error.begin(), estimate.tracking_error.end());
  return "warning: controller.payload = " + FormatNumber(model) +
         " kg against chain.payload = " + FormatNumber(arm) +
         " kg: the tracking error this can cause is estimated at " +
         Rounded(estimate.largest_tracking_error) + " rad (joint " +
         std::to_string(joint - estimate.tracking_error.begin() + 1) +
         "), more than guard.margin = " + FormatNumber(scenario.guard.margin) +
         " rad; widen the margin or correct the payload (docs/chain_scenarios.md, \"Payload "
         "mismatch\")";
}

}  // namespace armguard::cli
