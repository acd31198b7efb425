// The guard at the servo rate (issue 15 part 4): at T = 1 ms the paper's
// runs, whose guard plans with the whole torque limit (torque_reserve 0),
// must stay safe with an honest torque verdict. The feedback term of the
// computed-torque controller on the tracking error the integrator and the
// sampled loop leave adds to a plan that sits on the limit; the default
// feedback reserve (GuardSettings::feedback_reserve, docs/method.md) covers
// it. The closed loop is the simulation diagram on the analytic plant; the
// torque verdict is the run monitor's, on the commanded torque before any
// saturation. (A second test reproduced the excess without the reserve on
// the high-capacity run; with the search's bisection starting epsilon from
// its verified end, no paper run at T = 1 or 2 ms sits on the limit any
// more, and it was removed: docs/method.md, "The feedback reserve".)

#include <gtest/gtest.h>

#include <cstdio>

#include "armguard/diagrams/paper_scenario.h"
#include "armguard/diagrams/simulation_diagram.h"

namespace armguard::safety {
namespace {

diagrams::RunMetrics RunAtServoRate(multibody::Capacity capacity, double lambda,
                                    double feedback_reserve) {
  diagrams::SimulationOptions options = diagrams::PaperScenarioOptions(capacity, 0.001, lambda);
  options.plant = diagrams::PlantKind::kAnalytic;
  options.guard.feedback_reserve = feedback_reserve;
  return diagrams::RunSimulation(options).metrics;
}

TEST(ServoRate, ThePaperRunsAreSafeWithTheDefaultReserve) {
  for (multibody::Capacity capacity : {multibody::Capacity::kHigh, multibody::Capacity::kLow}) {
    for (double lambda : {0.0, 0.5}) {
      const diagrams::RunMetrics m = RunAtServoRate(capacity, lambda, kDefaultFeedbackReserve);
      std::printf(
          "%s lambda %.1f: max torque ratio %.8f %.8f, min distance %.6f %.6f rad, "
          "TRACK %ld LIMIT %ld BRAKE %ld\n",
          capacity == multibody::Capacity::kHigh ? "high" : "low", lambda, m.max_torque_ratio[0],
          m.max_torque_ratio[1], std::min(m.min_distance_lower[0], m.min_distance_upper[0]),
          std::min(m.min_distance_lower[1], m.min_distance_upper[1]), m.mode_samples[0],
          m.mode_samples[1], m.mode_samples[2]);
      EXPECT_FALSE(m.non_finite);
      EXPECT_EQ(m.torque_excess_steps, 0);
      for (int i = 0; i < 2; ++i) {
        EXPECT_LE(m.max_torque_ratio[i], 1.0) << "joint " << i;
        // Inside the mechanical limits (the margin is 1 mrad).
        EXPECT_GT(m.min_distance_lower[i], 0.0) << "joint " << i;
        EXPECT_GT(m.min_distance_upper[i], 0.0) << "joint " << i;
      }
      // The guard did intervene (the reference leaves the allowed region).
      EXPECT_GT(m.mode_samples[1] + m.mode_samples[2], 0);
      EXPECT_EQ(m.guard_fault_samples, 0);
    }
  }
}

}  // namespace
}  // namespace armguard::safety
