// The payload-mismatch estimate for chains (cli/chain_mismatch_estimate.h):
// its form (zero without mismatch, proportional to the payload error), and
// against the closed loop it sizes: a PUMA 560 run whose model misses the
// payload by 0.85 kg touches a hard stop at the campaign's old margin
// (0.02 rad), stays off them at the estimate's margin, and the error the
// plant's record shows is within the estimate.
#include <algorithm>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "armguard/cli/chain_mismatch_estimate.h"
#include "armguard/cli/chain_run.h"
#include "armguard/cli/chain_scenario.h"

namespace armguard::cli {
namespace {

// Run 648 of the PUMA campaign of cli/scenarios/puma560_campaign.yaml, seed
// 1, with the model's payload drawn apart (last session's measurement):
// the arm carries 1.355 kg, the controller's model 0.507 kg.
ChainScenario MismatchedPuma(double margin) {
  return ParseChainScenarioText(
      "chain: {preset: puma560, payload: 1.35455}\n"
      "reference: {type: sinusoid, offset: [0.265494, 0.131013, -0.457979, -0.895138, 0.108051, "
      "-0.526594], amplitude: [2.30749, 1.56137, 2.2469, 2.02267, 1.81895, 3.08605], frequency: "
      "[0.105807, 0.213251, 0.0497914, 0.219426, 0.359542, 0.148974], phase: [5.40553, 2.47601, "
      "4.90881, 2.49987, 0.463494, 0.437717]}\n"
      "guard: {period: 0.0193117, margin: " +
          std::to_string(margin) +
          ", payload: [0.5, 1.5], torque_reserve: 0.2}\n"
          "controller: {kv: [20, 20, 20, 20, 20, 20], payload: 0.506941}\n"
          "simulation: {duration: 3, plant: analytic}\n",
      "mismatch.yaml");
}

TEST(ChainMismatchEstimate, ZeroWithoutMismatchAndProportionalToThePayloadError) {
  ChainScenario s = ParseChainScenarioText(
      "chain: {preset: puma560, payload: 1}\nguard: {payload: [1, 1]}\ncontroller: {payload: 1}\n",
      "a.yaml");
  const ChainMismatchEstimate none = EstimateChainMismatch(s);
  EXPECT_EQ(none.payload_error, 0.0);
  EXPECT_EQ(none.largest_tracking_error, 0.0);
  ASSERT_EQ(none.tracking_error.size(), 6u);
  s.guard.payload_lower = 0.5;
  s.guard.payload_upper = 1.5;
  const ChainMismatchEstimate half = EstimateChainMismatch(s);
  s.controller_payload = 0.5;
  const ChainMismatchEstimate whole = EstimateChainMismatch(s);
  EXPECT_DOUBLE_EQ(half.payload_error, 0.5);
  EXPECT_DOUBLE_EQ(whole.payload_error, 1.0);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(whole.tracking_error[i], 2.0 * half.tracking_error[i], 1e-15);
    EXPECT_GE(whole.tracking_error[i], 0.0);
  }
  // Stiffer gains, smaller errors: kp = kv^2 / 4.
  s.kv.assign(6, 40.0);
  EXPECT_NEAR(EstimateChainMismatch(s).largest_tracking_error, whole.largest_tracking_error / 4.0,
              1e-15);
  std::printf("puma560, payload [0.5, 1.5] kg, model 0.5 kg, kv 20: largest error %.4f rad\n",
              whole.largest_tracking_error);
}

TEST(ChainMismatchEstimate, ItsMarginKeepsAMismatchedPumaOffTheStopsWhereTheOldOneDidNot) {
  const ChainRunSummary old_margin = RunChainScenario(MismatchedPuma(0.02), {}, {});
  EXPECT_EQ(old_margin.status, RunStatus::kCollision);
  EXPECT_FALSE(old_margin.result.collisions.empty());

  const double estimate = EstimateChainMismatch(MismatchedPuma(0.02)).largest_tracking_error;
  const ChainRunSummary sized = RunChainScenario(MismatchedPuma(estimate), {}, {});
  EXPECT_EQ(sized.status, RunStatus::kSafe);
  EXPECT_TRUE(sized.result.collisions.empty());
  // How far into its margin the plant went: the estimate covers it.
  double deepest = 0.0;
  for (int i = 0; i < 6; ++i) deepest = std::max(deepest, estimate - sized.min_limit_distance[i]);
  std::printf(
      "estimate %.4f rad; old margin: %zu contacts; estimated margin: deepest %.4f rad "
      "into it\n",
      estimate, old_margin.result.collisions.size(), deepest);
  EXPECT_LT(deepest, estimate);
}

TEST(ChainMismatchEstimate, AWarningNamesBothPayloadsTheEstimateAndTheMargin) {
  const std::string warning = ChainMismatchWarning(MismatchedPuma(0.02));
  EXPECT_NE(warning.find("controller.payload = 0.506941 kg"), std::string::npos) << warning;
  EXPECT_NE(warning.find("chain.payload = 1.35455 kg"), std::string::npos) << warning;
  EXPECT_NE(warning.find("(joint 3)"), std::string::npos) << warning;
  EXPECT_NE(warning.find("guard.margin = 0.02 rad"), std::string::npos) << warning;
  // The estimate for this run's own error (0.85 kg, not the interval's).
  EXPECT_EQ(ChainMismatchWarning(MismatchedPuma(0.05)), "");
  ChainScenario exact = MismatchedPuma(0.02);
  exact.controller_payload = exact.chain.payload;
  EXPECT_EQ(ChainMismatchWarning(exact), "");
}

}  // namespace
}  // namespace armguard::cli
