// End-to-end tests of the `armguard` executable (issue 5): usage and help,
// check, every class of bad input (exit 2, one message, nothing written to
// --out), simulate's files against the library run of the same scenario, a
// guard-off scenario reported unsafe, and a killed run keeping its log.
// Campaigns and the paper set: armguard_runs_test.cc.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "armguard/cli/log_csv.h"
#include "armguard/cli/run_scenario.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/tests/cli/command_runner.h"

namespace armguard::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using ArmguardCommand = testing::CommandTest;
using testing::Outcome;
using testing::ReadFile;
using testing::WriteFile;

// A short, quick scenario on the closed-form plant: the paper's arm and
// reference, guarded.
const char* const kShort =
    "simulation: {plant: analytic, duration: 2, log_period: 0.01}\n"
    "guard: {period: 0.02}\n";

TEST_F(ArmguardCommand, HelpAndUsage) {
  Outcome o = Run({"--help"});
  EXPECT_EQ(o.status, 0);
  for (const char* word : {"simulate", "paper", "campaign", "check"}) {
    EXPECT_NE(o.out.find(word), std::string::npos) << word;
  }
  for (const char* command : {"simulate", "paper", "campaign", "check"}) {
    o = Run({command, "--help"});
    EXPECT_EQ(o.status, 0) << command;
    EXPECT_NE(o.out.find(std::string("usage: armguard ") + command), std::string::npos) << o.out;
  }
  EXPECT_EQ(Run({}).status, 2);
  o = Run({"simulat", "x.yaml"});
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("unknown subcommand 'simulat'"), std::string::npos) << o.err;
  const std::string ok = Scenario("ok.yaml", kShort);
  o = Run({"simulate", ok});  // no --out
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("--out"), std::string::npos) << o.err;
  o = Run({"simulate", ok, "--out", Path("o"), "--colour"});
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("colour"), std::string::npos) << o.err;
  o = Run({"campaign", "--count", "zero", "--seed", "1", "--out", Path("c")});
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("--count = 'zero'"), std::string::npos) << o.err;
  o = Run({"campaign", "--count", "0", "--seed", "1", "--out", Path("c")});
  EXPECT_EQ(o.status, 2);
  o = Run({"campaign", "--count", "3", "--seed", "-4", "--out", Path("c")});
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("--seed = '-4'"), std::string::npos) << o.err;
  o = Run({"campaign", "--count", "3", "--seed", "4", "--threads", "0", "--out", Path("c")});
  EXPECT_EQ(o.status, 2);
  WriteFile(dir_ / "a_file", "x");
  o = Run({"simulate", ok, "--out", Path("a_file")});
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("not a directory"), std::string::npos) << o.err;
  for (const char* name : {"o", "c"}) EXPECT_FALSE(fs::exists(dir_ / name)) << name;
}

TEST_F(ArmguardCommand, CheckPrintsTheResolvedScenario) {
  const std::string file =
      Scenario("s.yaml", "guard: {lambda: 0.25}\ncontroller: {kv: [12, 16]}\n");
  const Outcome o = Run({"check", file});
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_NE(o.out.find("lambda: 0.25"), std::string::npos);
  EXPECT_NE(o.out.find("kp: [36, 64]"), std::string::npos);  // kv^2 / 4
  EXPECT_NE(o.out.find("max_boxes: 400"), std::string::npos);
  EXPECT_NE(o.out.find("integrator: cvode_bdf"), std::string::npos);
  // The output is itself a scenario file that resolves to the same text.
  const std::string again = Scenario("again.yaml", o.out);
  const Outcome second = Run({"check", again});
  ASSERT_EQ(second.status, 0) << second.err;
  EXPECT_EQ(second.out.substr(second.out.find('\n')), o.out.substr(o.out.find('\n')));
  EXPECT_EQ(ScenarioToYaml(ParseScenarioFile(again)), ScenarioToYaml(ParseScenarioFile(file)));
}

