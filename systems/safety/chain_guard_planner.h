#pragma once
/// @file
/// ChainGuardPlanner: the N-joint guard's samples (ChainGuardStep(),
/// chain_guard_step.h) planned one period ahead, on a planner thread or in
/// the loop (basic_guard_planner.h has the schedule and the slot).

#include "armguard/systems/safety/basic_guard_planner.h"
#include "armguard/systems/safety/chain_guard_step.h"

namespace armguard::safety {

/// One sample's inputs.
struct ChainPlannerJob {
  double sample_time = 0.0;  ///< t of the sample (the start of its segment)
  ChainGuardState state;     ///< committed state before the sample
  ChainReferenceState now;   ///< reference at t
  ChainReferenceState next;  ///< reference at t + T
};

/// One sample's outputs.
struct ChainPlannerResult {
  double sample_time = 0.0;  ///< the job's
  /// From Submit() to the result, s (injected delays included).
  double planning_seconds = 0.0;
  ChainGuardState state;            ///< committed state after the sample
  ChainGuardStatistics statistics;  ///< the sample's
};

/// The N-joint guard's types and step, for BasicGuardPlanner.
struct ChainPlanning {
  using Model = ChainGuardModel;
  /// ChainGuardStep() keeps its work on the stack: nothing to reuse.
  struct Workspace {
    explicit Workspace(const ChainGuardModel& /*model*/) {}
  };
  using Job = ChainPlannerJob;
  using Result = ChainPlannerResult;
  /// ChainGuardStep() from the job's state.
  static void Plan(const ChainGuardModel& model, Workspace* workspace, const ChainPlannerJob& job,
                   ChainPlannerResult* result);
};

/// The N-joint guard's planner.
using ChainGuardPlanner = BasicGuardPlanner<ChainPlanning>;
/// Its Context record.
using ChainGuardPlannerRecord = BasicGuardPlannerRecord<ChainPlanning>;

extern template class BasicGuardPlanner<ChainPlanning>;

}  // namespace armguard::safety
