#pragma once
/// @file
/// What a payload mismatch does to a chain's tracking, estimated from the
/// arm alone: the size a margin must have when the
/// computed-torque controller's model carries another payload than the arm
/// (`controller.payload` against the guard's payload interval). The guard's
/// plans stay inside the margin-limits whatever the payload in its interval
/// (its enclosures hold every payload there); the controller then tracks
/// them with an error the model's wrong payload causes, and the margin is
/// what stands between that error and the hard stops
/// (docs/chain_scenarios.md, "Payload mismatch").
///
/// The estimate: with a payload error of at most D kg (the larger distance
/// from the model's payload to an end of the guard's interval), joint i's
/// computed torque misses D tau_kg,i(q, q', q''), tau_kg the torque one kg
/// at the tool point needs (the split model's per-kg part). Taking the
/// largest |tau_kg,i| over poses drawn in the limits, with every joint at
/// its speed limit and at the deceleration of the guard's stop from there
/// (w / H for the stop horizon H, docs/method.md section 8), and the
/// smallest M_ii(q) over the same poses, the joint's error settles within
///   e_i = D max |tau_kg,i| / (min M_ii kp_i),   kp_i = kv_i^2 / 4,
/// the static deflection of a critically damped loop of stiffness kp_i
/// under that torque. It ignores the coupling between joints through
/// M(q)^-1, the transients of faster accelerations (the loop filters
/// them), and that an arm rarely moves all its joints at their limits at
/// once. Measured (tests/cli/chain_mismatch_estimate_test.cc): a PUMA 560
/// run whose model misses the payload by 0.85 kg went 0.029 rad into its
/// margin, against an estimate of 0.054 rad (1.8 times as much).

#include <string>

#include "armguard/cli/chain_scenario.h"

namespace armguard::cli {

/// The estimate for one chain scenario.
struct ChainMismatchEstimate {
  /// D: the largest payload error the guard's interval allows against the
  /// controller's model, kg.
  double payload_error = 0.0;
  /// e_i per joint (N entries), rad.
  std::vector<double> tracking_error;
  /// max_i e_i, rad.
  double largest_tracking_error = 0.0;
};

/// The estimate for `scenario` (its chain, limits, guard payload interval,
/// controller payload and gains). Depends on nothing else: the poses are
/// drawn from a fixed seed. Zero when the model's payload is the whole
/// interval (payload_lower == payload_upper == controller_payload).
ChainMismatchEstimate EstimateChainMismatch(const ChainScenario& scenario);

/// "" unless `scenario`'s controller model assumes another payload than
/// the arm carries (controller.payload against chain.payload) and the
/// estimate for that payload error is more than guard.margin; then a
/// sentence that says so, with both payloads, the estimate, its joint and
/// the margin. `armguard check` writes it into the resolved file's comment,
/// `armguard simulate` and `hardware` on standard error.
std::string ChainMismatchWarning(const ChainScenario& scenario);

}  // namespace armguard::cli
