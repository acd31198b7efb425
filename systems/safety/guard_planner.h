#pragma once
/// @file
/// GuardPlanner: the two-joint guard's samples (GuardStep(), guard_step.h)
/// planned one period ahead, on a planner thread or in the loop
/// (basic_guard_planner.h has the schedule and the slot).

#include "armguard/systems/safety/basic_guard_planner.h"
#include "armguard/systems/safety/guard_model.h"
#include "armguard/systems/safety/guard_step.h"
#include "armguard/systems/safety/velocity_search.h"

namespace armguard::safety {

/// One sample's inputs.
struct PlannerJob {
  double sample_time = 0.0;  ///< t of the sample (the start of its segment)
  GuardState state;          ///< committed state before the sample
  ReferenceSample now;       ///< reference at t
  ReferenceSample next;      ///< reference at t + T
};

/// One sample's outputs.
struct PlannerResult {
  double sample_time = 0.0;  ///< the job's
  /// From Submit() to the result, s (injected delays included).
  double planning_seconds = 0.0;
  GuardState state;            ///< committed state after the sample
  GuardStatistics statistics;  ///< the sample's (its wall time included)
};

/// The two-joint guard's types and step, for BasicGuardPlanner.
struct TwoJointPlanning {
  using Model = GuardModel;
  using Workspace = VelocitySearch;  ///< the search's boxes, sized for the model
  using Job = PlannerJob;
  using Result = PlannerResult;
  /// GuardStep() from the job's state.
  static void Plan(const GuardModel& model, VelocitySearch* search, const PlannerJob& job,
                   PlannerResult* result);
};

/// The two-joint guard's planner.
using GuardPlanner = BasicGuardPlanner<TwoJointPlanning>;
/// Its Context record.
using GuardPlannerRecord = BasicGuardPlannerRecord<TwoJointPlanning>;

extern template class BasicGuardPlanner<TwoJointPlanning>;

}  // namespace armguard::safety