// Every class of bad input: exit 2, one message with file:line, key, value
// and what is accepted, for check, simulate and campaign --base, and no
// output directory.
TEST_F(ArmguardCommand, BadInputExitsTwoAndWritesNothing) {
  struct Case {
    const char* text;
    int line;
    const char* key;
    const char* value;
    const char* accepted;
  };
  const std::vector<Case> cases = {
      {"guard:\n  perod: 0.01\n", 2, "guard.perod", "0.01", "period"},  // unknown key
      {"guard:\n  period: soon\n", 2, "guard.period", "soon", "> 0"},   // wrong type
      {"arm:\n  links:\n    - {mass: -2, length: 0.2}\n    - {mass: 1, length: 0.2}\n", 3,
       "arm.links[0].mass", "-2", "> 0 (kg)"},  // negative mass
      {"limits:\n  position: [[-1, 1], [0.5, -0.5]]\n", 2, "limits.position[1]", "[0.5, -0.5]",
       "lo < hi"},                                                 // lo >= hi
      {"guard:\n  period: 0\n", 2, "guard.period", "0", "> 0 s"},  // period <= 0
      {"initial_state: {q: [0.1, 2.5], v: [0, 0]}\n", 1, "initial_state.q[1]", "2.5",
       "limits.position[1]"},  // outside limits
      {"guard: {period: 0.01\nlimits: [\n", 2, "(document)", "limits: [",
       "sections arm"},  // not YAML
  };
  int k = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string file = Scenario("bad" + std::to_string(k) + ".yaml", c.text);
    const std::string out = Path("out" + std::to_string(k++));
    const std::vector<std::vector<std::string>> commands = {
        {"check", file},
        {"simulate", file, "--out", out},
        {"campaign", "--count", "2", "--seed", "1", "--out", out, "--base", file}};
    for (const auto& command : commands) {
      const Outcome o = Run(command);
      EXPECT_EQ(o.status, 2) << command[0] << ": " << o.err;
      const std::string where = file + ":" + std::to_string(c.line) + ":";
      for (const std::string& part : {where, std::string(c.key), std::string(c.value),
                                      std::string(c.accepted), std::string("accepted: ")}) {
        EXPECT_NE(o.err.find(part), std::string::npos)
            << command[0] << ": '" << part << "' not in: " << o.err;
      }
      // One message: one line.
      EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
      EXPECT_TRUE(o.out.empty()) << o.out;
      EXPECT_FALSE(fs::exists(out)) << command[0];
    }
  }
  // An --out that exists and is empty stays empty.
  fs::create_directories(dir_ / "empty");
  EXPECT_EQ(Run({"simulate", Path("bad0.yaml"), "--out", Path("empty")}).status, 2);
  EXPECT_TRUE(fs::is_empty(dir_ / "empty"));
  const Outcome missing = Run({"simulate", Path("nowhere.yaml"), "--out", Path("m")});
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("cannot be opened"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(dir_ / "m"));
}

