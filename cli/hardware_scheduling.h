#pragma once
/// @file
/// The scheduling `armguard hardware` asks for its threads (SCHED_FIFO
/// priorities, CPU affinity, locked memory; drivers/galil/realtime_priority.h)
/// and what it reports about it: the flags' parsing, the warnings for what
/// the system refused, and summary.json's "scheduling". A refusal is a
/// warning (stderr and driver.log) and a "granted" that differs from "asked",
/// never a failure: the run goes on as the system lets it. docs/drivers.md
/// says how to deploy on a PREEMPT_RT kernel.
///
/// Flags rather than scenario keys: priorities and CPUs belong to the
/// machine the run is deployed on, not to the arm or the task the scenario
/// describes (the same scenario runs on a laptop and on an isolated core).

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "armguard/drivers/galil/realtime_priority.h"

namespace armguard::cli {

/// What the command's flags ask for.
struct SchedulingRequest {
  drivers::ThreadScheduling loop;     ///< --loop-priority, --loop-cpus: the servo loop's thread
  drivers::ThreadScheduling planner;  ///< --planner-priority, --planner-cpus: the guard's planner
  bool lock_memory = false;           ///< --lock-memory: mlockall(MCL_CURRENT | MCL_FUTURE)
};

/// What the system granted; empty where nothing was applied (the planner
/// without a planner thread, memory when not asked).
struct SchedulingOutcome {
  std::optional<drivers::ThreadSchedulingGranted> loop;     ///< the loop thread's
  std::optional<drivers::ThreadSchedulingGranted> planner;  ///< the planner thread's
  std::optional<drivers::MemoryLockGranted> memory;         ///< mlockall's
};

/// A --*-priority value: an integer in [0, 99] (0: normal scheduling).
/// Throws std::invalid_argument naming the flag, the value and what is
/// accepted.
int ParsePriority(const std::string& flag, const std::string& text);

/// A --*-cpus value: CPU numbers separated by commas ("3", "2,3"), each in
/// [0, 1023], no duplicates. Throws std::invalid_argument as ParsePriority.
std::vector<int> ParseCpuList(const std::string& flag, const std::string& text);

/// Whether `request` asks for anything at all.
bool AsksForAnything(const SchedulingRequest& request);

/// One line per refused part ("loop thread: SCHED_FIFO priority 80
/// refused: ..."), and for a planner asked for but not applied.
std::vector<std::string> SchedulingWarnings(const SchedulingRequest& request,
                                            const SchedulingOutcome& outcome);

/// summary.json "scheduling": for "loop" and "planner" {"asked":
/// {"fifo_priority", "cpus"}, "granted": {"policy", "priority", "cpus"} or
/// null, "warnings": [...]}, and "lock_memory" {"asked", "granted",
/// "warning"}.
nlohmann::ordered_json SchedulingJson(const SchedulingRequest& request,
                                      const SchedulingOutcome& outcome);

/// Where a hardware command's scheduling warnings go: stderr ("armguard
/// hardware: WARNING: ...") and the run's driver.log ("WARNING:
/// scheduling: ...", flushed).
std::function<void(const std::string&)> SchedulingWarningSink(std::ostream& err,
                                                              std::shared_ptr<std::ostream> log);

/// The scheduling of one hardware run (two joints or N): constructed on the
/// run's thread, which is the servo loop's, it locks the memory and applies
/// the loop's scheduling there, logs what was asked and granted through
/// `log` (one "scheduling: asked: ..." line, when anything is asked) and
/// each refusal through `warn`. The planner thread applies
/// request.planner itself as it starts (the run's result says what it was
/// granted); Finish() records that, warns for its refusals and puts the
/// loop thread back as it was (the plots' gnuplot children would inherit
/// its policy and affinity).
class RunScheduling {
 public:
  RunScheduling(const SchedulingRequest& request,
                const std::function<void(const std::string&)>& log,
                std::function<void(const std::string&)> warn);
  /// Puts the loop thread back (also when Finish() was not called).
  ~RunScheduling();
  RunScheduling(const RunScheduling&) = delete;
  RunScheduling& operator=(const RunScheduling&) = delete;

  /// After the run: `planner` is what the planner thread was granted
  /// (empty: it applied nothing).
  void Finish(const std::optional<drivers::ThreadSchedulingGranted>& planner);
  /// summary.json "scheduling" (SchedulingJson).
  nlohmann::ordered_json Json() const { return SchedulingJson(request_, outcome_); }

 private:
  void RestoreLoop();

  SchedulingRequest request_;
  SchedulingOutcome outcome_;
  std::function<void(const std::string&)> warn_;
  bool loop_restored_ = false;
};

}  // namespace armguard::cli
