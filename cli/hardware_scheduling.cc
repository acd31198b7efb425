#include "armguard/cli/hardware_scheduling.h"

#include <pthread.h>

#include <algorithm>
#include <charconv>
#include <stdexcept>

namespace armguard::cli {
namespace {

using json = nlohmann::ordered_json;

constexpr int kHighestCpu = 1023;  // CPU_SETSIZE - 1 on Linux

[[noreturn]] void Reject(const std::string& flag, const std::string& text,
                         const std::string& accepted) {
  throw std::invalid_argument("--" + flag + " = '" + text +
                              "' is not accepted; accepted: " + accepted);
}

bool ParseInt(const std::string& text, int* value) {
  const auto result = std::from_chars(text.data(), text.data() + text.size(), *value);
  return !text.empty() && result.ec == std::errc() && result.ptr == text.data() + text.size();
}

json AskedJson(const drivers::ThreadScheduling& asked) {
  return json{{"fifo_priority", asked.fifo_priority}, {"cpus", asked.cpus}};
}

json ThreadJson(const drivers::ThreadScheduling& asked,
                const std::optional<drivers::ThreadSchedulingGranted>& granted,
                const std::vector<std::string>& extra_warnings) {
  json thread{{"asked", AskedJson(asked)}};
  std::vector<std::string> warnings = extra_warnings;
  if (granted) {
    thread["granted"] = json{{"policy", granted->fifo ? "SCHED_FIFO" : "SCHED_OTHER"},
                             {"priority", granted->priority},
                             {"cpus", granted->cpus}};
    warnings.insert(warnings.end(), granted->warnings.begin(), granted->warnings.end());
  } else {
    thread["granted"] = nullptr;
  }
  thread["warnings"] = warnings;
  return thread;
}

bool Asks(const drivers::ThreadScheduling& s) { return s.fifo_priority != 0 || !s.cpus.empty(); }

// Why a thread that was asked for has no outcome.
std::vector<std::string> NotApplied(
    const char* which, const drivers::ThreadScheduling& asked,
    const std::optional<drivers::ThreadSchedulingGranted>& granted) {
  if (granted || !Asks(asked)) return {};
  return {std::string(which) + ": " + drivers::Describe(asked) +
          " asked, but this run has no such thread to apply it to"};
}

}  // namespace

int ParsePriority(const std::string& flag, const std::string& text) {
  int value = 0;
  if (!ParseInt(text, &value) || value < 0 || value > 99) {
    Reject(flag, text, "an integer in [0, 99] (0: normal scheduling, 1-99: SCHED_FIFO)");
  }
  return value;
}

std::vector<int> ParseCpuList(const std::string& flag, const std::string& text) {
  const std::string accepted = "CPU numbers in [0, " + std::to_string(kHighestCpu) +
                               "] separated by commas, each once, e.g. 3 or 2,3";
  std::vector<int> cpus;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    int cpu = 0;
    if (!ParseInt(text.substr(begin, end - begin), &cpu) || cpu < 0 || cpu > kHighestCpu ||
        std::find(cpus.begin(), cpus.end(), cpu) != cpus.end()) {
      Reject(flag, text, accepted);
    }
    cpus.push_back(cpu);
    if (end == text.size()) break;
    begin = end + 1;
  }
  return cpus;
}

bool AsksForAnything(const SchedulingRequest& request) {
  return Asks(request.loop) || Asks(request.planner) || request.lock_memory;
}

std::vector<std::string> SchedulingWarnings(const SchedulingRequest& request,
                                            const SchedulingOutcome& outcome) {
  std::vector<std::string> lines;
  const auto add = [&](const char* which,
                       const std::optional<drivers::ThreadSchedulingGranted>& granted,
                       const drivers::ThreadScheduling& asked) {
    for (const std::string& w : NotApplied(which, asked, granted)) lines.push_back(w);
    if (granted) {
      for (const std::string& w : granted->warnings) lines.push_back(std::string(which) + ": " + w);
    }
  };
  add("loop thread", outcome.loop, request.loop);
  add("planner thread", outcome.planner, request.planner);
  if (request.lock_memory && outcome.memory && !outcome.memory->locked) {
    lines.push_back("memory: " + outcome.memory->warning);
  }
  return lines;
}

json SchedulingJson(const SchedulingRequest& request, const SchedulingOutcome& outcome) {
  json lock{{"asked", request.lock_memory}};
  lock["granted"] = outcome.memory.has_value() && outcome.memory->locked;
  if (outcome.memory && !outcome.memory->warning.empty()) {
    lock["warning"] = outcome.memory->warning;
  } else {
    lock["warning"] = nullptr;
  }
  return json{
      {"loop", ThreadJson(request.loop, outcome.loop,
                          NotApplied("loop thread", request.loop, outcome.loop))},
      {"planner", ThreadJson(request.planner, outcome.planner,
                             NotApplied("planner thread", request.planner, outcome.planner))},
      {"lock_memory", lock}};
}

std::function<void(const std::string&)> SchedulingWarningSink(std::ostream& err,
                                                              std::shared_ptr<std::ostream> log) {
  return [&err, log = std::move(log)](const std::string& warning) {
    err << "armguard hardware: WARNING: " << warning << "\n";
    *log << "WARNING: scheduling: " << warning << "\n";
    log->flush();
  };
}

RunScheduling::RunScheduling(const SchedulingRequest& request,
                             const std::function<void(const std::string&)>& log,
                             std::function<void(const std::string&)> warn)
    : request_(request), warn_(std::move(warn)) {
  if (request_.lock_memory) outcome_.memory = drivers::LockMemory();
  if (Asks(request_.loop)) {
    outcome_.loop = drivers::ApplyThreadScheduling(pthread_self(), request_.loop);
  }
  if (AsksForAnything(request_)) {
    std::string line = "scheduling: asked: loop " + drivers::Describe(request_.loop) +
                       ", planner " + drivers::Describe(request_.planner) +
                       (request_.lock_memory ? ", memory locked" : "");
    if (outcome_.loop) line += "; loop granted: " + drivers::Describe(*outcome_.loop);
    if (outcome_.memory)
      line += outcome_.memory->locked ? "; memory locked" : "; memory NOT locked";
    log(line);
  }
  SchedulingRequest loop_and_memory = request_;
  loop_and_memory.planner = {};
  for (const std::string& w : SchedulingWarnings(loop_and_memory, outcome_)) warn_(w);
}

RunScheduling::~RunScheduling() { RestoreLoop(); }

void RunScheduling::RestoreLoop() {
  if (loop_restored_) return;
  loop_restored_ = true;
  if (outcome_.loop && !drivers::RestoreThreadScheduling(pthread_self(), *outcome_.loop)) {
    warn_("loop thread: could not restore its scheduling after the run");
  }
}

void RunScheduling::Finish(const std::optional<drivers::ThreadSchedulingGranted>& planner) {
  RestoreLoop();
  outcome_.planner = planner;
  SchedulingRequest planner_only;
  planner_only.planner = request_.planner;
  for (const std::string& w : SchedulingWarnings(planner_only, outcome_)) warn_(w);
}

}  // namespace armguard::cli
