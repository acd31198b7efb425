// Real-time scheduling of a thread (drivers/galil/realtime_priority.h): what
// is granted is what the system reports afterwards, read here independently
// (pthread_getschedparam, pthread_getaffinity_np); what is refused is a
// warning, never an exception. As root (the development container) SCHED_FIFO
// is granted; without the privilege the same tests check the warning.

#include "armguard/drivers/galil/realtime_priority.h"

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/mman.h>

#include <condition_variable>
#include <mutex>
#include <thread>

namespace armguard::drivers {
namespace {

// A thread that waits until released, so that its scheduling can be set
// and read from outside.
class IdleThread {
 public:
  IdleThread()
      : thread_([this] {
          std::unique_lock<std::mutex> lock(mutex_);
          released_.wait(lock, [this] { return release_; });
        }) {}
  ~IdleThread() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      release_ = true;
    }
    released_.notify_all();
    thread_.join();
  }
  pthread_t handle() { return thread_.native_handle(); }

 private:
  std::mutex mutex_;
  std::condition_variable released_;
  bool release_ = false;
  std::thread thread_;
};

struct Observed {
  int policy = -1;
  int priority = -1;
  std::vector<int> cpus;
};

Observed Observe(pthread_t thread) {
  Observed o;
  sched_param parameters{};
  EXPECT_EQ(pthread_getschedparam(thread, &o.policy, &parameters), 0);
  o.priority = parameters.sched_priority;
  cpu_set_t set;
  CPU_ZERO(&set);
  EXPECT_EQ(pthread_getaffinity_np(thread, sizeof(set), &set), 0);
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &set)) o.cpus.push_back(cpu);
  }
  return o;
}

TEST(ThreadScheduling, GrantedIsWhatTheThreadRunsUnder) {
  IdleThread thread;
  const Observed before = Observe(thread.handle());
  ASSERT_FALSE(before.cpus.empty());
  ThreadScheduling asked;
  asked.fifo_priority = 10;
  asked.cpus = {before.cpus.front()};
  const ThreadSchedulingGranted granted = ApplyThreadScheduling(thread.handle(), asked);
  const Observed after = Observe(thread.handle());
  // The report is the system's own account, whether or not it granted.
  EXPECT_EQ(granted.fifo, after.policy == SCHED_FIFO);
  EXPECT_EQ(granted.priority, after.priority);
  EXPECT_EQ(granted.cpus, after.cpus);
  EXPECT_EQ(granted.previous_policy, before.policy);
  EXPECT_EQ(granted.previous_cpus, before.cpus);
  if (granted.fifo) {
    EXPECT_EQ(granted.priority, 10);
    EXPECT_TRUE(granted.warnings.empty()) << granted.warnings.front();
    EXPECT_EQ(Describe(granted), "SCHED_FIFO 10 on CPU " + std::to_string(before.cpus.front()));
  } else {
    // Not permitted here: said so, not silently.
    ASSERT_FALSE(granted.warnings.empty());
    EXPECT_NE(granted.warnings.front().find("SCHED_FIFO priority 10 refused"), std::string::npos)
        << granted.warnings.front();
  }
  EXPECT_EQ(granted.cpus, std::vector<int>{before.cpus.front()});
  // And back.
  EXPECT_TRUE(RestoreThreadScheduling(thread.handle(), granted));
  const Observed restored = Observe(thread.handle());
  EXPECT_EQ(restored.policy, before.policy);
  EXPECT_EQ(restored.priority, before.priority);
  EXPECT_EQ(restored.cpus, before.cpus);
}

TEST(ThreadScheduling, RefusalsAreWarningsAndLeaveTheThreadAsItWas) {
  IdleThread thread;
  const Observed before = Observe(thread.handle());
  ThreadScheduling asked;
  asked.fifo_priority = 100;       // beyond SCHED_FIFO's 1..99
  asked.cpus = {CPU_SETSIZE - 1};  // representable, but no such CPU online
  const ThreadSchedulingGranted granted = ApplyThreadScheduling(thread.handle(), asked);
  ASSERT_EQ(granted.warnings.size(), 2u);
  EXPECT_NE(granted.warnings[0].find("SCHED_FIFO priority 100 refused: Invalid argument; "
                                     "accepted: 1 to 99"),
            std::string::npos)
      << granted.warnings[0];
  EXPECT_NE(granted.warnings[1].find("affinity to CPU 1023 refused"), std::string::npos)
      << granted.warnings[1];
  const Observed after = Observe(thread.handle());
  EXPECT_EQ(after.policy, before.policy);
  EXPECT_EQ(after.priority, before.priority);
  EXPECT_EQ(after.cpus, before.cpus);
  EXPECT_EQ(granted.fifo, after.policy == SCHED_FIFO);
  EXPECT_EQ(granted.cpus, after.cpus);

  ThreadScheduling negative;
  negative.cpus = {-1};
  const ThreadSchedulingGranted none = ApplyThreadScheduling(thread.handle(), negative);
  ASSERT_EQ(none.warnings.size(), 1u);
  EXPECT_NE(none.warnings[0].find("CPU -1 refused: not in 0..1023"), std::string::npos);
}

TEST(ThreadScheduling, NothingAskedChangesNothing) {
  IdleThread thread;
  const Observed before = Observe(thread.handle());
  const ThreadSchedulingGranted granted = ApplyThreadScheduling(thread.handle(), {});
  EXPECT_TRUE(granted.warnings.empty());
  EXPECT_EQ(granted.cpus, before.cpus);
  EXPECT_EQ(Describe(ThreadScheduling{}), "unchanged policy on unchanged CPUs");
}

TEST(ThreadScheduling, LockMemoryReportsWhatHappened) {
  const MemoryLockGranted granted = LockMemory();
  if (granted.locked) {
    EXPECT_TRUE(granted.warning.empty());
    EXPECT_EQ(munlockall(), 0);  // undo for the other tests of this process
  } else {
    EXPECT_NE(granted.warning.find("mlockall(MCL_CURRENT | MCL_FUTURE) refused"), std::string::npos)
        << granted.warning;
  }
}

}  // namespace
}  // namespace armguard::drivers
