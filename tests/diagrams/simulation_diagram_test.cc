// The simulation diagram's wiring, its log and metrics, and the guard-off
// run of the paper's scenario (which must collide).
#include "armguard/diagrams/simulation_diagram.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "armguard/diagrams/controller_diagram.h"
#include "armguard/multibody/arm_presets.h"
#include "armguard/systems/primitives/reference_trajectories.h"
#include "armguard/systems/primitives/sinusoid_trajectory.h"

namespace armguard::diagrams {
namespace {

using multibody::Capacity;

SimulationOptions PaperOptions(Capacity capacity, PlantKind plant) {
  SimulationOptions options;
  options.arm = multibody::PaperArmParameters();
  options.limits = multibody::PaperArmLimits(capacity);
  options.plant = plant;
  options.duration = 4.0;
  return options;
}

TEST(ControllerDiagramTest, ExportsThePortsTheHardwareDiagramUses) {
  ControllerDiagramOptions options;
  options.arm = multibody::PaperArmParameters();
  options.limits = multibody::PaperArmLimits(Capacity::kHigh);
  options.guard_enabled = false;
  const auto controller = MakeControllerDiagram(options);
  EXPECT_EQ(controller->get_name(), "controller");
  EXPECT_EQ(controller->GetInputPort("reference").size(), 6);
  EXPECT_EQ(controller->GetInputPort("reference_preview").size(), 6);
  EXPECT_EQ(controller->GetInputPort("measured").size(), 4);
  EXPECT_EQ(controller->GetOutputPort("torque").size(), 2);
  EXPECT_EQ(controller->GetOutputPort("desired").size(), 6);
  EXPECT_EQ(controller->GetOutputPort("mode").size(), 1);
  EXPECT_EQ(controller->GetOutputPort("statistics").size(), ControllerStatisticsSize());
  // Guard off: the desired output is the reference, mode OFF.
  auto context = controller->CreateDefaultContext();
  Eigen::VectorXd reference(6), measured(4);
  reference << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  measured << 0.1, 0.2, 0.3, 0.4;
  context->FixInputPort(controller->GetInputPort("reference").get_index(), reference);
  context->FixInputPort(controller->GetInputPort("reference_preview").get_index(), reference);
  context->FixInputPort(controller->GetInputPort("measured").get_index(), measured);
  EXPECT_EQ(controller->EvalOutput(*context, controller->GetOutputPort("desired")), reference);
  EXPECT_EQ(controller->EvalOutput(*context, controller->GetOutputPort("mode"))[0], 3.0);
  EXPECT_TRUE(controller->EvalOutput(*context, controller->GetOutputPort("torque")).allFinite());
}

TEST(SimulationDiagramTest, RejectsBadOptionsNamingTheField) {
  SimulationOptions options = PaperOptions(Capacity::kHigh, PlantKind::kAnalytic);
  options.duration = -1.0;
  try {
    Validate(options);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("duration = -1"), std::string::npos) << error.what();
  }
  options = PaperOptions(Capacity::kHigh, PlantKind::kAnalytic);
  options.reference = std::make_shared<systems::SinusoidTrajectory>(
      std::vector<systems::SinusoidComponent>{{0.0, 1.0, 1.0, 0.0}});
  EXPECT_THROW(Validate(options), std::invalid_argument);
  EXPECT_EQ(PlantKindFromString("simbody"), PlantKind::kSimbody);
  EXPECT_EQ(std::string(ToString(PlantKind::kAnalytic)), "analytic");
  EXPECT_THROW(PlantKindFromString("ode45"), std::invalid_argument);
}

// A reference well inside the limits: the guard-off loop tracks it, the log
// has the documented columns and streams to CSV, and the metrics agree with
// the log.
TEST(SimulationDiagramTest, LogAndMetricsOfAnEasyRun) {
  SimulationOptions options = PaperOptions(Capacity::kHigh, PlantKind::kAnalytic);
  options.guard_enabled = false;
  options.duration = 2.0;
  options.reference = std::make_shared<systems::SinusoidTrajectory>(
      std::vector<systems::SinusoidComponent>{{0.2, 0.5, 0.5, 0.0}, {-0.3, 0.4, 0.7, 1.0}});
  const std::string csv =
      (std::filesystem::temp_directory_path() / "armguard_simulation_diagram_test.csv").string();
  options.csv_path = csv;
  const SimulationResult result = RunSimulation(options);
  EXPECT_TRUE(result.collisions.empty());
  const RunMetrics& m = result.metrics;
  EXPECT_FALSE(m.non_finite);
  EXPECT_EQ(m.torque_excess_steps, 0);
  EXPECT_EQ(m.steps, result.log.num_samples());
  // One check at the start, one after every integrator step, and between
  // steps at most the default check interval (1 ms) apart, on the
  // integrator's interpolant: the steps are far longer.
  EXPECT_GT(m.steps, result.simulator.steps + 1);
  EXPECT_LT(result.simulator.steps, 1000);
  EXPECT_GE(m.steps, 2000);
  double largest_gap = 0.0;
  for (std::size_t k = 1; k < result.log.times.size(); ++k) {
    largest_gap = std::max(largest_gap, result.log.times[k] - result.log.times[k - 1]);
  }
  EXPECT_LE(largest_gap, options.check_interval * (1.0 + 1e-12));
  // On the reference from the start with an exact model.
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(m.rms_tracking_error[i], 1e-6);
    EXPECT_TRUE(std::isnan(m.departure_time[i]));
    EXPECT_TRUE(std::isnan(m.back_on_reference_time[i]));
    EXPECT_NEAR(m.time_reference_inside[i], 2.0, 1e-12);
    EXPECT_GT(m.min_distance_lower[i], 0.0);
    EXPECT_GT(m.min_distance_upper[i], 0.0);
  }
  EXPECT_NEAR(m.mode_time[3], 2.0, 1e-12);
  // Total variation: at least the reference's (0.5 Hz: 2 amplitude swings
  // of 2 pi f A each way).
  EXPECT_GT(m.velocity_total_variation[0], 3.0 * 2.0 * std::numbers::pi * 0.5 * 0.5);
  // The log's columns and the CSV file.
  ASSERT_EQ(result.log.width, 15);
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,q1,q2,v1,v2,qd1,qd2,qr1,qr2,vr1,vr2,ar1,ar2,tau1,tau2,mode");
  int rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, result.log.num_samples());
  // Metrics against the log: min distance, max torque ratio.
  const multibody::ArmLimits& limits = options.limits;
  double min_upper = 1e9, max_ratio = 0.0;
  for (int k = 0; k < result.log.num_samples(); ++k) {
    min_upper = std::min(min_upper, limits.position_upper[0] - result.log.value(k, 0));
    max_ratio = std::max(max_ratio, std::abs(result.log.value(k, 12)) / limits.torque[0]);
    // Guard off: the guarded reference is the raw reference.
    EXPECT_EQ(result.log.value(k, 4), result.log.value(k, 6));
    EXPECT_EQ(result.log.value(k, 14), 3.0);
  }
  EXPECT_DOUBLE_EQ(m.min_distance_upper[0], min_upper);
  EXPECT_DOUBLE_EQ(m.max_torque_ratio[0], max_ratio);
  std::filesystem::remove(csv);
}

