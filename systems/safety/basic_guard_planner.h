#pragma once
/// @file
/// BasicGuardPlanner: one guard sample at a time computed on a thread of its
/// own, one period ahead of the servo loop (docs/safety.md, "Planning off
/// the servo loop"), for any guard whose sample is a deterministic function
/// of a job (the two-joint guard, guard_planner.h; the N-joint guard,
/// chain_guard_planner.h).
///
/// The segment committed at t = kT depends only on the committed state at
/// kT (the end of the segment committed at (k - 1) T) and on the reference
/// at kT and (k + 1) T. All of it is known at (k - 1) T when the reference
/// is a trajectory with preview, so the sample can be computed during the
/// period before the one it commits: the sample that commits at kT runs
/// on the planner thread over [(k - 1) T, kT], and at kT the loop only takes
/// its result. The guard's step is a deterministic function of its inputs,
/// so the plans are those of the synchronous guard, bit for bit, as long as
/// every plan is ready in time.
///
/// One job at a time (a single slot): Submit() hands the planner a job,
/// TakePlan() takes its result if it is ready for the sample asked, and
/// otherwise reports the plan late (the caller then follows the committed
/// segment's verified stop and submits again when the planner is free).
/// Neither call blocks or allocates: the slot is handed over with atomics
/// (C++20 atomic wait/notify, a futex on Linux).
///
/// Each Context owns one planner (BasicGuardPlannerRecord, a Context
/// record): its thread is started when the Context is made, not on the
/// real-time path, and its workspace is sized then.
///
/// `Planning` names the guard's types and its step:
///   Model      the guard's immutable model (outlives the planner);
///   Workspace  constructible from `const Model&`, reused by every job;
///   Job        with `sample_time`, `state` (with `segment.start_time`);
///   Result     with `sample_time`, `planning_seconds`, `state`, `statistics`;
///   static void Plan(const Model&, Workspace*, const Job&, Result*)
///              the sample, into the result's state and statistics.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <thread>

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

/// The planner of the file comment.
template <class Planning>
class BasicGuardPlanner {
 public:
  using Model = typename Planning::Model;
  using Job = typename Planning::Job;
  using Result = typename Planning::Result;

  /// A planner for `model`, which must outlive it; starts its thread when
  /// execution.scheduling is kPlannerThread (else Submit() plans at once).
  BasicGuardPlanner(const Model& model, GuardExecution execution);
  BasicGuardPlanner(const BasicGuardPlanner&) = delete;
  BasicGuardPlanner& operator=(const BasicGuardPlanner&) = delete;
  /// Stops and joins the thread (waits for a job under way).
  ~BasicGuardPlanner();

  /// Hands `job` to the planner; false (nothing submitted) while the
  /// previous job is still being computed.
  bool Submit(const Job& job);
  /// The result for the sample at `sample_time` if it is ready (true), else
  /// false: not submitted, still being computed, or for another sample. A job
  /// not yet started is withdrawn; one under way finishes and is dropped.
  /// Waits up to execution.wait_for_plan_seconds for a job under way.
  /// `sample_time` is matched to within a quarter of `period`, since the
  /// Simulator's sample times are the job's prediction up to rounding.
  bool TryTake(double sample_time, double period, Result* result);
  /// The update's side of a sample planned ahead: the planned state and
  /// statistics for the sample at `time` when they are ready (true; the
  /// segment then starts at `time`, as the synchronous guard's does, not at
  /// the job's prediction of it). Else false, `state` untouched, and the
  /// sample counted late: the caller follows the verified stop.
  template <class State, class Statistics>
  bool TakePlan(double time, double period, State* state, Statistics* statistics);
  /// Drops the job in flight, if any (its result will not be taken): the
  /// state it planned from has changed (a stop request, a new start).
  void Abandon();
  /// The state the job in flight planned from has changed (a stop
  /// request): drops that job and hands over `job` instead (whose sample
  /// is late if the planner is still busy). Nothing before the first
  /// Submit(): the next update then plans in the loop.
  void Replan(const Job& job) {
    if (!has_submitted_) return;
    Abandon();
    Submit(job);
  }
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

