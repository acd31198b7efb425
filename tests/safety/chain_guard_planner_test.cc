// The N-joint guard with its samples planned one period ahead
// (chain_guard_planner.h): on a planner thread it commits the plans of the
// loop bit for bit when every plan is in time; with a planner slowed down on
// purpose, the late samples follow the verified stop (re-checked densely),
// are counted, and the guard then returns to its reference; a controlled
// stop request brings the arm to rest; an update allocates nothing, the
// planner thread's work included.

#include "armguard/systems/safety/chain_guard_planner.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "armguard/multibody/chain_presets.h"
#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/diagram.h"
#include "armguard/systems/framework/diagram_builder.h"
#include "armguard/systems/primitives/sinusoid_trajectory.h"
#include "armguard/systems/primitives/trajectory_source.h"
#include "armguard/systems/safety/chain_guard_state_vector.h"
#include "armguard/systems/safety/chain_interval_guard.h"
#include "armguard/testing/chain_sinusoid.h"
#include "armguard/tests/common/malloc_counter.h"
#include "armguard/tests/safety/chain_limit_oracle.h"

namespace armguard::safety {
namespace {

using multibody::SerialChain;

struct Case {
  SerialChain chain;
  double payload_lower, payload_upper;
};

// The presets with the payload intervals of the guard's other tests.
std::vector<Case> Presets() {
  return {{multibody::Planar3Chain(), 0.0, 0.5}, {multibody::Puma560Chain(), 0.5, 1.5}};
}

ChainGuardSettings SettingsOf(const Case& c, double period) {
  ChainGuardSettings s;
  s.period = period;
  s.payload_lower = c.payload_lower;
  s.payload_upper = c.payload_upper;
  return s;
}

struct GuardOnly {
  std::unique_ptr<systems::Diagram> diagram;
  const ChainIntervalGuard* guard = nullptr;
};

// testing/chain_sinusoid.h's reference (joints 1-2 leave both limits) into
// one guard starting at rest at the reference's start, pulled inside the
// limits.
GuardOnly MakeGuardOnly(const Case& c, const ChainGuardSettings& settings,
                        const GuardExecution& execution) {
  std::mt19937_64 rng(1315);
  const testing::ChainSinusoid sinusoid = testing::MakeChainSinusoid(c.chain, rng);
  std::vector<systems::SinusoidComponent> components;
  JointVector<double> q0{};
  for (int i = 0; i < c.chain.size(); ++i) {
    components.push_back({sinusoid.centre[i], sinusoid.amplitude[i],
                          sinusoid.omega[i] / (2.0 * M_PI), sinusoid.phase[i]});
    const multibody::ChainJointLimits& l = c.chain.limits[i];
    q0[i] = std::clamp(sinusoid.centre[i] + sinusoid.amplitude[i] * std::sin(sinusoid.phase[i]),
                       l.position_lower + 0.1, l.position_upper - 0.1);
  }
  systems::DiagramBuilder builder;
  auto reference = std::make_shared<systems::SinusoidTrajectory>(components);
  auto* source =
      builder.AddNamedSystem<systems::TrajectorySource>("reference", reference, settings.period);
  auto* guard = builder.AddNamedSystem<ChainIntervalGuard>("guard", c.chain, settings, q0,
                                                           JointVector<double>{}, execution);
  builder.Connect(source->get_stacked_output(), guard->get_reference_input_port());
  builder.Connect(source->get_preview_output(), guard->get_reference_preview_input_port());
  if (guard->plans_ahead()) {
    builder.Connect(source->get_far_preview_output(),
                    guard->get_reference_far_preview_input_port());
  }
  builder.ExportOutput(guard->get_desired_output_port(), "desired");
  GuardOnly result;
  result.guard = guard;
  result.diagram = builder.Build("chain_guard_only");
  return result;
}

ChainGuardState StateOf(const GuardOnly& g, const systems::Simulator& simulator,
                        ChainGuardStatistics* statistics) {
  ChainGuardState state;
  g.guard->GetGuardState(g.diagram->GetSubsystemContext(*g.guard, simulator.get_context()), &state,
                         statistics);
  return state;
}

// The packed guard state after each sample.
std::vector<Eigen::VectorXd> CommittedStates(const GuardOnly& g, int samples) {
  systems::Simulator simulator(*g.diagram);
  const int n = g.guard->model().joints;
  std::vector<Eigen::VectorXd> states;
  for (int k = 0; k < samples; ++k) {
    simulator.AdvanceTo((k + 0.5) * g.guard->period());
    ChainGuardStatistics statistics;
    const ChainGuardState state = StateOf(g, simulator, &statistics);
    Eigen::VectorXd x(ChainGuardStateVectorSize(n));
    PackChainGuardState(n, state, statistics, x.data());
    states.push_back(x);
  }
  return states;
}

TEST(ChainGuardPlanner, ThePlannerThreadCommitsThePlansOfTheLoopBitForBit) {
  for (const Case& c : Presets()) {
    const ChainGuardSettings settings = SettingsOf(c, 0.01);
    const int samples = 300;  // 3 s: joints 1-2 reach their limits and come back
    GuardExecution in_loop;
    in_loop.scheduling = GuardScheduling::kOneAhead;
    const auto synchronous = CommittedStates(MakeGuardOnly(c, settings, in_loop), samples);
    GuardExecution execution;
    execution.scheduling = GuardScheduling::kPlannerThread;
    execution.wait_for_plan_seconds = 5.0;  // a simulation: every plan in time
    const auto pipelined = CommittedStates(MakeGuardOnly(c, settings, execution), samples);
    ASSERT_EQ(pipelined.size(), synchronous.size());
    const int n = c.chain.size();
    int limit_samples = 0, brake_samples = 0;
    for (std::size_t k = 0; k < synchronous.size(); ++k) {
      ChainGuardState state;
      ChainGuardStatistics statistics;
      UnpackChainGuardState(n, synchronous[k].data(), &state, &statistics);
      limit_samples += state.mode == GuardMode::kLimit;
      brake_samples += state.mode == GuardMode::kBrake;
      for (int i = 0; i < ChainGuardStateVectorSize(n); ++i) {
        ASSERT_EQ(pipelined[k][i], synchronous[k][i])
            << c.chain.name << ", sample " << k << ", state field " << i;
      }
    }
    std::printf("%s: %d LIMIT and %d BRAKE of %d samples, identical\n", c.chain.name.c_str(),
                limit_samples, brake_samples, samples);
    EXPECT_GT(limit_samples, 0) << c.chain.name << ": the run must exercise the search";
  }
}

TEST(ChainGuardPlanner, ALatePlanFollowsTheVerifiedStopAndIsCounted) {
  for (const Case& c : Presets()) {
    SCOPED_TRACE(c.chain.name);
    const ChainGuardSettings settings = SettingsOf(c, 0.01);
    // The plan of one sample in mid-motion takes 1 s; an update waits at
    // most 0.2 s for a plan (the others take a few ms at most).
    constexpr double kSlowSample = 0.5;
    GuardExecution execution;
    execution.scheduling = GuardScheduling::kPlannerThread;
    execution.wait_for_plan_seconds = 0.2;
    execution.before_sample = [](double sample_time) {
      if (std::abs(sample_time - kSlowSample) < 1e-6) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1000));
      }
    };
    const GuardOnly g = MakeGuardOnly(c, settings, execution);
    systems::Simulator simulator(*g.diagram);
    LimitOracle oracle{g.guard->model()};
    const int n = c.chain.size();
    const double period = settings.period;
    int late_brakes = 0;
    bool tracked_after = false;
    double speed_at_slow_sample = 0.0;
    JointVector<double> last_q{}, last_v{};
    for (int k = 0; k < 200; ++k) {
      simulator.AdvanceTo((k + 0.5) * period);
      ChainGuardStatistics statistics;
      const ChainGuardState state = StateOf(g, simulator, &statistics);
      ASSERT_EQ(statistics.fault, kFaultNone) << k;
      // Continuous across every sample, late ones included.
      if (k > 0) {
        for (int i = 0; i < n; ++i) {
          ASSERT_EQ(state.segment.q0[i], last_q[i]) << k;
          ASSERT_EQ(state.segment.v0[i], last_v[i]) << k;
        }
      }
      last_q = state.q;
      last_v = state.v;
      // Every committed segment, late or not, within the limits densely.
      const double t = k * period;
      JointVector<double> q{}, v{}, a{};
      for (int s = 0; s <= 20; ++s) {
        EvaluateChainSegment(state.segment, t + period * s / 20.0, &q, &v, &a);
        oracle.Check(q, v, a, "sample " + std::to_string(k) + " s " + std::to_string(s));
      }
      if (t >= kSlowSample - 1e-9 && t < kSlowSample + 0.1) {
        // While the slow plan is under way the loop does not wait for it.
        if (state.mode == GuardMode::kBrake) ++late_brakes;
      }
      if (std::abs(t - kSlowSample) < 1e-9) {
        for (int i = 0; i < n; ++i) speed_at_slow_sample += std::abs(state.segment.v0[i]);
      }
      // After the late samples (at most 8 of them) the guard follows its
      // reference again: back in TRACK.
      if (t > kSlowSample + 0.1 && state.mode == GuardMode::kTrack) tracked_after = true;
    }
    EXPECT_EQ(oracle.violations, 0) << oracle.first;
    // Not vacuous: the arm was moving when the plans came late.
    EXPECT_GT(speed_at_slow_sample, 0.1);
    const PlannerStatistics planner = g.guard->GetPlannerStatistics(
        g.diagram->GetSubsystemContext(*g.guard, simulator.get_context()));
    // The slow sample and the ones whose jobs could not be submitted while
    // it ran (1 s at 0.2 s per update: about 5) are late.
    EXPECT_GE(planner.late_samples, 2);
    EXPECT_LE(planner.late_samples, 8);
    EXPECT_EQ(late_brakes, planner.late_samples);
    EXPECT_GE(planner.busy_at_submit, 1);
    EXPECT_GE(planner.max_consecutive_late, 2);
    // The injected slow plan took 1 s, and planning time counts from submission.
    EXPECT_GE(planner.max_planning_seconds, 1.0);
    EXPECT_TRUE(tracked_after) << "the guard must return to its reference after the late plans";
  }
}

