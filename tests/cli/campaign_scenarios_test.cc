// The campaign's scenario generator: every draw is a valid, replayable
// scenario that depends only on (base, seed, index), starts at rest inside
// the limits, has a reference that leaves the allowed region, and covers
// both planes and payload mismatch (issue 5).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "armguard/cli/campaign_scenario.h"
#include "armguard/cli/run_scenario.h"
#include "armguard/cli/scenario_parser.h"

namespace armguard::cli {
namespace {

TEST(CampaignScenarios, DrawsAreValidDeterministicAndVaried) {
  const Scenario base = DefaultCampaignBase();
  int vertical = 0, mismatch = 0;
  int types[3] = {0, 0, 0};
  const int count = 3000;
  for (int index = 0; index < count; ++index) {
    SCOPED_TRACE(index);
    std::string kind;
    const Scenario s = CampaignScenario(base, 77, index, &kind);
    ASSERT_NO_THROW(ValidateScenario(s));
    ASSERT_NO_THROW(ValidateForRun(s));
    // Replayable: the same draw again, and its file reads back to it.
    EXPECT_EQ(ScenarioToYaml(CampaignScenario(base, 77, index)), ScenarioToYaml(s));
    EXPECT_EQ(ScenarioToYaml(ParseScenarioText(ScenarioToYaml(s), "run.yaml")), ScenarioToYaml(s));
    // What the base fixes stays.
    EXPECT_EQ(s.simulation.duration, base.simulation.duration);
    EXPECT_EQ(s.simulation.plant, base.simulation.plant);
    if (s.guard.payload_lower < s.guard.payload_upper) {
      EXPECT_GE(s.guard.margin, std::max(base.guard.margin, kMismatchMargin));
      EXPECT_LE(s.guard.margin, std::max(base.guard.margin, 4 * kMismatchMargin));
      // The interval fits the margin: the error it can cause, as the
      // campaign assumes it, is at most half the margin.
      const MismatchEstimate estimate = EstimateMismatch(s);
      EXPECT_LE(kMismatchErrorFraction * estimate.tracking_error, 0.5 * s.guard.margin * 1.001);
      for (double fraction : estimate.torque_fraction) {
        EXPECT_LE(kMismatchTorqueFraction * fraction, 0.5 * s.guard.torque_reserve * 1.001);
      }
      EXPECT_EQ(s.guard.torque_reserve,
                std::max(base.guard.torque_reserve, kMismatchTorqueReserve));
      EXPECT_LE(s.controller.kp[0], s.controller.kv[0] * s.controller.kv[0] / 4.0);
    } else {
      EXPECT_EQ(s.guard.margin, base.guard.margin);
      EXPECT_EQ(s.guard.torque_reserve, base.guard.torque_reserve);
      EXPECT_EQ(s.controller.kp[1], s.controller.kv[1] * s.controller.kv[1] / 4.0);
    }
    EXPECT_EQ(s.guard.enabled, base.guard.enabled);

    ++types[static_cast<int>(s.reference.type)];
    vertical += s.arm.gravity > 0;
    mismatch += s.guard.payload_lower != s.guard.payload_upper;
    EXPECT_EQ(kind.find("mismatch") != std::string::npos,
              s.guard.payload_lower != s.guard.payload_upper);
    // The true payload lies in the guard's interval; so does the controller's.
    EXPECT_GE(s.arm.payload, s.guard.payload_lower);
    EXPECT_LE(s.arm.payload, s.guard.payload_upper);
    EXPECT_GE(s.controller.payload, s.guard.payload_lower);
    EXPECT_LE(s.controller.payload, s.guard.payload_upper);
    EXPECT_GE(s.guard.period, 0.005);
    EXPECT_LE(s.guard.period, 0.2);

    // At rest, inside the limits, at t = 0.
    const JointState start = InitialState(s);
    for (int i = 0; i < 2; ++i) {
      EXPECT_GT(start.q[i], s.limits.position_lower[i]);
      EXPECT_LT(start.q[i], s.limits.position_upper[i]);
      EXPECT_LT(std::abs(start.v[i]), 1e-12);
    }
    // The reference leaves the allowed region at some point of the run.
    bool leaves = false;
    for (double t = 0; t <= s.simulation.duration && !leaves; t += 0.005) {
      const JointState at = EvaluateReference(s.reference, t);
      for (int i = 0; i < 2; ++i) {
        leaves =
            leaves || at.q[i] < s.limits.position_lower[i] || at.q[i] > s.limits.position_upper[i];
      }
    }
    // Random knots may stay inside by chance; every other shape must leave.
    if (kind.find("knots") == std::string::npos) {
      EXPECT_TRUE(leaves) << kind;
    }

    // In a vertical plane the arm can hold itself anywhere with the torque
    // the guard plans with: the worst gravity torque with the heaviest
    // payload, times 1.3, is below each limit.
    const auto& a = s.arm;
    const double heaviest = s.guard.payload_upper;
    const double m2c2 = a.links[1].mass * a.links[1].com + heaviest * a.links[1].length;
    const double g1 = a.gravity * (a.links[0].mass * a.links[0].com +
                                   (a.links[1].mass + heaviest) * a.links[0].length + m2c2);
    EXPECT_GE(s.limits.torque[0], 1.3 * g1 * (1 - 1e-6));
    EXPECT_GE(s.limits.torque[1], 1.3 * a.gravity * m2c2 * (1 - 1e-6));
  }
  // Both planes, all reference types and payload mismatch, in fair shares.
  EXPECT_GT(vertical, count / 3);
  EXPECT_LT(vertical, 2 * count / 3);
  EXPECT_GT(mismatch, count / 3);
  EXPECT_EQ(types[static_cast<int>(ReferenceType::kPaper)], 0);
  EXPECT_GT(types[static_cast<int>(ReferenceType::kSinusoid)], count / 8);
  EXPECT_GT(types[static_cast<int>(ReferenceType::kKnots)], count / 2);
}

TEST(CampaignScenarios, SeedAndIndexBothMatter) {
  const Scenario base = DefaultCampaignBase();
  const std::string a = ScenarioToYaml(CampaignScenario(base, 1, 0));
  EXPECT_NE(a, ScenarioToYaml(CampaignScenario(base, 2, 0)));
  EXPECT_NE(a, ScenarioToYaml(CampaignScenario(base, 1, 1)));
  EXPECT_NE(ScenarioToYaml(CampaignScenario(base, 0, 1)),
            ScenarioToYaml(CampaignScenario(base, 1, 0)));
}

TEST(CampaignScenarios, BaseSettingsAreKept) {
  Scenario base = DefaultCampaignBase();
  base.simulation.duration = 1.25;
  base.simulation.integrator = systems::IntegratorKind::kArkodeDormandPrince;
  base.guard.lambda = 0.3;
  base.guard.check_method = safety::CheckMethod::kPaperBox;
  base.guard.torque_reserve = 0.1;
  base.controller.kv = {14, 18};
  for (int index = 0; index < 50; ++index) {
    const Scenario s = CampaignScenario(base, 5, index);
    EXPECT_EQ(s.simulation.duration, 1.25);
    EXPECT_EQ(s.simulation.integrator, systems::IntegratorKind::kArkodeDormandPrince);
    EXPECT_EQ(s.guard.lambda, 0.3);
    EXPECT_EQ(s.guard.check_method, safety::CheckMethod::kPaperBox);
    EXPECT_EQ(s.guard.torque_reserve, 0.1);
    EXPECT_EQ(s.controller.kv[0], 14);
    EXPECT_EQ(s.controller.kv[1], 18);
  }
}

}  // namespace
}  // namespace armguard::cli
