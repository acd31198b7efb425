// The controller subdiagram (guard + computed-torque controller) is the
// real-time path of the hardware diagram: advancing it through guard
// samples and evaluating its torque must not allocate once warmed up, with
// the guard planning at each sample, one period ahead in the loop, or on
// its planner thread (whose allocations the counter sees too).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "armguard/diagrams/controller_diagram.h"
#include "armguard/multibody/arm_presets.h"
#include "armguard/systems/analysis/simulator.h"

#include "armguard/tests/common/allocation_counter.h"

namespace armguard::diagrams {
namespace {

TEST(ControllerDiagramAllocationTest, SamplesAndTorqueEvaluationsDoNotAllocate) {
  using safety::GuardScheduling;
  const struct {
    bool guard_enabled;
    GuardScheduling scheduling;
  } cases[] = {{true, GuardScheduling::kAtSample},
               {true, GuardScheduling::kOneAhead},
               {true, GuardScheduling::kPlannerThread},
               {false, GuardScheduling::kAtSample}};
  for (const auto& c : cases) {
    const bool guard_enabled = c.guard_enabled;
    SCOPED_TRACE("scheduling " + std::to_string(static_cast<int>(c.scheduling)));
    ControllerDiagramOptions options;
    options.guard_execution.scheduling = c.scheduling;
    // Not paced: wait for each plan, so that every sample is planned.
    options.guard_execution.wait_for_plan_seconds = 1.0;
    options.arm = multibody::PaperArmParameters();
    options.limits = multibody::PaperArmLimits(multibody::Capacity::kHigh);
    options.guard_enabled = guard_enabled;
    options.guard.period = 0.01;
    options.initial_position = {1.8, 1.9};
    options.initial_velocity = {0.5, 0.4};
    const auto controller = MakeControllerDiagram(options);
    EXPECT_EQ(GetGuard(*controller) != nullptr, guard_enabled);
    systems::Simulator simulator(*controller);
    systems::Context& context = simulator.get_mutable_context();
    // A reference running into the upper limits: TRACK, then LIMIT/BRAKE.
    Eigen::VectorXd reference(6), measured(4);
    reference << 1.8, 1.9, 2.0, 1.5, 0.0, 0.0;
    measured << 1.8, 1.9, 0.5, 0.4;
    const int reference_port = controller->GetInputPort("reference").get_index();
    const int preview_port = controller->GetInputPort("reference_preview").get_index();
    context.FixInputPort(reference_port, reference);
    context.FixInputPort(preview_port, reference);
    if (guard_enabled && c.scheduling != GuardScheduling::kAtSample) {
      context.FixInputPort(controller->GetInputPort("reference_far_preview").get_index(),
                           reference);
    }
    context.FixInputPort(controller->GetInputPort("measured").get_index(), measured);
    const systems::OutputPort& torque = controller->GetOutputPort("torque");
    simulator.AdvanceTo(0.05);  // warm up
    double sum = 0.0;
    double highest_mode = 0.0;
    g_allocations = 0;
    g_counting = true;
    for (int k = 1; k <= 40; ++k) {
      const double t = 0.05 + 0.01 * k;
      simulator.AdvanceTo(t);
      sum += controller->EvalOutput(simulator.get_context(), torque)[0];
      highest_mode = std::max(
          highest_mode,
          controller->EvalOutput(simulator.get_context(), controller->GetOutputPort("mode"))[0]);
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << (guard_enabled ? "guard on" : "guard off");
    if (const safety::IntervalGuard* guard = GetGuard(*controller)) {
      EXPECT_EQ(guard
                    ->GetPlannerStatistics(
                        controller->GetSubsystemContext(*guard, simulator.get_context()))
                    .late_samples,
                0);
    }
    EXPECT_TRUE(std::isfinite(sum));
    // With the guard on, the samples searched (LIMIT) or braked.
    if (guard_enabled) {
      EXPECT_GE(highest_mode, 1.0);
    } else {
      EXPECT_EQ(highest_mode, 3.0);
    }
  }
  // The counter does see allocations.
  g_allocations = 0;
  g_counting = true;
  ::operator delete(::operator new(16));
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 1);
}

}  // namespace
}  // namespace armguard::diagrams