// simulate's log.csv and summary.json parse and agree with the library's run
// of the same scenario (the run is deterministic: the same rows, bit for bit).
TEST_F(ArmguardCommand, SimulateAgreesWithTheLibraryRun) {
  const std::string file = Scenario("s.yaml", kShort);
  const Outcome o = Run({"simulate", file, "--out", Path("out")});
  ASSERT_EQ(o.status, 0) << o.out << o.err;
  EXPECT_NE(o.out.find("status: safe"), std::string::npos) << o.out;

  const cli::Scenario scenario = ParseScenarioFile(file);
  const std::string library_log = Path("library_log.csv");
  RunOutputs outputs;
  outputs.log_csv = library_log;
  const RunResult library = RunScenario(scenario, outputs);
  ASSERT_EQ(library.status, RunStatus::kSafe) << library.error;

  const std::string log = ReadFile(dir_ / "out/log.csv");
  EXPECT_EQ(log, ReadFile(library_log));
  const std::vector<LogRow> rows = ReadLogCsv(Path("out/log.csv"));
  ASSERT_EQ(rows.size(), 201u);  // t = 0, 0.01, ..., 2
  EXPECT_EQ(rows.front().t, 0.0);
  EXPECT_NEAR(rows.back().t, 2.0, 1e-12);
  EXPECT_EQ(log.substr(0, log.find('\n')), kLogHeader);

  const json summary = json::parse(ReadFile(dir_ / "out/summary.json"));
  EXPECT_EQ(summary["status"], "safe");
  EXPECT_TRUE(summary["collisions"].empty());
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(summary["min_limit_distance"][i].get<double>(), library.min_limit_distance[i]);
    EXPECT_EQ(summary["max_torque_ratio"][i].get<double>(), library.max_torque_ratio[i]);
    EXPECT_LE(summary["max_torque_ratio"][i].get<double>(), 1.0);
    // The summary's distance is over every integrator step; the log's rows
    // are a subset of instants, so they can only be farther from the limits.
    double closest = 1e9;
    for (const LogRow& row : rows) {
      closest = std::min({closest, row.q[i] - scenario.limits.position_lower[i],
                          scenario.limits.position_upper[i] - row.q[i]});
    }
    EXPECT_GE(closest, library.min_limit_distance[i]);
    EXPECT_GT(library.min_limit_distance[i], 0.0);
  }
  EXPECT_EQ(summary["rms_tracking_error"].get<double>(), library.rms_tracking_error);
  const json& guard = summary["guard"];
  EXPECT_EQ(guard["samples"].get<long>(), library.guard.samples);
  EXPECT_EQ(guard["samples"].get<long>(), 100);  // 2 s at T = 0.02 s
  EXPECT_EQ(guard["track"].get<long>(), library.guard.track);
  EXPECT_EQ(guard["limit"].get<long>(), library.guard.limit);
  EXPECT_EQ(guard["brake"].get<long>(), library.guard.brake);
  EXPECT_EQ(guard["track"].get<long>() + guard["limit"].get<long>() + guard["brake"].get<long>(),
            guard["samples"].get<long>());
  EXPECT_GT(guard["limit"].get<long>() + guard["brake"].get<long>(), 0);  // the reference leaves
  for (const char* key : {"median", "p99", "max"}) {
    EXPECT_TRUE(guard["time_us"][key].is_number()) << key;
  }
  const json& simulation = summary["simulation"];
  EXPECT_EQ(simulation["steps"].get<long>(), library.simulation.steps);
  EXPECT_EQ(simulation["derivative_evaluations"].get<long>(),
            library.simulation.derivative_evaluations);
  EXPECT_GT(simulation["wall_s"].get<double>(), 0.0);
  EXPECT_GT(simulation["realtime_factor"].get<double>(), 0.0);
  // The resolved scenario is in the summary.
  EXPECT_EQ(summary["scenario"]["guard"]["period"].get<double>(), 0.02);
  EXPECT_EQ(summary["scenario"]["simulation"]["plant"], "analytic");
  EXPECT_EQ(summary["scenario"]["arm"]["links"][0]["mass"].get<double>(), 4.185);
  // The guarded log never leaves the limits; modes are the guard's.
  for (const LogRow& row : rows) {
    EXPECT_NE(row.mode, LogMode::kOff);
  }
  for (const char* png : {"run_angles.png", "run_rates.png", "run_xy.png", "run_torque.png"}) {
    const fs::path path = dir_ / "out" / png;
    ASSERT_TRUE(fs::exists(path)) << png;
    EXPECT_EQ(ReadFile(path).substr(1, 3), "PNG") << png;
  }
  // The replayable scenario in the directory resolves to the same scenario.
  EXPECT_EQ(ScenarioToYaml(ParseScenarioFile(Path("out/scenario.yaml"))), ScenarioToYaml(scenario));
}

