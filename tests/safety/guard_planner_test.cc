// The guard with a planner thread one period ahead (guard_planner.h): the
// same plans as the synchronous guard, bit for bit, when every plan is in
// time; and, with a planner slowed down on purpose, late samples that follow
// the verified stop (re-checked densely) and are counted, after which the
// guard returns to its reference.

#include "armguard/systems/safety/guard_planner.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/diagram.h"
#include "armguard/systems/framework/diagram_builder.h"
#include "armguard/systems/primitives/reference_trajectories.h"
#include "armguard/systems/primitives/trajectory_source.h"
#include "armguard/systems/safety/guard_state_vector.h"
#include "armguard/systems/safety/interval_guard.h"
#include "armguard/testing/paper_arm.h"
#include "armguard/tests/safety/segment_oracle.h"

namespace armguard::safety {
namespace {

using test::V2;

struct GuardOnly {
  std::unique_ptr<systems::Diagram> diagram;
  const IntervalGuard* guard = nullptr;
};

// The paper's reference into one guard, synchronous or with a planner.
GuardOnly MakeGuardOnly(const GuardSettings& settings, const GuardExecution& execution) {
  systems::DiagramBuilder builder;
  auto reference = std::make_shared<systems::PiecewisePolynomial>(systems::MakePaperReference());
  auto* source =
      builder.AddNamedSystem<systems::TrajectorySource>("reference", reference, settings.period);
  auto* guard = builder.AddNamedSystem<IntervalGuard>("guard", test::PaperArm(), settings,
                                                      V2{-0.5, 0.4}, V2{2.0, 1.4}, execution);
  builder.Connect(source->get_stacked_output(), guard->get_reference_input_port());
  builder.Connect(source->get_preview_output(), guard->get_reference_preview_input_port());
  if (execution.scheduling != GuardScheduling::kAtSample) {
    builder.Connect(source->get_far_preview_output(),
                    guard->get_reference_far_preview_input_port());
  }
  builder.ExportOutput(guard->get_desired_output_port(), "desired");
  GuardOnly result;
  result.guard = guard;
  result.diagram = builder.Build("guard_only");
  return result;
}

// The committed state after each sample: the packed state vector with the
// sample's wall time zeroed (the only field that may differ).
std::vector<Eigen::VectorXd> CommittedStates(const GuardOnly& g, int samples) {
  systems::Simulator simulator(*g.diagram);
  const double period = g.guard->period();
  std::vector<Eigen::VectorXd> states;
  for (int k = 0; k < samples; ++k) {
    simulator.AdvanceTo((k + 0.5) * period);
    const systems::Context& context =
        g.diagram->GetSubsystemContext(*g.guard, simulator.get_context());
    GuardState state;
    GuardStatistics statistics;
    g.guard->GetGuardState(context, &state, &statistics);
    statistics.microseconds = 0.0;
    Eigen::VectorXd x(kGuardStateVectorSize);
    PackGuardState(state, statistics, x.data());
    states.push_back(x);
  }
  return states;
}

TEST(GuardPlanner, ThePlannerThreadCommitsThePlansOfTheLoopBitForBit) {
  for (double period : {0.01, 0.2}) {
    for (test::Capacity capacity : {test::kHighCapacity, test::kLowCapacity}) {
      GuardSettings settings = test::PaperSettings(capacity, period);
      settings.lambda = 0.5;
      const int samples = static_cast<int>(std::lround(4.0 / period));
      GuardExecution in_loop;
      in_loop.scheduling = GuardScheduling::kOneAhead;
      const auto synchronous = CommittedStates(MakeGuardOnly(settings, in_loop), samples);
      GuardExecution execution;
      execution.scheduling = GuardScheduling::kPlannerThread;
      execution.wait_for_plan_seconds = 5.0;  // a simulation: every plan in time
      const GuardOnly planned = MakeGuardOnly(settings, execution);
      const auto pipelined = CommittedStates(planned, samples);
      ASSERT_EQ(pipelined.size(), synchronous.size());
      int limit_samples = 0;
      for (std::size_t k = 0; k < synchronous.size(); ++k) {
        GuardState state;
        GuardStatistics statistics;
        UnpackGuardState(synchronous[k].data(), &state, &statistics);
        limit_samples += state.mode == GuardMode::kLimit;
        for (int i = 0; i < kGuardStateVectorSize; ++i) {
          ASSERT_EQ(pipelined[k][i], synchronous[k][i])
              << "T = " << period << ", sample " << k << ", state field " << i;
        }
      }
      EXPECT_GT(limit_samples, 0) << "the run must exercise the search";
    }
  }
}

// Planning one period ahead reads the reference at t + T and t + 2T one
// period early: the same instants up to the rounding of their sum, so the
// same plans up to round-off.
TEST(GuardPlanner, PlanningAheadCommitsTheGuardsPlansUpToRoundOff) {
  for (double period : {0.01, 0.2}) {
    GuardSettings settings = test::PaperSettings(test::kHighCapacity, period);
    settings.lambda = 0.5;
    const int samples = static_cast<int>(std::lround(4.0 / period));
    const auto at_sample = CommittedStates(MakeGuardOnly(settings, {}), samples);
    GuardExecution ahead;
    ahead.scheduling = GuardScheduling::kOneAhead;
    const auto one_ahead = CommittedStates(MakeGuardOnly(settings, ahead), samples);
    double worst = 0.0;
    for (std::size_t k = 0; k < at_sample.size(); ++k) {
      GuardState a, b;
      GuardStatistics sa, sb;
      UnpackGuardState(at_sample[k].data(), &a, &sa);
      UnpackGuardState(one_ahead[k].data(), &b, &sb);
      ASSERT_EQ(a.mode, b.mode) << "T = " << period << ", sample " << k;
      for (int i = 0; i < 2; ++i) {
        worst = std::max({worst, std::abs(a.q[i] - b.q[i]), std::abs(a.v[i] - b.v[i])});
      }
    }
    EXPECT_LT(worst, 1e-9) << "T = " << period;
  }
}

TEST(GuardPlanner, ALatePlanFollowsTheVerifiedStopAndIsCounted) {
  const GuardSettings settings = test::PaperSettings(test::kHighCapacity, 0.01);
  // The plan of one sample in mid-motion (t = 0.6 s, the arm at about 2 rad/s
  // towards the limits) takes 1 s; an update waits at most 0.2 s (the
  // other plans take well under 1 ms).
  constexpr double kSlowSample = 0.6;
  GuardExecution execution;
  execution.scheduling = GuardScheduling::kPlannerThread;
  execution.wait_for_plan_seconds = 0.2;
  execution.before_sample = [](double sample_time) {
    if (std::abs(sample_time - kSlowSample) < 1e-6) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    }
  };
  const GuardOnly g = MakeGuardOnly(settings, execution);
  systems::Simulator simulator(*g.diagram);
  const double period = settings.period;
  int late_brakes = 0;
  bool tracked_after = false;
  V2 last_q{}, last_v{};
  for (int k = 0; k < 400; ++k) {
    simulator.AdvanceTo((k + 0.5) * period);
    const systems::Context& context =
        g.diagram->GetSubsystemContext(*g.guard, simulator.get_context());
    GuardState state;
    GuardStatistics statistics;
    g.guard->GetGuardState(context, &state, &statistics);
    ASSERT_EQ(statistics.fault, kFaultNone) << k;
    // Continuous across every sample, late ones included.
    if (k > 0) {
      for (int i = 0; i < 2; ++i) {
        ASSERT_EQ(state.segment.q0[i], last_q[i]) << k;
        ASSERT_EQ(state.segment.v0[i], last_v[i]) << k;
      }
    }
    last_q = state.q;
    last_v = state.v;
    // Every committed segment, late or not, re-checked densely.
    const double payloads[1] = {0.0};
    const test::SegmentReport report =
        test::DenseSegmentCheck(g.guard->model(), state.segment, payloads, 1, 50);
    ASSERT_LE(report.torque_ratio, 1.0 + 1e-9) << k;
    ASSERT_LE(report.position_excess, 1e-9) << k;
    ASSERT_LE(report.speed_ratio, 1.0 + 1e-9) << k;
    const double t = k * period;
    if (t >= kSlowSample - 1e-9 && t < kSlowSample + 0.1) {
      // While the slow plan is under way the loop does not wait for it.
      if (state.mode == GuardMode::kBrake) ++late_brakes;
    }
    if (t > kSlowSample + 0.5 && state.mode == GuardMode::kTrack) tracked_after = true;
  }
  const PlannerStatistics planner = g.guard->GetPlannerStatistics(
      g.diagram->GetSubsystemContext(*g.guard, simulator.get_context()));
  // The slow sample and the ones whose jobs could not be submitted while it
  // ran (1 s at 0.2 s per update: about 5) are late.
  EXPECT_GE(planner.late_samples, 2);
  EXPECT_LE(planner.late_samples, 8);
  EXPECT_EQ(late_brakes, planner.late_samples);
  EXPECT_GE(planner.busy_at_submit, 1);
  EXPECT_GE(planner.max_consecutive_late, 2);
  // The injected slow plan took 1 s, and planning time counts from submission.
  EXPECT_GE(planner.max_planning_seconds, 1.0);
  EXPECT_TRUE(tracked_after) << "the guard must return to its reference after the late plans";
}

TEST(GuardPlanner, EachContextHasItsOwnPlannerAndAStopRequestReplans) {
  const GuardSettings settings = test::PaperSettings(test::kHighCapacity, 0.01);
  GuardExecution execution;
  execution.scheduling = GuardScheduling::kPlannerThread;
  execution.wait_for_plan_seconds = 5.0;
  const GuardOnly g = MakeGuardOnly(settings, execution);
  systems::Simulator simulator(*g.diagram);
  simulator.AdvanceTo(0.305);
  systems::Context& context =
      g.diagram->GetMutableSubsystemContext(*g.guard, &simulator.get_mutable_context());
  g.guard->RequestStop(&context, 0.1);
  simulator.AdvanceTo(2.0);
  GuardState state;
  GuardStatistics statistics;
  g.guard->GetGuardState(g.diagram->GetSubsystemContext(*g.guard, simulator.get_context()), &state,
                         &statistics);
  EXPECT_TRUE(state.stopping);
  EXPECT_LT(std::abs(state.v[0]) + std::abs(state.v[1]), 1e-4) << "at rest after the stop";
  const PlannerStatistics planner = g.guard->GetPlannerStatistics(
      g.diagram->GetSubsystemContext(*g.guard, simulator.get_context()));
  EXPECT_EQ(planner.late_samples, 0);
  // A second Context of the same diagram plans independently.
  systems::Simulator other(*g.diagram);
  other.AdvanceTo(0.105);
  const PlannerStatistics fresh =
      g.guard->GetPlannerStatistics(g.diagram->GetSubsystemContext(*g.guard, other.get_context()));
  EXPECT_EQ(fresh.samples_taken, 10);
}

}  // namespace
}  // namespace armguard::safety