// Guard off, the paper's scenario collides (both capacities; Simbody for
// the high one), with commanded torques several times the limits at the
// 1.6 s kink (docs/method.md section 6).
TEST(SimulationDiagramTest, PaperScenarioWithoutGuardCollides) {
  for (Capacity capacity : {Capacity::kHigh, Capacity::kLow}) {
    SimulationOptions options = PaperOptions(
        capacity, capacity == Capacity::kHigh ? PlantKind::kSimbody : PlantKind::kAnalytic);
    options.guard_enabled = false;
    const SimulationResult result = RunSimulation(options);
    ASSERT_FALSE(result.collisions.empty());
    bool joint_collided[2] = {false, false};
    for (const multibody::CollisionEvent& collision : result.collisions) {
      EXPECT_EQ(collision.limit, multibody::JointLimitSide::kUpper);
      joint_collided[collision.joint] = true;
    }
    EXPECT_TRUE(joint_collided[0]);
    EXPECT_TRUE(joint_collided[1]);
    EXPECT_LT(result.metrics.min_distance_upper[0], 0.0);
    EXPECT_LT(result.metrics.min_distance_upper[1], 0.0);
    EXPECT_GT(std::max(result.metrics.max_torque_ratio[0], result.metrics.max_torque_ratio[1]),
              1.0);
    EXPECT_GT(result.metrics.torque_excess_steps, 0);
    EXPECT_FALSE(result.metrics.non_finite);
  }
}

}  // namespace
}  // namespace armguard::diagrams