// The guard off on the paper's scenario: the arm hits its limits; exit 1.
TEST_F(ArmguardCommand, GuardOffIsReportedUnsafe) {
  const std::string file =
      Scenario("off.yaml", "guard: {enabled: false}\nsimulation: {plant: analytic, duration: 2}\n");
  const Outcome o = Run({"simulate", file, "--out", Path("out")});
  EXPECT_EQ(o.status, 1) << o.out << o.err;
  EXPECT_NE(o.out.find("status: collision"), std::string::npos) << o.out;
  const json summary = json::parse(ReadFile(dir_ / "out/summary.json"));
  EXPECT_EQ(summary["status"], "collision");
  ASSERT_FALSE(summary["collisions"].empty());
  const json& first = summary["collisions"][0];
  EXPECT_TRUE(first["joint"] == 1 || first["joint"] == 2);
  EXPECT_GT(first["time"].get<double>(), 1.0);  // q2d reaches its limit at t = 1.21 s
  EXPECT_GT(first["speed"].get<double>(), 0.0);
  EXPECT_LT(std::min(summary["min_limit_distance"][0].get<double>(),
                     summary["min_limit_distance"][1].get<double>()),
            0.0);
  for (const LogRow& row : ReadLogCsv(Path("out/log.csv"))) EXPECT_EQ(row.mode, LogMode::kOff);
  // No guard sample: its timings are undefined, and said so, never "nan".
  EXPECT_NE(o.out.find("guard: 0 samples (track 0, limit 0, brake 0, faults n/a); boxes max n/a"),
            std::string::npos)
      << o.out;
  EXPECT_EQ(o.out.find("nan"), std::string::npos) << o.out;
  EXPECT_TRUE(summary["guard"]["time_us"]["median"].is_null());
}

// A folder given as the scenario file is bad input in every command that
// reads one (it opened as an empty file: the default scenario ran).
TEST_F(ArmguardCommand, AFolderGivenAsTheScenarioIsBadInput) {
  const std::string folder = Path("a_folder");
  fs::create_directories(folder);
  const std::vector<std::vector<std::string>> commands = {
      {"check", folder},
      {"simulate", folder, "--out", Path("out")},
      {"campaign", "--count", "2", "--seed", "1", "--base", folder, "--out", Path("c")},
      {"hardware", folder, "--address", "127.0.0.1:1", "--out", Path("hw")}};
  for (const auto& args : commands) {
    SCOPED_TRACE(args[0]);
    const Outcome o = Run(args);
    EXPECT_EQ(o.status, 2) << o.out << o.err;
    EXPECT_NE(o.err.find("(file) = '" + folder +
                         "': is a folder; accepted: a readable YAML "
                         "scenario file"),
              std::string::npos)
        << o.err;
  }
  EXPECT_FALSE(fs::exists(Path("out")));
  EXPECT_FALSE(fs::exists(Path("c")));
  EXPECT_FALSE(fs::exists(Path("hw")));
}

// Files `check` used to accept although no run could complete them: each
// is bad input now, in check as in simulate and hardware (which write
// nothing and never connect), with the bound in the message.
TEST_F(ArmguardCommand, WhatCheckAcceptsCanRun) {
  std::string huge = "reference:\n  type: knots\n  knots:\n";
  while (huge.size() < 2000000) huge += "    - [0, 0, 0]\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"simulation: {duration: 1e9}\n",
       "simulation.duration = 1e+09: is out of range; accepted: a number in (0, 10000] (s)"},
      {"simulation: {log_period: 1e-12}\n",
       "simulation.log_period = 1e-12: makes more than 1000000 rows of log.csv"},
      {"guard: {period: 1e-9}\n",
       "guard.period = 1e-09: is shorter than the guard can be paced; accepted: >= 1e-04 s"},
      {"arm: {gravity: 1e12}\n",
       "arm.gravity = 1e+12: is out of range; accepted: a number in [0, 100] (m/s^2)"},
      {huge, "is larger than a scenario file may be; accepted: at most 1048576 bytes"}};
  int k = 0;
  for (const auto& [text, message] : cases) {
    SCOPED_TRACE(message);
    const std::string file = Scenario("case" + std::to_string(k++) + ".yaml", text);
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"check", file},
          std::vector<std::string>{"simulate", file, "--out", Path("out")},
          std::vector<std::string>{"hardware", file, "--address", "127.0.0.1:1", "--out",
                                   Path("hw")}}) {
      const Outcome o = Run(args);
      EXPECT_EQ(o.status, 2) << args[0] << ": " << o.out << o.err;
      EXPECT_NE(o.err.find(message), std::string::npos) << args[0] << ": " << o.err;
      EXPECT_EQ(o.err.find("driver:"), std::string::npos) << o.err;  // never connected
    }
    EXPECT_FALSE(fs::exists(Path("out")));
    EXPECT_FALSE(fs::exists(Path("hw")));
  }
}

