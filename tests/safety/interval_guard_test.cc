// IntervalGuard, the LeafSystem shell: ports, state layout, and the paper's
// scenario run through the Simulator from a trajectory source (the guard
// alone; the closed loop is the diagrams' business).

#include "armguard/systems/safety/interval_guard.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/diagram.h"
#include "armguard/systems/framework/diagram_builder.h"
#include "armguard/systems/primitives/reference_trajectories.h"
#include "armguard/systems/primitives/trajectory_source.h"
#include "armguard/testing/paper_arm.h"
#include "armguard/tests/safety/segment_oracle.h"

namespace armguard::safety {
namespace {

using test::V2;

TEST(IntervalGuard, PortsAndFeedthrough) {
  const IntervalGuard guard(test::PaperArm(), test::PaperSettings(test::kHighCapacity));
  ASSERT_EQ(guard.num_input_ports(), 2);
  ASSERT_EQ(guard.num_output_ports(), 3);
  EXPECT_EQ(guard.GetInputPort("reference").size(), 6);
  EXPECT_EQ(guard.GetInputPort("reference_preview").size(), 6);
  EXPECT_EQ(guard.GetOutputPort("desired").size(), 6);
  EXPECT_EQ(guard.GetOutputPort("mode").size(), 1);
  EXPECT_EQ(guard.GetOutputPort("statistics").size(), IntervalGuard::kStatisticsSize);
  for (int input = 0; input < 2; ++input) {
    for (int output = 0; output < 3; ++output) {
      EXPECT_FALSE(guard.HasDirectFeedthrough(input, output));
    }
  }
  EXPECT_EQ(guard.num_discrete_states(), kGuardStateVectorSize);
  ASSERT_EQ(guard.periodic_events().size(), 1u);
  EXPECT_EQ(guard.periodic_events()[0].period, 0.01);
}

TEST(IntervalGuard, BadSettingsAreRejectedByName) {
  GuardSettings settings = test::PaperSettings(test::kHighCapacity);
  settings.lambda = -1.0;
  try {
    IntervalGuard guard(test::PaperArm(), settings);
    ADD_FAILURE() << "accepted lambda = -1";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("lambda"), std::string::npos);
  }
}

TEST(IntervalGuard, StateVectorRoundTripsAndSetsTheCommittedState) {
  const IntervalGuard guard(test::PaperArm(), test::PaperSettings(test::kHighCapacity), {0.1, 0.2},
                            {0.3, -0.4});
  auto context = guard.CreateDefaultContext();
  GuardState state;
  GuardStatistics statistics;
  guard.GetGuardState(*context, &state, &statistics);
  EXPECT_EQ(state.q[0], 0.1);
  EXPECT_EQ(state.v[1], -0.4);
  // Before the first sample "desired" holds the initial state.
  const Eigen::VectorXd& desired = guard.EvalOutput(*context, 0);
  EXPECT_NEAR(desired[0], 0.1, 1e-15);
  EXPECT_NEAR(desired[3], -0.4, 1e-15);
  EXPECT_NEAR(desired[4], 0.0, 1e-12);
  guard.SetCommittedState(context.get(), {-0.5, 0.4}, {2.0, 1.4}, 0.0);
  guard.GetGuardState(*context, &state, &statistics);
  EXPECT_EQ(state.q[0], -0.5);
  EXPECT_EQ(state.v[0], 2.0);
  // A full round trip of a state with every field set.
  state.segment.kind = SegmentKind::kStop;
  state.segment.stop.direction = {1, -1};
  state.segment.stop.gain = {3.5, 0.25};
  state.segment.stop_elapsed = 0.125;
  state.mode = GuardMode::kBrake;
  state.join_periods = 7;
  state.has_previous_acceleration = true;
  state.previous_acceleration = {-1.5, 2.5};
  statistics.boxes_evaluated = 17;
  statistics.torque_enclosures = 123456789;
  statistics.fault = kFaultNonFiniteReference | kFaultStateOutOfLimits;
  statistics.objective_gap = 1.25e-3;
  double x[kGuardStateVectorSize];
  PackGuardState(state, statistics, x);
  GuardState back;
  GuardStatistics back_statistics;
  UnpackGuardState(x, &back, &back_statistics);
  EXPECT_EQ(back.segment.kind, SegmentKind::kStop);
  EXPECT_EQ(back.segment.stop.direction[1], -1);
  EXPECT_EQ(back.segment.stop.gain[1], 0.25);
  EXPECT_EQ(back.segment.stop_elapsed, 0.125);
  EXPECT_EQ(back.mode, GuardMode::kBrake);
  EXPECT_EQ(back.join_periods, 7);
  EXPECT_TRUE(back.has_previous_acceleration);
  EXPECT_EQ(back.previous_acceleration[1], 2.5);
  EXPECT_EQ(back_statistics.boxes_evaluated, 17);
  EXPECT_EQ(back_statistics.torque_enclosures, 123456789);
  EXPECT_EQ(back_statistics.fault, statistics.fault);
  EXPECT_EQ(back_statistics.objective_gap, 1.25e-3);
  // The outputs' partial reads see the same segment and mode.
  state.segment.start_time = 0.75;
  state.segment.q1 = {0.3, -0.2};
  state.segment.stop.target = {2.0, -2.0};
  PackGuardState(state, statistics, x);
  CommittedSegment segment;
  UnpackCommittedSegment(x, &segment);
  UnpackGuardState(x, &back, &back_statistics);
  EXPECT_EQ(segment.kind, SegmentKind::kStop);
  EXPECT_EQ(segment.start_time, 0.75);
  EXPECT_EQ(segment.q1[1], -0.2);
  EXPECT_EQ(segment.stop.target[1], -2.0);
  EXPECT_EQ(segment.stop.gain[0], 3.5);
  EXPECT_EQ(segment.stop_elapsed, 0.125);
  EXPECT_EQ(segment.stop.position[0], back.segment.stop.position[0]);
  EXPECT_EQ(segment.v1[0], back.segment.v1[0]);
  EXPECT_EQ(UnpackGuardMode(x), GuardMode::kBrake);
}

TEST(IntervalGuard, PaperScenarioThroughTheSimulator) {
  for (double period : {0.01, 0.2}) {
    const GuardSettings settings = test::PaperSettings(test::kHighCapacity, period);
    systems::DiagramBuilder builder;
    auto reference = std::make_shared<systems::PiecewisePolynomial>(systems::MakePaperReference());
    auto* source =
        builder.AddNamedSystem<systems::TrajectorySource>("reference", reference, period);
    auto* guard = builder.AddNamedSystem<IntervalGuard>("guard", test::PaperArm(), settings,
                                                        V2{-0.5, 0.4}, V2{2.0, 1.4});
    builder.Connect(source->get_stacked_output(), guard->get_reference_input_port());
    builder.Connect(source->get_preview_output(), guard->get_reference_preview_input_port());
    builder.ExportOutput(guard->get_desired_output_port(), "desired");
    builder.ExportOutput(guard->get_mode_output_port(), "mode");
    builder.ExportOutput(guard->get_statistics_output_port(), "statistics");
    const auto diagram = builder.Build("guard_only");
    systems::Simulator simulator(*diagram);
    simulator.Initialize();
    int counts[3] = {0, 0, 0};
    V2 last_q{}, last_v{};
    const int samples = static_cast<int>(std::lround(4.0 / period));
    for (int k = 0; k < samples; ++k) {
      // Half way through period k: the segment committed at k T.
      simulator.AdvanceTo((k + 0.5) * period);
      const systems::Context& root = simulator.get_context();
      const systems::Context& context = diagram->GetSubsystemContext(*guard, root);
      GuardState state;
      GuardStatistics statistics;
      guard->GetGuardState(context, &state, &statistics);
      ASSERT_NEAR(state.segment.start_time, k * period, 1e-12) << k;
      ASSERT_EQ(statistics.fault, kFaultNone);
      const int mode = static_cast<int>(diagram->EvalOutput(root, 1)[0]);
      ASSERT_EQ(mode, static_cast<int>(state.mode));
      ++counts[mode];
      // "desired" is the committed segment now, and continuous across the
      // sample: this segment starts where the previous one ended.
      const Eigen::VectorXd& desired = diagram->EvalOutput(root, 0);
      V2 q, v, a;
      EvaluateSegment(state.segment, root.get_time(), &q, &v, &a);
      for (int i = 0; i < 2; ++i) {
        EXPECT_EQ(desired[i], q[i]);
        EXPECT_EQ(desired[2 + i], v[i]);
        EXPECT_EQ(desired[4 + i], a[i]);
        if (k > 0) {
          EXPECT_EQ(state.segment.q0[i], last_q[i]) << k;
          EXPECT_EQ(state.segment.v0[i], last_v[i]) << k;
        }
      }
      last_q = state.q;
      last_v = state.v;
      const double payloads[1] = {0.0};
      const test::SegmentReport report =
          test::DenseSegmentCheck(guard->model(), state.segment, payloads, 1, 50);
      ASSERT_LE(report.torque_ratio, 1.0 + 1e-9) << k;
      ASSERT_LE(report.position_excess, 1e-9) << k;
      const Eigen::VectorXd& stats = diagram->EvalOutput(root, 2);
      EXPECT_EQ(stats[IntervalGuard::kBoxesEvaluated], statistics.boxes_evaluated);
      EXPECT_GE(stats[IntervalGuard::kMicroseconds], 0.0);
    }
    EXPECT_GT(counts[0], 0);
    EXPECT_GT(counts[1], 0);
    // Back on the reference at the end (TRACK, one-period join).
    const systems::Context& context = diagram->GetSubsystemContext(*guard, simulator.get_context());
    GuardState state;
    GuardStatistics statistics;
    guard->GetGuardState(context, &state, &statistics);
    EXPECT_EQ(state.mode, GuardMode::kTrack);
    EXPECT_EQ(statistics.join_periods, 1);
  }
}

}  // namespace
}  // namespace armguard::safety
