#pragma once
/// @file
/// PlannerThreadGrant: the scheduling of the guard's planner thread on a
/// hardware run (two joints or N), applied by the thread itself as it
/// starts (when the Simulator makes the Context): SCHED_FIFO and CPUs when
/// asked (drivers/galil/realtime_priority.h), and what was granted kept for
/// the run's result. With nothing asked the thread drops a real-time
/// policy it inherited from its creator: at the loop's own priority on its
/// CPU, a planner could hold the loop off for a whole sample.

#include <memory>
#include <mutex>
#include <optional>

#include "armguard/drivers/galil/realtime_priority.h"
#include "armguard/systems/safety/basic_guard_planner.h"

namespace armguard::diagrams {

/// The planner thread's scheduling: asked, and what it was granted.
class PlannerThreadGrant {
 public:
  /// `execution` whose on_planner_start applies `asked` (see the file
  /// comment) and then calls the on_planner_start it had.
  safety::GuardExecution Wrap(safety::GuardExecution execution, drivers::ThreadScheduling asked);
  /// What the planner thread was granted (empty when nothing was asked or
  /// no planner thread started).
  std::optional<drivers::ThreadSchedulingGranted> granted() const;

 private:
  struct Shared {
    std::mutex mutex;
    std::optional<drivers::ThreadSchedulingGranted> granted;
  };
  std::shared_ptr<Shared> shared_ = std::make_shared<Shared>();
};

}  // namespace armguard::diagrams