// Bytes that are not text in a scenario file: the message is whole (a
// reason and what is accepted) and prints no control character.
TEST_F(ArmguardCommand, BinaryBytesInAFileGiveAWholeMessageShownEscaped) {
  const char bytes[] = "guard:\n  period: \x01\x02\0\x1b[2J\x9b\n";
  const std::string file = Scenario("binary.yaml", std::string(bytes, sizeof bytes - 1));
  const Outcome o = Run({"check", file});
  EXPECT_EQ(o.status, 2) << o.err;
  // Where the bytes are, shown escaped, and why, and what is accepted.
  EXPECT_NE(o.err.find("binary.yaml:2:"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("'  period: \\x01\\x02\\x00\\x1b[2J\\x9b'"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("is not valid YAML"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("; accepted: "), std::string::npos) << o.err;
  for (char c : o.err) {
    EXPECT_TRUE(c == '\n' || (static_cast<unsigned char>(c) >= 0x20 && c != 0x7f))
        << "control byte " << static_cast<int>(static_cast<unsigned char>(c)) << " in " << o.err;
  }
}

// A guard period longer than the run: one sample, at t = 0, and the
// summary's modes are the log's.
TEST_F(ArmguardCommand, GuardStatisticsAgreeWithTheLog) {
  const std::string file = Scenario(
      "long_period.yaml", "guard: {period: 5}\nsimulation: {plant: analytic, duration: 4}\n");
  const Outcome o = Run({"simulate", file, "--out", Path("out")});
  EXPECT_EQ(o.status, 0) << o.out << o.err;
  const json summary = json::parse(ReadFile(dir_ / "out/summary.json"));
  const json& guard = summary["guard"];
  EXPECT_EQ(guard["samples"], 1);
  long rows[3] = {0, 0, 0};
  for (const LogRow& row : ReadLogCsv(Path("out/log.csv"))) {
    ASSERT_LT(static_cast<int>(row.mode), 3);
    ++rows[static_cast<int>(row.mode)];
  }
  const char* const modes[] = {"track", "limit", "brake"};
  for (int m = 0; m < 3; ++m) {
    EXPECT_EQ(rows[m] > 0, guard[modes[m]].get<long>() > 0) << modes[m];
  }
  EXPECT_FALSE(guard["time_us"]["median"].is_null());
  EXPECT_EQ(o.out.find("nan"), std::string::npos) << o.out;
}

// A recorded reference from a CSV file runs like knots; check names the
// file it read.
TEST_F(ArmguardCommand, ACsvReferenceRuns) {
  std::string rows = "t,q1,q2,v1,v2\n";
  for (int k = 0; k <= 400; ++k) {
    const double t = 0.005 * k;
    rows += std::to_string(t) + "," + std::to_string(-0.5 + 0.4 * std::sin(t)) + "," +
            std::to_string(0.4 + 0.3 * std::sin(2 * t)) + "," + std::to_string(0.4 * std::cos(t)) +
            "," + std::to_string(0.6 * std::cos(2 * t)) + "\n";
  }
  WriteFile(dir_ / "recorded.csv", rows);
  const std::string file =
      Scenario("csv.yaml",
               "reference: {type: csv, file: recorded.csv}\nsimulation: {plant: analytic, "
               "duration: 2}\n");
  const Outcome check = Run({"check", file});
  EXPECT_EQ(check.status, 0) << check.err;
  EXPECT_NE(check.out.find("file: \"" + (dir_ / "recorded.csv").string() + "\""), std::string::npos)
      << check.out;
  const Outcome run = Run({"simulate", file, "--out", Path("out")});
  EXPECT_EQ(run.status, 0) << run.out << run.err;
  const json summary = json::parse(ReadFile(dir_ / "out/summary.json"));
  EXPECT_EQ(summary["scenario"]["reference"]["rows"], 401);
  EXPECT_TRUE(summary["scenario"]["reference"]["velocities"].get<bool>());
  EXPECT_LT(summary["rms_tracking_error"].get<double>(), 0.01);
}

// A 600 s simulation into DIR/out, started and watched until its log.csv
// (beside out until the run is done, cli/run_folder.h) holds 20000 bytes.
class ArmguardLongRun : public testing::CommandTest {
 protected:
  pid_t StartAndWaitForRows() {
    const std::string file =
        Scenario("long.yaml",
                 "simulation: {plant: simbody, duration: 600, rtol: 1e-10, atol: 1e-12}\n"
                 "reference: {type: sinusoid, amplitude: [0.5, 0.5], frequency: [0.2, 0.3]}\n");
    const pid_t pid = Start({"simulate", file, "--out", Path("out")});
    log_ = dir_ / ("out.incomplete-" + std::to_string(pid)) / "log.csv";
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < deadline &&
           (!fs::exists(log_) || fs::file_size(log_) < 20000)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return pid;
  }
  fs::path log_;
};

// Ctrl-C ends a simulation at the next step and writes all of it up to
// there: the folder in place, summary.json "interrupted" at the time
// reached, every log row up to that time (the buffered ones flushed), exit 4.
TEST_F(ArmguardLongRun, CtrlCEndsTheRunAndWritesItUpToThere) {
  const pid_t pid = StartAndWaitForRows();
  kill(pid, SIGINT);
  const Outcome o = Wait(pid);
  EXPECT_EQ(o.status, 4) << o.out << o.err;
  EXPECT_NE(o.out.find("interrupted at t = "), std::string::npos) << o.out;
  const json summary = json::parse(ReadFile(dir_ / "out/summary.json"));
  EXPECT_EQ(summary["status"], "interrupted");
  const double reached = summary["simulation"]["simulated_s"].get<double>();
  EXPECT_GT(reached, 0.0);
  EXPECT_LT(reached, 600.0);
  const std::vector<LogRow> rows = ReadLogCsv(Path("out/log.csv"));
  ASSERT_GT(rows.size(), 50u);
  // Every row up to the step the run ended at (one per 0.01 s log period).
  EXPECT_LE(rows.back().t, reached);
  EXPECT_GT(rows.back().t, reached - 0.01 - 1e-9);
  EXPECT_EQ(static_cast<double>(rows.size()), std::floor(reached / 0.01 + 1e-9) + 1);
  EXPECT_TRUE(fs::exists(dir_ / "out/run_angles.png")) << "the plots of the run up to there";
}

// log.csv is flushed as it goes: a run killed half-way keeps its rows (but
// the last flush interval's).
TEST_F(ArmguardLongRun, AKilledRunKeepsItsLog) {
  const pid_t pid = StartAndWaitForRows();
  kill(pid, SIGKILL);
  const Outcome o = Wait(pid);
  EXPECT_EQ(o.status, 128 + SIGKILL);
  const std::string text = ReadFile(log_);
  ASSERT_GE(text.size(), 20000u);
  // Every complete row parses; the last line may be cut.
  const std::string complete = text.substr(0, text.rfind('\n') + 1);
  WriteFile(dir_ / "complete.csv", complete);
  const std::vector<LogRow> rows = ReadLogCsv(Path("complete.csv"));
  ASSERT_GT(rows.size(), 50u);
  for (std::size_t k = 1; k < rows.size(); ++k) EXPECT_GT(rows[k].t, rows[k - 1].t);
}

}  // namespace
}  // namespace armguard::cli