  const Model& model_;
  GuardExecution execution_;
  typename Planning::Workspace workspace_;
  std::atomic<int> slot_{kIdle};
  std::atomic<bool> quit_{false};
  std::atomic<long> planned_{0};
  std::atomic<long> longest_plan_ns_{0};
  // Each Submit() and Abandon() starts a new generation; a result is taken
  // only for the generation it was planned in.
  long generation_ = 0;
  Job job_;
  long job_generation_ = 0;
  std::chrono::steady_clock::time_point job_submitted_{};
  Result result_;
  long result_generation_ = -1;
  std::thread thread_;
  bool has_submitted_ = false;
  int consecutive_late_ = 0;
  PlannerStatistics statistics_;
};

/// A BasicGuardPlanner as a Context record. The System's model value holds
/// no planner; every copy (each Context's) makes a new idle one, thread
/// included.
template <class Planning>
class BasicGuardPlannerRecord {
 public:
  using Model = typename Planning::Model;
  /// The model value: `model` must outlive every copy.
  BasicGuardPlannerRecord(const Model& model, GuardExecution execution)
      : model_(&model), execution_(std::move(execution)) {}
  /// A new planner for the same model and execution.
  BasicGuardPlannerRecord(const BasicGuardPlannerRecord& other)
      : model_(other.model_),
        execution_(other.execution_),
        planner_(std::make_unique<BasicGuardPlanner<Planning>>(*model_, execution_)) {}
  BasicGuardPlannerRecord(BasicGuardPlannerRecord&&) noexcept = default;
  BasicGuardPlannerRecord& operator=(const BasicGuardPlannerRecord&) = delete;
  BasicGuardPlannerRecord& operator=(BasicGuardPlannerRecord&&) noexcept = default;
  ~BasicGuardPlannerRecord() = default;
  /// The planner (null only in the model value).
  BasicGuardPlanner<Planning>* get() const { return planner_.get(); }

 private:
  const Model* model_;
  GuardExecution execution_;
  std::unique_ptr<BasicGuardPlanner<Planning>> planner_;
};

// ---- implementation ---------------------------------------------------------

template <class Planning>
BasicGuardPlanner<Planning>::BasicGuardPlanner(const Model& model, GuardExecution execution)
    : model_(model), execution_(std::move(execution)), workspace_(model) {
  if (execution_.scheduling == GuardScheduling::kPlannerThread) {
    thread_ = std::thread([this] { Run(); });
  }
}

template <class Planning>
BasicGuardPlanner<Planning>::~BasicGuardPlanner() {
  if (!thread_.joinable()) return;
  quit_.store(true);
  // Wake a waiting thread; a job under way finishes and the thread then
  // sees quit_.
  int slot = slot_.load();
  while (slot != kRunning && !slot_.compare_exchange_weak(slot, kQuit)) {
  }
  slot_.notify_all();
  thread_.join();
}

template <class Planning>
void BasicGuardPlanner<Planning>::Withdraw() {
  int slot = kQueued;
  if (!slot_.compare_exchange_strong(slot, kIdle) && slot == kDone) slot_.store(kIdle);
}

template <class Planning>
int BasicGuardPlanner<Planning>::WaitWhileBusy(bool queued_is_busy) const {
  const auto busy = [queued_is_busy](int slot) {
    return slot == kRunning || (queued_is_busy && slot == kQueued);
  };
  int slot = slot_.load(std::memory_order_acquire);
  if (!busy(slot) || !(execution_.wait_for_plan_seconds > 0.0)) return slot;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(execution_.wait_for_plan_seconds));
  while (busy(slot) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::microseconds(20));
    slot = slot_.load(std::memory_order_acquire);
  }
  return slot;
}

template <class Planning>
bool BasicGuardPlanner<Planning>::Submit(const Job& job) {
  // A job still queued is withdrawn first, so the planner thread cannot
  // start it while we wait.
  Withdraw();
  // Still computing a job that was abandoned (a stop request): a planner
  // that may wait (wait_for_plan_seconds) lets it finish, so that its runs
  // do not depend on the machine's timing; else the sample is late.
  WaitWhileBusy(/*queued_is_busy=*/false);
  Withdraw();                                                        // its result, if it finished
  if (slot_.load(std::memory_order_acquire) != kIdle) return false;  // running
  job_ = job;
  job_generation_ = ++generation_;
  job_submitted_ = std::chrono::steady_clock::now();
  has_submitted_ = true;
  if (!thread_.joinable()) {
    // kOneAhead: plan now, in the caller's update.
    slot_.store(kRunning);
    PlanJob();
    slot_.store(kDone);
    return true;
  }
  slot_.store(kQueued, std::memory_order_release);
  slot_.notify_one();
  return true;
}

