#include "armguard/systems/safety/guard_planner.h"

namespace armguard::safety {

void TwoJointPlanning::Plan(const GuardModel& model, VelocitySearch* search, const PlannerJob& job,
                            PlannerResult* result) {
  result->state = job.state;
  GuardStep(model, search, job.sample_time, job.now, job.next, &result->state, &result->statistics);
}

template class BasicGuardPlanner<TwoJointPlanning>;

}  // namespace armguard::safety
