// End-to-end tests of the `armguard` executable's multi-run subcommands
// (issue 5): a campaign of a few dozen short runs completes with zero unsafe
// runs and replays by seed and index; a guard-off campaign reports its unsafe
// runs; the paper set writes its table and figures.
#include <gtest/gtest.h>

#include <signal.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "armguard/cli/campaign.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/tests/cli/campaign_comparison.h"
#include "armguard/tests/cli/command_runner.h"

namespace armguard::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using ArmguardRuns = testing::CommandTest;
using testing::CampaignCsvWithoutTimings;
using testing::CampaignJsonWithoutTimings;
using testing::Outcome;
using testing::ReadFile;

TEST_F(ArmguardRuns, CampaignOfShortRunsIsSafeAndReplayable) {
  const std::string base = Scenario(
      "base.yaml", "simulation: {plant: analytic, duration: 1.5}\nguard: {torque_reserve: 0.05}\n");
  const int count = 36;
  const Outcome o = Run({"campaign", "--count", std::to_string(count), "--seed", "20240611",
                         "--threads", "2", "--out", Path("c"), "--base", base});
  EXPECT_EQ(o.status, 0) << o.out << o.err;
  EXPECT_NE(o.out.find("36 safe, 0 collision, 0 torque_exceeded, 0 failed"), std::string::npos)
      << o.out;
  // Not a terminal: plain progress lines.
  EXPECT_NE(o.err.find("campaign: 36/36 runs"), std::string::npos) << o.err;
  EXPECT_EQ(o.err.find('\r'), std::string::npos);

  const json summary = json::parse(ReadFile(dir_ / "c/campaign.json"));
  EXPECT_EQ(summary["totals"]["runs"], count);
  EXPECT_EQ(summary["totals"]["safe"], count);
  EXPECT_EQ(summary["totals"]["unsafe"], 0);
  EXPECT_TRUE(summary["failing"].empty());
  EXPECT_GT(summary["wall_s"].get<double>(), 0.0);
  EXPECT_LE(summary["totals"]["worst_max_torque_ratio"].get<double>(), 1.0);
  EXPECT_GT(summary["totals"]["worst_min_limit_distance"].get<double>(), 0.0);
  EXPECT_FALSE(fs::exists(dir_ / "c/failing"));

  std::istringstream csv(ReadFile(dir_ / "c/campaign.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("index,kind,plane,period", 0), 0u);
  int rows = 0;
  bool vertical = false, horizontal = false, mismatch = false;
  while (std::getline(csv, line)) {
    EXPECT_EQ(line.rfind(std::to_string(rows) + ",", 0), 0u) << line;
    EXPECT_NE(line.find(",safe,"), std::string::npos) << line;
    vertical = vertical || line.find(",vertical,") != std::string::npos;
    horizontal = horizontal || line.find(",horizontal,") != std::string::npos;
    mismatch = mismatch || line.find("mismatch") != std::string::npos;
    ++rows;
  }
  EXPECT_EQ(rows, count);
  EXPECT_TRUE(vertical && horizontal && mismatch);

  // Run 7 replayed from its scenario file gives the campaign's result.
  const cli::Scenario base_scenario = ParseScenarioFile(base);
  const cli::Scenario seventh = CampaignScenario(base_scenario, 20240611, 7);
  const std::string replay = Scenario("run7.yaml", ScenarioToYaml(seventh));
  const Outcome again = Run({"simulate", replay, "--out", Path("r7")});
  EXPECT_EQ(again.status, 0) << again.out << again.err;
  const json run = json::parse(ReadFile(dir_ / "r7/summary.json"));
  std::istringstream table(ReadFile(dir_ / "c/campaign.csv"));
  for (int k = 0; k <= 8; ++k) std::getline(table, line);  // header + rows 0..7
  std::vector<std::string> fields;
  std::stringstream split(line);
  for (std::string field; std::getline(split, field, ',');) fields.push_back(field);
  ASSERT_GT(fields.size(), 14u);
  EXPECT_EQ(fields[0], "7");
  EXPECT_EQ(std::stod(fields[10]), run["min_limit_distance"][0].get<double>());
  EXPECT_EQ(std::stod(fields[13]), run["max_torque_ratio"][1].get<double>());
  // The same campaign on one thread draws and reports the same runs.
  const Outcome single = Run({"campaign", "--count", "6", "--seed", "20240611", "--threads", "1",
                              "--out", Path("c1"), "--base", base});
  EXPECT_EQ(single.status, 0) << single.err;
  std::istringstream a(ReadFile(dir_ / "c/campaign.csv")), b(ReadFile(dir_ / "c1/campaign.csv"));
  for (int k = 0; k <= 6; ++k) {
    std::string la, lb;
    std::getline(a, la);
    std::getline(b, lb);
    // Up to the timing columns (guard_time_us_median onwards).
    auto cut = [](const std::string& s) {
      std::size_t pos = 0;
      for (int f = 0; f < 20 && pos != std::string::npos; ++f) pos = s.find(',', pos + 1);
      return s.substr(0, pos);
    };
    EXPECT_EQ(cut(la), cut(lb));
  }
}

// Ctrl-C: the runs in progress finish, the finished ones are kept (the
// CSV streamed row by row, a summary of them, exit 4), and --resume
// continues to what the uninterrupted campaign gives.
TEST_F(ArmguardRuns, AnInterruptedCampaignKeepsItsRunsAndResumesToTheSameResult) {
  const std::string base = Scenario(
      "base.yaml", "simulation: {plant: analytic, duration: 1.5}\nguard: {torque_reserve: 0.05}\n");
  const std::vector<std::string> campaign = {"campaign",  "--count", "150",    "--seed", "77",
                                             "--threads", "2",       "--base", base,     "--out"};
  std::vector<std::string> args = campaign;
  args.push_back(Path("c"));
  const pid_t pid = Start(args);
  const fs::path streamed = Path("c.incomplete-" + std::to_string(pid)) + "/campaign.csv";
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  const auto records = [&] {
    std::ifstream in(streamed);
    int n = -1;  // the header
    for (std::string line; std::getline(in, line);) ++n;
    return n;
  };
  while (records() < 10 && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGINT);
  const Outcome interrupted = Wait(pid);
  EXPECT_EQ(interrupted.status, 4) << interrupted.out << interrupted.err;
  const json first = json::parse(ReadFile(dir_ / "c/campaign.json"));
  EXPECT_TRUE(first["interrupted"].get<bool>());
  const long long finished = first["finished"].get<long long>();
  EXPECT_GE(finished, 10);
  EXPECT_LT(finished, 150) << "the campaign ended before the signal: the test proves nothing";
  EXPECT_EQ(first["totals"]["runs"].get<long long>(), finished);
  const std::string kept = ReadFile(dir_ / "c/campaign.csv");
  EXPECT_EQ(std::count(kept.begin(), kept.end(), '\n'), finished + 1);
  EXPECT_NE(interrupted.out.find("interrupted (SIGINT) after " + std::to_string(finished) +
                                 " of 150 runs; continue with: armguard campaign --count 150"),
            std::string::npos)
      << interrupted.out;

  // Resuming with another seed is refused, and changes nothing.
  std::vector<std::string> other = args;
  other[4] = "78";
  other.push_back("--resume");
  const Outcome refused = Run(other);
  EXPECT_EQ(refused.status, 2) << refused.out << refused.err;
  EXPECT_NE(refused.err.find("has seed = 77, this command 78"), std::string::npos) << refused.err;
  EXPECT_EQ(json::parse(ReadFile(dir_ / "c/campaign.json")), first);

  args.push_back("--resume");
  const Outcome resumed = Run(args);
  EXPECT_EQ(resumed.status, 0) << resumed.out << resumed.err;
  std::vector<std::string> whole = campaign;
  whole.push_back(Path("whole"));
  ASSERT_EQ(Run(whole).status, 0);
  EXPECT_EQ(CampaignCsvWithoutTimings(dir_ / "c/campaign.csv"),
            CampaignCsvWithoutTimings(dir_ / "whole/campaign.csv"));
  const json a = json::parse(ReadFile(dir_ / "c/campaign.json"));
  EXPECT_FALSE(a["interrupted"].get<bool>());
  EXPECT_EQ(a["finished"], 150);
  EXPECT_EQ(CampaignJsonWithoutTimings(dir_ / "c/campaign.json"),
            CampaignJsonWithoutTimings(dir_ / "whole/campaign.json"));
}

// A campaign whose base turns the guard off finds unsafe runs, writes their
// scenarios, and exits 1; each failing file replays to the same verdict.
TEST_F(ArmguardRuns, CampaignReportsUnsafeRuns) {
  const std::string base = Scenario(
      "base.yaml", "simulation: {plant: analytic, duration: 1.5}\nguard: {enabled: false}\n");
  const Outcome o =
      Run({"campaign", "--count", "8", "--seed", "3", "--out", Path("c"), "--base", base});
  EXPECT_EQ(o.status, 1) << o.out << o.err;
  const json summary = json::parse(ReadFile(dir_ / "c/campaign.json"));
  ASSERT_GT(summary["totals"]["unsafe"].get<int>(), 0);
  ASSERT_EQ(summary["failing"].size(), summary["totals"]["unsafe"].get<std::size_t>() +
                                           summary["totals"]["failed"].get<std::size_t>());
  const json& first = summary["failing"][0];
  EXPECT_EQ(first["seed"], 3);
  // Named relative to the campaign's folder.
  const std::string file = (dir_ / "c" / first["scenario"].get<std::string>()).string();
  ASSERT_TRUE(fs::exists(file)) << file;
  const Outcome replay = Run({"simulate", file, "--out", Path("replay")});
  EXPECT_EQ(replay.status, 1) << replay.out << replay.err;
  const json run = json::parse(ReadFile(dir_ / "replay/summary.json"));
  EXPECT_EQ(run["status"], first["status"]);
}

// The paper set (on the closed-form plant, to keep the test short): every
// guarded run safe, the guard-off runs colliding, the table, the figures,
// and a run's scenario.yaml replaying it.
TEST_F(ArmguardRuns, PaperSet) {
  const Outcome o = Run({"paper", "--out", Path("paper"), "--plant", "analytic"});
  EXPECT_EQ(o.status, 0) << o.out << o.err;
  EXPECT_TRUE(fs::exists(dir_ / "paper/results.md"));
  std::istringstream csv(ReadFile(dir_ / "paper/results.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("run,", 0), 0u) << line;
  int runs = 0, off = 0;
  while (std::getline(csv, line)) {
    ++runs;
    const std::string name = line.substr(0, line.find(','));
    SCOPED_TRACE(name);
    const json summary = json::parse(ReadFile(dir_ / "paper" / name / "summary.json"));
    const bool guarded = summary["scenario"]["guard"]["enabled"].get<bool>();
    off += !guarded;
    EXPECT_EQ(summary["status"], guarded ? "safe" : "collision");
    EXPECT_EQ(summary["scenario"]["simulation"]["plant"], "analytic");
    EXPECT_TRUE(fs::exists(dir_ / "paper" / name / "run_xy.png"));
    EXPECT_TRUE(fs::exists(dir_ / "paper" / name / "log.csv"));
  }
  EXPECT_EQ(runs, 12);
  EXPECT_EQ(off, 2);
  // The comparison figures in the manner of the paper's (Figs. 6, 10, 12,
  // the penalty (53), guard on/off), with the enlarged views.
  for (const char* figure : {"fig6_T0.2", "fig10_T0.01", "fig12_payload", "penalty_T0.2_high",
                             "penalty_T0.01_low", "guard_on_off_high"}) {
    for (const char* image : {"_angles.png", "_xy.png", "_zoom1.png"}) {
      EXPECT_TRUE(fs::exists(dir_ / "paper/comparisons" / (std::string(figure) + image)))
          << figure << image;
    }
  }
  // A run's scenario file replays it through `simulate`.
  const std::string run = Path("paper/low_T0.2_lambda0/scenario.yaml");
  const Outcome replay = Run({"simulate", run, "--out", Path("replay")});
  EXPECT_EQ(replay.status, 0) << replay.out << replay.err;
  const json a = json::parse(ReadFile(dir_ / "paper/low_T0.2_lambda0/summary.json"));
  const json b = json::parse(ReadFile(dir_ / "replay/summary.json"));
  EXPECT_EQ(a["min_limit_distance"], b["min_limit_distance"]);
  EXPECT_EQ(a["max_torque_ratio"], b["max_torque_ratio"]);
  EXPECT_EQ(a["guard"]["limit"], b["guard"]["limit"]);
  EXPECT_EQ(a["simulation"]["steps"], b["simulation"]["steps"]);
}

}  // namespace
}  // namespace armguard::cli