TEST(ChainGuardPlanner, ANewCommittedStateDropsTheJobInFlight) {
  const Case c = Presets()[0];
  GuardExecution execution;
  execution.scheduling = GuardScheduling::kPlannerThread;
  execution.wait_for_plan_seconds = 5.0;
  const GuardOnly g = MakeGuardOnly(c, SettingsOf(c, 0.01), execution);
  systems::Simulator simulator(*g.diagram);
  simulator.AdvanceTo(0.205);
  systems::Context& context =
      g.diagram->GetMutableSubsystemContext(*g.guard, &simulator.get_mutable_context());
  JointVector<double> q{}, v{};
  q[0] = 0.3;
  g.guard->SetCommittedState(&context, q, v, 0.205);
  simulator.AdvanceTo(0.215);
  ChainGuardStatistics statistics;
  const ChainGuardState state = StateOf(g, simulator, &statistics);
  // The sample at 0.21 s planned from the new state, in the update (the
  // job planned from the old one is not taken).
  EXPECT_EQ(state.segment.q0[0], 0.3);
  EXPECT_EQ(state.segment.v0[0], 0.0);
  EXPECT_EQ(g.guard->GetPlannerStatistics(context).late_samples, 0);
}

// A controlled stop requested in mid-motion, with the plans made in the
// update and on the planner thread: the guard stops following its
// reference (which goes on moving), every committed segment keeps the
// limits, and the arm comes to rest, with no fault and no late plan. Both
// schedules commit the same stop.
TEST(ChainGuardPlanner, AStopRequestBringsTheArmToRestInsideTheLimits) {
  for (const Case& c : Presets()) {
    SCOPED_TRACE(c.chain.name);
    const int n = c.chain.size();
    std::vector<JointVector<double>> rest;
    for (const GuardScheduling scheduling :
         {GuardScheduling::kAtSample, GuardScheduling::kPlannerThread}) {
      GuardExecution execution;
      execution.scheduling = scheduling;
      execution.wait_for_plan_seconds = 5.0;
      const GuardOnly g = MakeGuardOnly(c, SettingsOf(c, 0.01), execution);
      systems::Simulator simulator(*g.diagram);
      LimitOracle oracle{g.guard->model()};
      simulator.AdvanceTo(0.505);
      ChainGuardStatistics statistics;
      const ChainGuardState before = StateOf(g, simulator, &statistics);
      double speed = 0.0;
      for (int i = 0; i < n; ++i) speed += std::abs(before.v[i]);
      ASSERT_GT(speed, 0.1) << "not vacuous: the arm is moving when the stop is asked";
      systems::Context& context =
          g.diagram->GetMutableSubsystemContext(*g.guard, &simulator.get_mutable_context());
      constexpr double kTimeConstant = 0.1;
      g.guard->RequestStop(&context, kTimeConstant);
      EXPECT_THROW(g.guard->RequestStop(&context, 0.0), std::invalid_argument);
      JointVector<double> last_q = before.q, last_v = before.v;
      for (int k = 51; k < 200; ++k) {
        simulator.AdvanceTo((k + 0.5) * 0.01);
        const ChainGuardState state = StateOf(g, simulator, &statistics);
        ASSERT_EQ(statistics.fault, kFaultNone) << k;
        ASSERT_TRUE(state.stopping) << k;
        for (int i = 0; i < n; ++i) {
          ASSERT_EQ(state.segment.q0[i], last_q[i]) << k;
          ASSERT_EQ(state.segment.v0[i], last_v[i]) << k;
        }
        last_q = state.q;
        last_v = state.v;
        JointVector<double> q{}, v{}, a{};
        for (int s = 0; s <= 20; ++s) {
          EvaluateChainSegment(state.segment, (k + s / 20.0) * 0.01, &q, &v, &a);
          oracle.Check(q, v, a, "sample " + std::to_string(k));
        }
      }
      EXPECT_EQ(oracle.violations, 0) << oracle.first;
      // 1.5 s = 15 time constants after the request: v0 (1 + 15) e^-15,
      // under 1e-5 of the speed it had.
      for (int i = 0; i < n; ++i) EXPECT_LT(std::abs(last_v[i]), 1e-4) << "joint " << i + 1;
      EXPECT_EQ(g.guard->GetPlannerStatistics(context).late_samples, 0);
      rest.push_back(last_q);
    }
    // The schedules read the reference at the same instants up to the
    // rounding of the sample times (docs/safety.md), so they stop at the
    // same place up to round-off.
    for (int i = 0; i < n; ++i) EXPECT_NEAR(rest[0][i], rest[1][i], 1e-9) << "joint " << i + 1;
  }
}

