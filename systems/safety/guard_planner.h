#pragma once
/// @file
/// GuardPlanner: one guard sample at a time computed on a thread of its
/// own, one period ahead of the servo loop (docs/safety.md, "Planning off
/// the servo loop").
///
/// The segment committed at t = kT depends only on the committed state at
/// kT (the end of the segment committed at (k - 1) T) and on the reference
/// at kT and (k + 1) T. All of it is known at (k - 1) T when the reference
/// is a trajectory with preview, so the sample can be computed during the
/// period before the one it commits: the sample that commits at kT runs
/// on the planner thread over [(k - 1) T, kT], and at kT the loop only takes
/// its result. GuardStep() is a deterministic function of its inputs, so the
/// plans are those of the synchronous guard, bit for bit, as long as every
/// plan is ready in time.
///
/// One job at a time (a single slot): Submit() hands the planner a job,
/// TryTake() takes its result if it is ready for the sample asked, and
/// otherwise reports the plan late (the caller then follows the committed
/// segment's verified stop and submits again when the planner is free).
/// Neither call blocks or allocates: the slot is handed over with atomics
/// (C++20 atomic wait/notify, a futex on Linux).
///
/// Each Context owns one planner (GuardPlannerRecord, a Context record): its
/// thread is started when the Context is made, not on the real-time path,
/// and its workspace (VelocitySearch) is sized then.

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <thread>

#include "armguard/systems/safety/guard_model.h"
#include "armguard/systems/safety/guard_step.h"
#include "armguard/systems/safety/velocity_search.h"

namespace armguard::safety {

/// When and where the guard computes a sample.
enum class GuardScheduling {
  /// In the update at the sample's own time, from the reference at t and
  /// t + T (the guard on its own).
  kAtSample,
  /// In the update one period before, from the reference at t and t + T as
  /// seen then (its preview and far preview): the hardware's schedule,
  /// computed in the loop (simulation), so that a simulation commits the
  /// hardware's plans bit for bit.
  kOneAhead,
  /// The same, on a planner thread during the period before (hardware): the
  /// update only takes the plan.
  kPlannerThread,
};

/// How the guard computes its samples.
struct GuardExecution {
  /// kAtSample (default), kOneAhead (simulation) or kPlannerThread
  /// (hardware). The last two need the reference at t + 2T
  /// ("reference_far_preview").
  GuardScheduling scheduling = GuardScheduling::kAtSample;
  /// Runs on the planner thread once, when it starts: e.g. to give it a
  /// real-time priority and a CPU (drivers/galil/realtime_priority.h).
  std::function<void()> on_planner_start;
  /// Runs on the planner thread before each sample with the sample's time:
  /// a test's injected delay (a slow planner). Empty in production.
  std::function<void(double sample_time)> before_sample;
  /// How long (wall time, s) an update waits for a plan that is not ready
  /// yet. 0 on hardware: the loop never waits. A simulation of the
  /// pipelined guard, which runs faster than real time, waits (e.g. 1 s) so
  /// that its plans are in time and its runs reproducible.
  double wait_for_plan_seconds = 0.0;
};

/// What the planner has done since it was made (or Reset()).
struct PlannerStatistics {
  long samples_planned = 0;  ///< jobs the planner completed
  long samples_taken = 0;    ///< results taken in time
  /// Samples whose plan was not ready at their time: the verified stop
  /// continued instead.
  long late_samples = 0;
  /// Samples that could not be submitted because the planner was still busy
  /// with a late job (each of them also counts as late at its time).
  long busy_at_submit = 0;
  int max_consecutive_late = 0;  ///< longest run of late samples
  /// Largest time from a job's submission to its result, s (wall time,
  /// injected delays and late jobs included).
  double max_planning_seconds = 0.0;
};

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

/// The planner of the file comment.
class GuardPlanner {
 public:
  /// A planner for `model`, which must outlive it; starts its thread when
  /// execution.scheduling is kPlannerThread (else Submit() plans at once).
  GuardPlanner(const GuardModel& model, GuardExecution execution);
  GuardPlanner(const GuardPlanner&) = delete;
  GuardPlanner& operator=(const GuardPlanner&) = delete;
  /// Stops and joins the thread (waits for a job under way).
  ~GuardPlanner();

