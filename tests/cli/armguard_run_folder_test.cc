// One run per output folder (cli/run_folder.h, issue 10): a second run into
// a folder in use is refused naming the process that holds it; a folder
// holds one run's files or none (a later run replaces an earlier one
// whole, a killed run keeps its log in DIR.incomplete-<pid> and leaves DIR
// as it was); an unwritable --out, or a folder of someone else's files, is
// bad input. Each against the built executable.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "armguard/tests/cli/command_runner.h"

namespace armguard::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

using ArmguardRunFolder = testing::CommandTest;
using testing::CountLines;
using testing::Outcome;
using testing::ReadFile;

// Waits (up to 60 s) until `file` has more than `lines` lines.
bool WaitForLines(const fs::path& file, int lines) {
  const auto give_up = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < give_up) {
    if (fs::exists(file) && CountLines(file) > lines) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

// Whatever is beside `dir` besides `dir` itself and what the test wrote.
std::vector<std::string> LeftBeside(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir.parent_path())) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(dir.filename().string() + ".", 0) == 0) names.push_back(name);
  }
  return names;
}

// The paper's run on the analytic plant, long enough to be caught running.
constexpr const char* kLongRun =
    "simulation: {plant: analytic, duration: 400, log_period: 0.001}\n";

TEST_F(ArmguardRunFolder, ASecondRunIntoAFolderInUseIsRefusedNamingTheProcess) {
  const std::string scenario = Scenario("long.yaml", kLongRun);
  const fs::path out = Path("out");
  const pid_t first = Start({"simulate", scenario, "--out", out.string()}, "first.");
  ASSERT_TRUE(WaitForLines(
      fs::path(out.string() + ".incomplete-" + std::to_string(first)) / "log.csv", 10));
  const Outcome second = Run({"simulate", Scenario("short.yaml", ""), "--out", out.string()});
  EXPECT_EQ(second.status, 2) << second.out << second.err;
  EXPECT_NE(second.err.find("--out '" + out.string() + "' is in use by another run, process " +
                            std::to_string(first)),
            std::string::npos)
      << second.err;
  EXPECT_EQ(second.out, "");  // nothing claimed, nothing written
  kill(first, SIGKILL);
  Wait(first, "first.");
  EXPECT_FALSE(fs::exists(out));  // the first never finished
}

TEST_F(ArmguardRunFolder, ALaterRunReplacesAnEarlierOneWhole) {
  const fs::path out = Path("out");
  const Outcome safe = Run(
      {"simulate", Scenario("safe.yaml", "simulation: {duration: 4}\n"), "--out", out.string()});
  ASSERT_EQ(safe.status, 0) << safe.out << safe.err;
  EXPECT_EQ(CountLines(out / "log.csv"), 402);  // header, t = 0 .. 4 s every 10 ms
  // The guard off: a collision (exit 1), a shorter run, no plots asked
  // for beyond its own.
  const Outcome unsafe = Run(
      {"simulate", Scenario("unsafe.yaml", "guard: {enabled: false}\nsimulation: {duration: 2}\n"),
       "--out", out.string()});
  ASSERT_EQ(unsafe.status, 1) << unsafe.out << unsafe.err;
  EXPECT_EQ(CountLines(out / "log.csv"), 202);  // only the second run's rows
  const auto summary = json::parse(ReadFile(out / "summary.json"));
  EXPECT_EQ(summary["status"], "collision");
  EXPECT_EQ(summary["scenario"]["simulation"]["duration"].get<double>(), 2.0);
  EXPECT_NE(ReadFile(out / "scenario.yaml").find("enabled: false"), std::string::npos);
  EXPECT_TRUE(LeftBeside(out).empty()) << LeftBeside(out).front();  // no lock, no copies
  // stdout names the files where they are now, each one there.
  EXPECT_NE(
      unsafe.out.find("wrote " + out.string() + "/log.csv, " + out.string() + "/summary.json"),
      std::string::npos)
      << unsafe.out;
}

TEST_F(ArmguardRunFolder, AKilledRunKeepsItsLogBesideTheFolderAndLeavesTheFolderAsItWas) {
  const fs::path out = Path("out");
  ASSERT_EQ(Run({"simulate", Scenario("safe.yaml", ""), "--out", out.string()}).status, 0);
  const std::string before = ReadFile(out / "summary.json");
  const pid_t run = Start({"simulate", Scenario("long.yaml", kLongRun), "--out", out.string()});
  const fs::path incomplete = out.string() + ".incomplete-" + std::to_string(run);
  ASSERT_TRUE(WaitForLines(incomplete / "log.csv", 100));
  kill(run, SIGKILL);
  EXPECT_EQ(Wait(run).status, 128 + SIGKILL);
  // The folder as the earlier run left it; the killed run's log, flushed
  // row by row, in its clearly named place.
  EXPECT_EQ(ReadFile(out / "summary.json"), before);
  EXPECT_GT(CountLines(incomplete / "log.csv"), 100);
  EXPECT_EQ(ReadFile(incomplete / "log.csv").find('\0'), std::string::npos);
  EXPECT_FALSE(fs::exists(incomplete / "summary.json"));
  // The lock died with the process: the next run goes ahead, and leaves
  // the killed run's files alone.
  const Outcome next = Run({"simulate", Scenario("again.yaml", ""), "--out", out.string()});
  EXPECT_EQ(next.status, 0) << next.err;
  EXPECT_TRUE(fs::exists(incomplete / "log.csv"));
}

TEST_F(ArmguardRunFolder, AnUnwritableOutIsBadInput) {
  for (const char* command : {"simulate", "campaign", "paper"}) {
    SCOPED_TRACE(command);
    std::vector<std::string> args = {command};
    if (std::string(command) == "simulate") args.push_back(Scenario("s.yaml", ""));
    if (std::string(command) == "campaign") {
      for (const char* a : {"--count", "2", "--seed", "1"}) args.push_back(a);
    }
    args.insert(args.end(), {"--out", "/proc/armguard_out"});
    const Outcome o = Run(args);
    EXPECT_EQ(o.status, 2) << o.out << o.err;
    EXPECT_NE(o.err.find("--out '/proc/armguard_out' cannot be written"), std::string::npos)
        << o.err;
    EXPECT_NE(o.err.find("accepted: a folder this user can create and write"), std::string::npos)
        << o.err;
    EXPECT_EQ(o.out.find("wrote"), std::string::npos) << o.out;  // no summary, no figures
  }
}

TEST_F(ArmguardRunFolder, AFolderOfOtherFilesIsNeverReplaced) {
  const fs::path mine = Path("mine");
  fs::create_directories(mine);
  testing::WriteFile(mine / "thesis.tex", "\\documentclass{article}\n");
  const Outcome o = Run({"simulate", Scenario("s.yaml", ""), "--out", mine.string()});
  EXPECT_EQ(o.status, 2) << o.out << o.err;
  EXPECT_NE(o.err.find("holds files no armguard run wrote"), std::string::npos) << o.err;
  EXPECT_EQ(ReadFile(mine / "thesis.tex"), "\\documentclass{article}\n");
  EXPECT_TRUE(LeftBeside(mine).empty()) << LeftBeside(mine).front();
  // An empty folder is taken.
  const fs::path empty = Path("empty");
  fs::create_directories(empty);
  EXPECT_EQ(Run({"simulate", Scenario("s.yaml", ""), "--out", empty.string()}).status, 0);
  EXPECT_TRUE(fs::exists(empty / "summary.json"));
}

}  // namespace
}  // namespace armguard::cli
