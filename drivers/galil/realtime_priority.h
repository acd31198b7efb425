#pragma once
/// @file
/// Real-time scheduling for the threads of the hardware path. On a shared
/// machine an ordinary thread can be descheduled for tens of milliseconds,
/// which a 1 kHz loop sees as a run of missed deadlines; SCHED_FIFO keeps the
/// driver's (and the emulator's) mostly sleeping threads ahead of batch work,
/// a CPU of their own keeps other threads off it, and locked memory keeps
/// page faults out of the cycle. docs/drivers.md says how to deploy it on a
/// PREEMPT_RT kernel.
///
/// Linux only (pthread_setschedparam, pthread_setaffinity_np, mlockall).
/// SCHED_FIFO needs CAP_SYS_NICE or an rtprio limit (RLIMIT_RTPRIO);
/// mlockall needs CAP_IPC_LOCK or a memlock limit (RLIMIT_MEMLOCK) as large
/// as the process. A refusal is never fatal: it is reported (granted !=
/// asked, with a warning naming what was refused and why), and the caller
/// logs it; the thread then runs as it did.
///
///   drivers::ThreadScheduling asked;
///   asked.fifo_priority = 80;
///   asked.cpus = {3};
///   std::thread planner(...);
///   const drivers::ThreadSchedulingGranted granted =
///       drivers::ApplyThreadScheduling(planner.native_handle(), asked);
///   for (const std::string& w : granted.warnings) log("WARNING: " + w);

#include <pthread.h>

#include <string>
#include <vector>

namespace armguard::drivers {

/// Puts the calling thread under SCHED_FIFO at `priority` (1 to 99; 0 leaves
/// it as it is). Returns false with *error set when the system refuses.
bool SetRealtimePriority(int priority, std::string* error);

/// What a thread should run under.
struct ThreadScheduling {
  /// SCHED_FIFO priority, 1 (lowest) to 99; 0 leaves the policy as it is
  /// (normally SCHED_OTHER). Out of range is refused (a warning), not fixed.
  int fifo_priority = 0;
  /// CPUs the thread may run on (e.g. an isolated core); empty leaves the
  /// affinity as it is.
  std::vector<int> cpus;
};

/// What a thread runs under, read back from the system after the request
/// (pthread_getschedparam, pthread_getaffinity_np), and what was refused.
struct ThreadSchedulingGranted {
  bool fifo = false;      ///< the policy is SCHED_FIFO
  int priority = 0;       ///< its priority (0 under SCHED_OTHER)
  std::vector<int> cpus;  ///< the CPUs it may run on, ascending
  /// One line per refused part of the request, e.g. "SCHED_FIFO priority 80
  /// refused: Operation not permitted (needs CAP_SYS_NICE or an rtprio
  /// limit, see docs/drivers.md)"; empty when everything asked was granted.
  std::vector<std::string> warnings;
  /// The thread's scheduling before the request, for RestoreThreadScheduling.
  int previous_policy = 0;
  int previous_priority = 0;       ///< its priority before
  std::vector<int> previous_cpus;  ///< its CPUs before
};

/// Applies `asked` to `thread` (std::thread::native_handle() or
/// pthread_self()) and reports what it runs under afterwards. Never throws
/// for a refusal; allocates (start-up only).
ThreadSchedulingGranted ApplyThreadScheduling(pthread_t thread, const ThreadScheduling& asked);

/// Puts `thread` back under the scheduling it had before
/// ApplyThreadScheduling (e.g. before the process starts children, which
/// inherit policy and affinity). Returns false when the system refuses.
bool RestoreThreadScheduling(pthread_t thread, const ThreadSchedulingGranted& granted);

/// "SCHED_FIFO 80 on CPUs 2,3" / "SCHED_OTHER on CPUs 0-1" style text.
std::string Describe(const ThreadSchedulingGranted& granted);
/// "SCHED_FIFO 80 on CPU 3", "unchanged policy on any CPU".
std::string Describe(const ThreadScheduling& asked);

/// The outcome of LockMemory().
struct MemoryLockGranted {
  bool locked = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE) succeeded
  std::string warning;  ///< why not (empty when locked)
};

/// Locks every page of the process, present and future, into RAM
/// (mlockall(MCL_CURRENT | MCL_FUTURE)), so that the loop never waits for a
/// page to be faulted in (swap, or a first touch of the stack or heap).
/// Never throws.
MemoryLockGranted LockMemory();

}  // namespace armguard::drivers