  /// Hands `job` to the planner; false (nothing submitted) while the
  /// previous job is still being computed.
  bool Submit(const PlannerJob& job);
  /// The result for the sample at `sample_time` if it is ready (true), else
  /// false: not submitted, still being computed, or for another sample. A job
  /// not yet started is withdrawn; one under way finishes and is dropped.
  /// Waits up to execution.wait_for_plan_seconds for a job under way.
  /// `sample_time` is matched to within a quarter of `period`, since the
  /// Simulator's sample times are the job's prediction up to rounding.
  bool TryTake(double sample_time, double period, PlannerResult* result);
  /// Drops the job in flight, if any (its result will not be taken): the
  /// state it planned from has changed (a stop request, a new start).
  void Abandon();
  /// Counts a sample whose plan was late (the caller followed the stop).
  void CountLate();
  /// Counts a Submit() refused because the planner was still busy with a
  /// late job (the sample it was for will be late too).
  void CountBusy() { ++statistics_.busy_at_submit; }
  /// Whether a job has been submitted since construction or Reset().
  bool has_submitted() const { return has_submitted_; }
  /// Abandons any job and clears has_submitted() (the statistics stay).
  void Reset();
  /// Statistics so far (read on the loop's thread).
  PlannerStatistics statistics() const;

 private:
  /// Waits up to execution.wait_for_plan_seconds while the planner is
  /// running a job (or, with queued_is_busy, has one queued); returns the
  /// slot's state then.
  int WaitWhileBusy(bool queued_is_busy) const;
  // The slot's states. The loop thread writes the job only in kIdle, the
  // planner thread writes the result only in kRunning.
  enum Slot : int { kIdle = 0, kQueued = 1, kRunning = 2, kDone = 3, kQuit = 4 };

  void Withdraw();  // a queued or finished job back to kIdle

  void Run();
  void PlanJob();  // the job in the slot, into the result (kRunning)

  const GuardModel& model_;
  GuardExecution execution_;
  VelocitySearch search_;
  std::atomic<int> slot_{kIdle};
  std::atomic<bool> quit_{false};
  std::atomic<long> planned_{0};
  std::atomic<long> longest_plan_ns_{0};
  // Each Submit() and Abandon() starts a new generation; a result is taken
  // only for the generation it was planned in.
  long generation_ = 0;
  PlannerJob job_;
  long job_generation_ = 0;
  std::chrono::steady_clock::time_point job_submitted_{};
  PlannerResult result_;
  long result_generation_ = -1;
  std::thread thread_;
  bool has_submitted_ = false;
  int consecutive_late_ = 0;
  PlannerStatistics statistics_;
};

/// A GuardPlanner as a Context record. The System's model value holds no
/// planner; every copy (each Context's) makes a new idle one, thread
/// included.
class GuardPlannerRecord {
 public:
  /// The model value: `model` must outlive every copy.
  GuardPlannerRecord(const GuardModel& model, GuardExecution execution)
      : model_(&model), execution_(std::move(execution)) {}
  /// A new planner for the same model and execution.
  GuardPlannerRecord(const GuardPlannerRecord& other)
      : model_(other.model_),
        execution_(other.execution_),
        planner_(std::make_unique<GuardPlanner>(*model_, execution_)) {}
  GuardPlannerRecord(GuardPlannerRecord&&) = default;
  GuardPlannerRecord& operator=(const GuardPlannerRecord&) = delete;
  GuardPlannerRecord& operator=(GuardPlannerRecord&&) = default;
  ~GuardPlannerRecord() = default;
  /// The planner (null only in the model value).
  GuardPlanner* get() const { return planner_.get(); }

 private:
  const GuardModel* model_;
  GuardExecution execution_;
  std::unique_ptr<GuardPlanner> planner_;
};

}  // namespace armguard::safety
