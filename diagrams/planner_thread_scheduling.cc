#include "armguard/diagrams/planner_thread_scheduling.h"

#include <pthread.h>
#include <sched.h>

#include <utility>

namespace armguard::diagrams {

safety::GuardExecution PlannerThreadGrant::Wrap(safety::GuardExecution execution,
                                                drivers::ThreadScheduling asked) {
  const bool planner_asked = asked.fifo_priority != 0 || !asked.cpus.empty();
  execution.on_planner_start = [shared = shared_, asked = std::move(asked), planner_asked,
                                outer = std::move(execution.on_planner_start)] {
    if (planner_asked) {
      const drivers::ThreadSchedulingGranted granted =
          drivers::ApplyThreadScheduling(pthread_self(), asked);
      const std::lock_guard<std::mutex> lock(shared->mutex);
      shared->granted = granted;
    } else {
      int policy = SCHED_OTHER;
      sched_param parameter{};
      if (pthread_getschedparam(pthread_self(), &policy, &parameter) == 0 &&
          policy != SCHED_OTHER) {
        parameter.sched_priority = 0;
        pthread_setschedparam(pthread_self(), SCHED_OTHER, &parameter);
      }
    }
    if (outer) outer();
  };
  return execution;
}

std::optional<drivers::ThreadSchedulingGranted> PlannerThreadGrant::granted() const {
  const std::lock_guard<std::mutex> lock(shared_->mutex);
  return shared_->granted;
}

}  // namespace armguard::diagrams
