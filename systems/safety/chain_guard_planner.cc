#include "armguard/systems/safety/chain_guard_planner.h"

namespace armguard::safety {

void ChainPlanning::Plan(const ChainGuardModel& model, Workspace* /*workspace*/,
                         const ChainPlannerJob& job, ChainPlannerResult* result) {
  result->state = job.state;
  ChainGuardStep(model, job.sample_time, job.now, job.next, &result->state, &result->statistics);
}

template class BasicGuardPlanner<ChainPlanning>;

}  // namespace armguard::safety
