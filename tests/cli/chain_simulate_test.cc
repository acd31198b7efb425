// `armguard simulate` and `armguard check` on chain scenario files, as a
// user runs them (cli/chain_simulate.h): the files a run writes, the
// plant's own collision record behind the verdict, and Ctrl-C.
#include <signal.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "armguard/cli/chain_scenario.h"
#include "armguard/cli/chain_simulate.h"
#include "armguard/tests/cli/command_runner.h"

namespace armguard::cli {
namespace {

using json = nlohmann::json;
using testing::CommandTest;
using testing::Outcome;
using testing::ReadFile;
using testing::WriteFile;
namespace fs = std::filesystem;

// planar3 with joints 1 and 2 driven past both limits (2.4 and 2.6 rad
// ranges), on the closed-form plant.
const char* const kPlanar3 = R"(chain: {preset: planar3}
reference:
  type: sinusoid
  offset: [0, 0, 0]
  amplitude: [2.0, 2.2, 0.5]
  frequency: [0.2, 0.25, 0.3]
simulation: {plant: analytic, duration: DURATION}
guard: {margin: 0.02, enabled: ENABLED}
)";

std::string Planar3(const std::string& duration, bool guarded) {
  std::string text = kPlanar3;
  text.replace(text.find("DURATION"), 8, duration);
  text.replace(text.find("ENABLED"), 7, guarded ? "true" : "false");
  return text;
}

std::vector<std::vector<std::string>> ReadRows(const fs::path& csv) {
  std::istringstream in(ReadFile(csv));
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    rows.emplace_back();
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) rows.back().push_back(cell);
  }
  return rows;
}

class ChainSimulate : public CommandTest {};

TEST_F(ChainSimulate, GuardedRunWritesItsFilesAndStaysInsideTheLimits) {
  WriteFile(dir_ / "p.yaml", Planar3("4", true));
  const Outcome o = Run({"simulate", (dir_ / "p.yaml").string(), "--out", (dir_ / "out").string()});
  ASSERT_EQ(o.status, 0) << o.out << o.err;
  const auto rows = ReadRows(dir_ / "out/log.csv");
  ASSERT_EQ(rows.size(), 401u);  // the header and one row per 0.01 s period
  std::string header;
  for (const std::string& cell : rows[0]) header += (header.empty() ? "" : ",") + cell;
  EXPECT_EQ(header, ChainLogHeader(3));
  EXPECT_EQ(rows[0][1], "q1");
  EXPECT_EQ(rows[0][3], "q3");
  EXPECT_EQ(rows[0].back(), "mode");
  const ChainScenario scenario = LoadChainScenarioFile((dir_ / "out/scenario.yaml").string());
  for (std::size_t k = 1; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].size(), rows[0].size());
    for (int i = 0; i < 3; ++i) {
      const double q = std::stod(rows[k][1 + i]);
      EXPECT_GE(q, scenario.chain.limits[i].position_lower);
      EXPECT_LE(q, scenario.chain.limits[i].position_upper);
    }
  }
  const json summary = json::parse(ReadFile(dir_ / "out/summary.json"));
  EXPECT_EQ(summary["status"], "safe");
  EXPECT_EQ(summary["joints"], 3);
  EXPECT_TRUE(summary["collisions"].empty());  // the plant's own record
  EXPECT_EQ(summary["guard"]["samples"], 400);
  const long modes = summary["guard"]["track"].get<long>() + summary["guard"]["limit"].get<long>() +
                     summary["guard"]["brake"].get<long>();
  EXPECT_EQ(modes, 400);
  EXPECT_GT(summary["guard"]["limit"].get<long>(), 0) << "the reference leaves the limits";
  for (int i = 0; i < 3; ++i) EXPECT_LE(summary["max_torque_ratio"][i].get<double>(), 1.0);
  EXPECT_TRUE(fs::exists(dir_ / "out/run_angles.png"));
}

