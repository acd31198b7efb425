#include "armguard/drivers/galil/realtime_priority.h"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace armguard::drivers {
namespace {

std::string CpuList(const std::vector<int>& cpus) {
  std::string text;
  for (int cpu : cpus) {
    if (!text.empty()) text += ',';
    text += std::to_string(cpu);
  }
  return text;
}

std::string OnCpus(const std::vector<int>& cpus) {
  if (cpus.empty()) return "any CPU";
  return (cpus.size() == 1 ? "CPU " : "CPUs ") + CpuList(cpus);
}

// What the error means for someone deploying: the privilege or the range.
std::string Why(int error, const char* privilege) {
  std::string text = std::strerror(error);
  if (error == EPERM) text += std::string(" (needs ") + privilege + ", see docs/drivers.md)";
  return text;
}

std::vector<int> AffinityOf(pthread_t thread, std::string* error) {
  cpu_set_t set;
  CPU_ZERO(&set);
  const int result = pthread_getaffinity_np(thread, sizeof(set), &set);
  std::vector<int> cpus;
  if (result != 0) {
    *error = "reading the CPU affinity failed: " + std::string(std::strerror(result));
    return cpus;
  }
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  }
  return cpus;
}

}  // namespace

bool SetRealtimePriority(int priority, std::string* error) {
  if (priority == 0) return true;
  if (priority < 1 || priority > 99) {
    if (error) *error = "priority " + std::to_string(priority) + " is not in 1..99";
    return false;
  }
  sched_param parameters{};
  parameters.sched_priority = priority;
  const int result = pthread_setschedparam(pthread_self(), SCHED_FIFO, &parameters);
  if (result != 0) {
    if (error) {
      *error =
          "SCHED_FIFO priority " + std::to_string(priority) + " refused: " + std::strerror(result);
    }
    return false;
  }
  return true;
}

ThreadSchedulingGranted ApplyThreadScheduling(pthread_t thread, const ThreadScheduling& asked) {
  ThreadSchedulingGranted granted;
  sched_param parameters{};
  if (const int result = pthread_getschedparam(thread, &granted.previous_policy, &parameters);
      result != 0) {
    granted.warnings.push_back("reading the scheduling policy failed: " +
                               std::string(std::strerror(result)));
  }
  granted.previous_priority = parameters.sched_priority;
  std::string error;
  granted.previous_cpus = AffinityOf(thread, &error);
  if (!error.empty()) granted.warnings.push_back(error);

  bool fifo_refused = false, affinity_refused = false;
  if (asked.fifo_priority != 0) {
    // The system judges the priority (1..99 for SCHED_FIFO): an invalid one
    // is refused like a missing privilege, never silently clamped.
    sched_param fifo{};
    fifo.sched_priority = asked.fifo_priority;
    if (const int result = pthread_setschedparam(thread, SCHED_FIFO, &fifo); result != 0) {
      fifo_refused = true;
      granted.warnings.push_back(
          "SCHED_FIFO priority " + std::to_string(asked.fifo_priority) + " refused: " +
          Why(result, "CAP_SYS_NICE or an rtprio limit in /etc/security/limits.conf") +
          (result == EINVAL ? "; accepted: 1 to 99" : ""));
    }
  }
  if (!asked.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    bool representable = true;
    for (int cpu : asked.cpus) {
      if (cpu < 0 || cpu >= CPU_SETSIZE) {
        representable = false;
        affinity_refused = true;
        granted.warnings.push_back("CPU " + std::to_string(cpu) + " refused: not in 0.." +
                                   std::to_string(CPU_SETSIZE - 1));
      } else {
        CPU_SET(cpu, &set);
      }
    }
    if (representable) {
      if (const int result = pthread_setaffinity_np(thread, sizeof(set), &set); result != 0) {
        affinity_refused = true;
        granted.warnings.push_back("affinity to " + OnCpus(asked.cpus) +
                                   " refused: " + Why(result, "CAP_SYS_NICE") +
                                   (result == EINVAL ? " (no such CPU online)" : ""));
      }
    }
  }

  // What the thread runs under now, as the system reports it.
  int policy = 0;
  sched_param now{};
  if (pthread_getschedparam(thread, &policy, &now) == 0) {
    granted.fifo = policy == SCHED_FIFO;
    granted.priority = now.sched_priority;
  }
  error.clear();
  granted.cpus = AffinityOf(thread, &error);
  if (!error.empty()) granted.warnings.push_back(error);
  // Accepted but not in effect (e.g. another thread changed it): said too.
  if (asked.fifo_priority != 0 && !fifo_refused &&
      !(granted.fifo && granted.priority == asked.fifo_priority)) {
    granted.warnings.push_back("asked for SCHED_FIFO " + std::to_string(asked.fifo_priority) +
                               ", the thread runs under " + Describe(granted));
  }
  if (!asked.cpus.empty() && !affinity_refused) {
    std::vector<int> wanted;
    for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
      for (int a : asked.cpus) {
        if (a == cpu) {
          wanted.push_back(cpu);
          break;
        }
      }
    }
    if (wanted != granted.cpus) {
      granted.warnings.push_back("asked for " + OnCpus(asked.cpus) + ", the thread runs on " +
                                 OnCpus(granted.cpus));
    }
  }
  return granted;
}

bool RestoreThreadScheduling(pthread_t thread, const ThreadSchedulingGranted& granted) {
  bool ok = true;
  sched_param parameters{};
  parameters.sched_priority = granted.previous_priority;
  ok = pthread_setschedparam(thread, granted.previous_policy, &parameters) == 0 && ok;
  if (!granted.previous_cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int cpu : granted.previous_cpus) CPU_SET(cpu, &set);
    ok = pthread_setaffinity_np(thread, sizeof(set), &set) == 0 && ok;
  }
  return ok;
}

std::string Describe(const ThreadSchedulingGranted& granted) {
  return (granted.fifo ? "SCHED_FIFO " + std::to_string(granted.priority)
                       : std::string("SCHED_OTHER")) +
         " on " + OnCpus(granted.cpus);
}

std::string Describe(const ThreadScheduling& asked) {
  return (asked.fifo_priority != 0 ? "SCHED_FIFO " + std::to_string(asked.fifo_priority)
                                   : std::string("unchanged policy")) +
         " on " + (asked.cpus.empty() ? std::string("unchanged CPUs") : OnCpus(asked.cpus));
}

MemoryLockGranted LockMemory() {
  MemoryLockGranted granted;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    granted.locked = true;
  } else {
    const int error = errno;
    granted.warning =
        "mlockall(MCL_CURRENT | MCL_FUTURE) refused: " +
        Why(error, "CAP_IPC_LOCK or a memlock limit in /etc/security/limits.conf") +
        (error == ENOMEM ? " (the memlock limit, ulimit -l, is smaller than the process)" : "");
  }
  return granted;
}

}  // namespace armguard::drivers