template <class Planning>
bool BasicGuardPlanner<Planning>::TryTake(double sample_time, double period, Result* result) {
  const int slot = WaitWhileBusy(/*queued_is_busy=*/true);
  if (slot == kRunning) return false;  // it finishes later and is dropped
  if (slot != kDone) {
    Withdraw();  // queued but not started: too late now
    return false;
  }
  const bool taken = result_generation_ == generation_ &&
                     std::abs(result_.sample_time - sample_time) <= 0.25 * period;
  if (taken) {
    *result = result_;
    ++statistics_.samples_taken;
    consecutive_late_ = 0;
  }
  slot_.store(kIdle, std::memory_order_release);
  return taken;
}

template <class Planning>
template <class State, class Statistics>
bool BasicGuardPlanner<Planning>::TakePlan(double time, double period, State* state,
                                           Statistics* statistics) {
  // The result is copied out of the slot in TryTake(): the slot is free for
  // the next job as soon as it returns. (Result is a fixed-size value.)
  Result planned;
  if (!TryTake(time, period, &planned)) {
    CountLate();
    return false;
  }
  *state = planned.state;
  *statistics = planned.statistics;
  state->segment.start_time = time;
  return true;
}

template <class Planning>
void BasicGuardPlanner<Planning>::Abandon() {
  ++generation_;
  Withdraw();
}

template <class Planning>
void BasicGuardPlanner<Planning>::Reset() {
  Abandon();
  has_submitted_ = false;
  consecutive_late_ = 0;
}

template <class Planning>
void BasicGuardPlanner<Planning>::CountLate() {
  ++statistics_.late_samples;
  statistics_.max_consecutive_late =
      std::max(statistics_.max_consecutive_late, ++consecutive_late_);
}

template <class Planning>
PlannerStatistics BasicGuardPlanner<Planning>::statistics() const {
  PlannerStatistics s = statistics_;
  s.samples_planned = planned_.load(std::memory_order_relaxed);
  s.max_planning_seconds =
      1e-9 * static_cast<double>(longest_plan_ns_.load(std::memory_order_relaxed));
  return s;
}

template <class Planning>
void BasicGuardPlanner<Planning>::PlanJob() {
  result_.sample_time = job_.sample_time;
  if (execution_.before_sample) execution_.before_sample(job_.sample_time);
  Planning::Plan(model_, &workspace_, job_, &result_);
  result_.planning_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - job_submitted_).count();
  result_generation_ = job_generation_;
  planned_.fetch_add(1, std::memory_order_relaxed);
  // The longest plan, late ones included (they are not taken).
  const auto nanoseconds = static_cast<long>(result_.planning_seconds * 1e9);
  long longest = longest_plan_ns_.load(std::memory_order_relaxed);
  while (nanoseconds > longest &&
         !longest_plan_ns_.compare_exchange_weak(longest, nanoseconds, std::memory_order_relaxed)) {
  }
}

template <class Planning>
void BasicGuardPlanner<Planning>::Run() {
  if (execution_.on_planner_start) execution_.on_planner_start();
  while (!quit_.load()) {
    int slot = slot_.load(std::memory_order_acquire);
    if (slot == kQuit) break;
    if (slot == kQueued) {
      if (slot_.compare_exchange_strong(slot, kRunning, std::memory_order_acq_rel)) {
        PlanJob();
        slot_.store(kDone, std::memory_order_release);
      }
      // Else the slot changed under us (the job withdrawn, or kQuit from
      // the destructor): look again. Waiting on the value the failed
      // exchange read would block for ever on kQuit (a hang seen when a
      // Context was destroyed with a job queued).
      continue;
    }
    slot_.wait(slot);
  }
}

}  // namespace armguard::safety