TEST_F(ChainSimulate, UnguardedRunCrossesTheLimitsAndSaysSo) {
  WriteFile(dir_ / "p.yaml", Planar3("4", false));
  const Outcome o = Run({"simulate", (dir_ / "p.yaml").string(), "--out", (dir_ / "out").string()});
  EXPECT_EQ(o.status, 1) << o.out << o.err;
  const json summary = json::parse(ReadFile(dir_ / "out/summary.json"));
  EXPECT_EQ(summary["status"], "collision");
  ASSERT_FALSE(summary["collisions"].empty());
  EXPECT_GE(summary["collisions"][0]["joint"].get<int>(), 1);
  EXPECT_LE(summary["collisions"][0]["joint"].get<int>(), 2);
  EXPECT_EQ(ReadRows(dir_ / "out/log.csv")[1].back(), "OFF");
}

// The scenario's integrator is the one the run uses, and each of them keeps
// the oracle's verdicts: the guarded run stays clear of every limit, the
// unguarded one crosses (the plant's own record).
TEST_F(ChainSimulate, EveryIntegratorKeepsTheVerdicts) {
  for (const std::string integrator : {"cvode_adams", "arkode_dp5"}) {
    for (const bool guarded : {true, false}) {
      std::string text = Planar3("4", guarded);
      text.replace(text.find("plant: analytic"), 15, "plant: analytic, integrator: " + integrator);
      const fs::path out = dir_ / (integrator + (guarded ? "_guarded" : "_unguarded"));
      WriteFile(dir_ / "p.yaml", text);
      const Outcome o = Run({"simulate", (dir_ / "p.yaml").string(), "--out", out.string()});
      ASSERT_EQ(o.status, guarded ? 0 : 1) << integrator << o.out << o.err;
      EXPECT_EQ(LoadChainScenarioFile((out / "scenario.yaml").string()).integrator,
                systems::IntegratorKindFromString(integrator));
      const json summary = json::parse(ReadFile(out / "summary.json"));
      EXPECT_EQ(summary["status"], guarded ? "safe" : "collision") << integrator;
      EXPECT_EQ(summary["collisions"].empty(), guarded) << integrator;
    }
  }
}

TEST_F(ChainSimulate, CheckPrintsTheResolvedScenarioOrNamesTheBadKey) {
  WriteFile(dir_ / "p.yaml", Planar3("4", true));
  const Outcome good = Run({"check", (dir_ / "p.yaml").string()});
  ASSERT_EQ(good.status, 0) << good.err;
  EXPECT_NE(good.out.find("joints:"), std::string::npos);
  WriteFile(dir_ / "printed.yaml", good.out);
  EXPECT_EQ(ChainScenarioToYaml(LoadChainScenarioFile((dir_ / "printed.yaml").string())),
            ChainScenarioToYaml(LoadChainScenarioFile((dir_ / "p.yaml").string())));
  WriteFile(dir_ / "bad.yaml", "chain: {preset: planar3}\nguard: {period: -1}\n");
  const Outcome bad = Run({"check", (dir_ / "bad.yaml").string()});
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("bad.yaml:2:"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("guard.period = -1"), std::string::npos) << bad.err;
}

TEST_F(ChainSimulate, CtrlCEndsTheRunWithItsLogUpToThere) {
  WriteFile(dir_ / "p.yaml", Planar3("600", true));
  const pid_t pid =
      Start({"simulate", (dir_ / "p.yaml").string(), "--out", (dir_ / "out").string()});
  const fs::path log = dir_ / ("out.incomplete-" + std::to_string(pid)) / "log.csv";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline &&
         (!fs::exists(log) || fs::file_size(log) < 20000)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGINT);
  const Outcome o = Wait(pid);
  EXPECT_EQ(o.status, 4) << o.out << o.err;
  // What the interrupt does in a simulation, not on hardware.
  EXPECT_NE(o.err.find("the run ends at the next sample"), std::string::npos) << o.err;
  EXPECT_EQ(o.err.find("motors"), std::string::npos) << o.err;
  const json summary = json::parse(ReadFile(dir_ / "out/summary.json"));
  EXPECT_EQ(summary["status"], "interrupted");
  const double reached = summary["simulation"]["simulated_s"].get<double>();
  EXPECT_GT(reached, 0.0);
  EXPECT_LT(reached, 600.0);
  // Every sample up to there was logged: one row per period.
  const auto rows = ReadRows(dir_ / "out/log.csv");
  EXPECT_EQ(static_cast<double>(rows.size() - 1), std::round(reached / 0.01));
  EXPECT_NEAR(std::stod(rows.back()[0]), reached, 1e-9);
}

}  // namespace
}  // namespace armguard::cli
