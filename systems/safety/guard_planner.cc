#include "armguard/systems/safety/guard_planner.h"

#include <algorithm>
#include <cmath>

namespace armguard::safety {

GuardPlanner::GuardPlanner(const GuardModel& model, GuardExecution execution)
    : model_(model), execution_(std::move(execution)), search_(model) {
  if (execution_.scheduling == GuardScheduling::kPlannerThread) {
    thread_ = std::thread([this] { Run(); });
  }
}

GuardPlanner::~GuardPlanner() {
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

void GuardPlanner::Withdraw() {
  int slot = kQueued;
  if (!slot_.compare_exchange_strong(slot, kIdle) && slot == kDone) slot_.store(kIdle);
}

int GuardPlanner::WaitWhileBusy(bool queued_is_busy) const {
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

bool GuardPlanner::Submit(const PlannerJob& job) {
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

bool GuardPlanner::TryTake(double sample_time, double period, PlannerResult* result) {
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

void GuardPlanner::Abandon() {
  ++generation_;
  Withdraw();
}

void GuardPlanner::Reset() {
  Abandon();
  has_submitted_ = false;
  consecutive_late_ = 0;
}

void GuardPlanner::CountLate() {
  ++statistics_.late_samples;
  statistics_.max_consecutive_late =
      std::max(statistics_.max_consecutive_late, ++consecutive_late_);
}

PlannerStatistics GuardPlanner::statistics() const {
  PlannerStatistics s = statistics_;
  s.samples_planned = planned_.load(std::memory_order_relaxed);
  s.max_planning_seconds =
      1e-9 * static_cast<double>(longest_plan_ns_.load(std::memory_order_relaxed));
  return s;
}

void GuardPlanner::PlanJob() {
  result_.sample_time = job_.sample_time;
  result_.state = job_.state;
  if (execution_.before_sample) execution_.before_sample(job_.sample_time);
  GuardStep(model_, &search_, job_.sample_time, job_.now, job_.next, &result_.state,
            &result_.statistics);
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

void GuardPlanner::Run() {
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