TEST(ChainGuardPlanner, AnUpdateDoesNotAllocate) {
  if (!kMallocCounted) GTEST_SKIP() << "AddressSanitizer owns malloc in this build";
  const Case c = Presets()[1];  // the PUMA: LIMIT searches as joints 1-2 reach their limits
  for (const GuardScheduling scheduling :
       {GuardScheduling::kAtSample, GuardScheduling::kOneAhead, GuardScheduling::kPlannerThread}) {
    SCOPED_TRACE("scheduling " + std::to_string(static_cast<int>(scheduling)));
    GuardExecution execution;
    execution.scheduling = scheduling;
    execution.wait_for_plan_seconds = 5.0;  // every sample planned
    const GuardOnly g = MakeGuardOnly(c, SettingsOf(c, 0.01), execution);
    systems::Simulator simulator(*g.diagram);
    simulator.AdvanceTo(0.05);  // warm
    g_mallocs = 0;
    g_malloc_counting = true;
    simulator.AdvanceTo(2.0);
    g_malloc_counting = false;
    EXPECT_EQ(g_mallocs.load(), 0);
    ChainGuardStatistics statistics;
    StateOf(g, simulator, &statistics);
    // Not vacuous: the counted samples end in a search (joints 1-2 at
    // their limits), not on the reference.
    EXPECT_NE(statistics.mode, GuardMode::kTrack);
    EXPECT_GT(statistics.torque_enclosures, 0);
    const PlannerStatistics planner = g.guard->GetPlannerStatistics(
        g.diagram->GetSubsystemContext(*g.guard, simulator.get_context()));
    if (scheduling != GuardScheduling::kAtSample) {
      EXPECT_GT(planner.samples_planned, 150);
    }
  }
}

}  // namespace
}  // namespace armguard::safety
