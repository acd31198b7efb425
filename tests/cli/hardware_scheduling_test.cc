// The scheduling flags of `armguard hardware` and what summary.json reports
// about them (cli/hardware_scheduling.h).

#include "armguard/cli/hardware_scheduling.h"

#include <gtest/gtest.h>
#include <pthread.h>

#include <functional>
#include <stdexcept>
#include <string>

namespace armguard::cli {
namespace {

std::string Rejection(const std::function<void()>& parse) {
  try {
    parse();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(HardwareScheduling, ParsesPrioritiesAndCpuLists) {
  EXPECT_EQ(ParsePriority("loop-priority", "0"), 0);
  EXPECT_EQ(ParsePriority("loop-priority", "80"), 80);
  EXPECT_EQ(ParsePriority("loop-priority", "99"), 99);
  EXPECT_EQ(ParseCpuList("loop-cpus", "3"), std::vector<int>{3});
  EXPECT_EQ(ParseCpuList("loop-cpus", "2,3"), (std::vector<int>{2, 3}));
  EXPECT_EQ(ParseCpuList("loop-cpus", "1023"), std::vector<int>{1023});
  for (const char* bad : {"100", "-1", "", "8x", "1.5"}) {
    EXPECT_EQ(Rejection([&] { ParsePriority("loop-priority", bad); }),
              std::string("--loop-priority = '") + bad +
                  "' is not accepted; accepted: an integer in [0, 99] (0: normal scheduling, "
                  "1-99: SCHED_FIFO)");
  }
  for (const char* bad : {"", "1,", ",1", "1,1", "1024", "-1", "a", "1;2"}) {
    EXPECT_EQ(Rejection([&] { ParseCpuList("planner-cpus", bad); }),
              std::string("--planner-cpus = '") + bad +
                  "' is not accepted; accepted: CPU numbers in [0, 1023] separated by commas, "
                  "each once, e.g. 3 or 2,3");
  }
}

TEST(HardwareScheduling, ReportsAskedAndGranted) {
  SchedulingRequest request;
  request.loop.fifo_priority = 50;
  request.loop.cpus = {1};
  request.planner.fifo_priority = 40;
  request.lock_memory = true;
  SchedulingOutcome outcome;
  drivers::ThreadSchedulingGranted loop;
  loop.fifo = false;  // refused
  loop.cpus = {1};
  loop.warnings = {"SCHED_FIFO priority 50 refused: Operation not permitted"};
  outcome.loop = loop;
  outcome.memory = drivers::MemoryLockGranted{false, "mlockall refused"};
  const auto json = SchedulingJson(request, outcome);
  EXPECT_EQ(json["loop"]["asked"]["fifo_priority"], 50);
  EXPECT_EQ(json["loop"]["asked"]["cpus"], nlohmann::ordered_json::array({1}));
  EXPECT_EQ(json["loop"]["granted"]["policy"], "SCHED_OTHER");
  EXPECT_EQ(json["loop"]["granted"]["priority"], 0);
  EXPECT_EQ(json["loop"]["granted"]["cpus"], nlohmann::ordered_json::array({1}));
  EXPECT_EQ(json["loop"]["warnings"][0], "SCHED_FIFO priority 50 refused: Operation not permitted");
  // The planner was asked for, but no planner thread took it: null, and said.
  EXPECT_TRUE(json["planner"]["granted"].is_null());
  EXPECT_EQ(json["planner"]["asked"]["fifo_priority"], 40);
  ASSERT_EQ(json["planner"]["warnings"].size(), 1u);
  EXPECT_NE(json["planner"]["warnings"][0].get<std::string>().find("no such thread"),
            std::string::npos);
  EXPECT_TRUE(json["lock_memory"]["asked"].get<bool>());
  EXPECT_FALSE(json["lock_memory"]["granted"].get<bool>());
  EXPECT_EQ(json["lock_memory"]["warning"], "mlockall refused");
  const auto warnings = SchedulingWarnings(request, outcome);
  ASSERT_EQ(warnings.size(), 3u);
  EXPECT_EQ(warnings[0], "loop thread: SCHED_FIFO priority 50 refused: Operation not permitted");
  EXPECT_EQ(warnings[1].rfind("planner thread: SCHED_FIFO 40", 0), 0u) << warnings[1];
  EXPECT_EQ(warnings[2], "memory: mlockall refused");
}

TEST(HardwareScheduling, NothingAskedNothingReported) {
  const SchedulingRequest request;
  EXPECT_FALSE(AsksForAnything(request));
  const auto json = SchedulingJson(request, SchedulingOutcome{});
  EXPECT_TRUE(json["loop"]["granted"].is_null());
  EXPECT_TRUE(json["loop"]["warnings"].empty());
  EXPECT_TRUE(json["planner"]["warnings"].empty());
  EXPECT_FALSE(json["lock_memory"]["granted"].get<bool>());
  EXPECT_TRUE(SchedulingWarnings(request, SchedulingOutcome{}).empty());
}

// The real thing on this thread, whether or not the system grants it.
TEST(HardwareScheduling, ReportOfARealRequestMatchesTheSystem) {
  SchedulingRequest request;
  request.loop.fifo_priority = 5;
  SchedulingOutcome outcome;
  outcome.loop = drivers::ApplyThreadScheduling(pthread_self(), request.loop);
  int policy = 0;
  sched_param parameters{};
  ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &parameters), 0);
  const auto json = SchedulingJson(request, outcome);
  EXPECT_EQ(json["loop"]["granted"]["policy"], policy == SCHED_FIFO ? "SCHED_FIFO" : "SCHED_OTHER");
  EXPECT_EQ(json["loop"]["granted"]["priority"], parameters.sched_priority);
  EXPECT_EQ(json["loop"]["warnings"].empty(),
            policy == SCHED_FIFO && parameters.sched_priority == 5);
  EXPECT_TRUE(drivers::RestoreThreadScheduling(pthread_self(), *outcome.loop));
}

}  // namespace
}  // namespace armguard::cli
