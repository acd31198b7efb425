#include "armguard/cli/chain_simulate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "armguard/cli/commands.h"
#include "armguard/cli/log_csv.h"
#include "armguard/cli/run_folder.h"
#include "armguard/cli/run_scenario.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/cli/scenario_reader.h"
#include "armguard/cli/stop_signals.h"
#include "armguard/cli/summary.h"
#include "armguard/cli/version.h"
#include "armguard/diagrams/chain_plots.h"
#include "armguard/systems/safety/guard_statistics.h"

namespace armguard::cli {
namespace {

using json = nlohmann::ordered_json;

json Number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json PerJoint(int n, const multibody::JointVector<double>& x) {
  json list = json::array();
  for (int i = 0; i < n; ++i) list.push_back(Number(x[i]));
  return list;
}

// What the summary needs, gathered sample by sample in bounded memory.
struct RunTally {
  explicit RunTally(const ChainScenario& scenario) : n(scenario.chain.size()) {
    min_limit_distance.fill(INFINITY);
  }
  void Add(const ChainScenario& scenario, const diagrams::ChainSample& sample) {
    for (int i = 0; i < n; ++i) {
      const multibody::ChainJointLimits& l = scenario.chain.limits[i];
      min_limit_distance[i] = std::min(
          min_limit_distance[i], std::min(sample.q[i] - l.position_lower, l.position_upper - sample.q[i]));
      const double error = sample.q[i] - sample.plan_q[i];
      squared_error += error * error;
    }
    ++samples;
    if (!scenario.guarded) return;
    ++modes[sample.mode];
    ++enclosures[sample.torque_enclosures];
    cut += sample.budget_cut;
  }
  // The nearest-rank percentile of the enclosure counts.
  long Percentile(double fraction) const {
    long total = 0;
    for (const auto& [value, count] : enclosures) total += count;
    const long rank = std::max(1L, static_cast<long>(std::ceil(fraction * total)));
    long seen = 0;
    for (const auto& [value, count] : enclosures) {
      seen += count;
      if (seen >= rank) return value;
    }
    return 0;
  }

  int n;
  long samples = 0, cut = 0;
  double squared_error = 0.0;
  multibody::JointVector<double> min_limit_distance{};
  std::map<int, long> modes;
  std::map<long, long> enclosures;  // value -> samples: at most max_enclosures + 1 entries
};

RunStatus StatusOf(const diagrams::ChainSimulationResult& result) {
  if (!result.collisions.empty()) return RunStatus::kCollision;
  if (result.peak_torque_ratio > 1.0) return RunStatus::kTorqueExceeded;
  if (result.interrupted) return RunStatus::kInterrupted;
  return RunStatus::kSafe;
}

const char* ModeName(int mode) {
  return mode == static_cast<int>(safety::GuardMode::kTrack)   ? "TRACK"
         : mode == static_cast<int>(safety::GuardMode::kLimit) ? "LIMIT"
                                                                : "BRAKE";
}

// summary.json's keys for the modes, as in the two-joint summary.
const char* ModeKey(safety::GuardMode mode) {
  return mode == safety::GuardMode::kTrack   ? "track"
         : mode == safety::GuardMode::kLimit ? "limit"
                                             : "brake";
}

json SummaryOf(const ChainScenario& scenario, const diagrams::ChainSimulationResult& result,
               const RunTally& tally, RunStatus status, double wall_s) {
  const int n = scenario.chain.size();
  json summary;
  summary["armguard_version"] = ArmguardVersion();
  summary["chain"] = scenario.chain.name;
  summary["joints"] = n;
  summary["status"] = ToString(status);
  summary["collisions"] = json::array();
  for (const multibody::CollisionEvent& c : result.collisions) {
    summary["collisions"].push_back(
        {{"joint", c.joint + 1},
         {"limit", c.limit == multibody::JointLimitSide::kLower ? "lower" : "upper"},
         {"time", c.time},
         {"speed", c.speed}});
  }
  summary["min_limit_distance"] = PerJoint(n, tally.min_limit_distance);
  multibody::JointVector<double> ratio{};
  for (int i = 0; i < n; ++i) ratio[i] = result.peak_torque[i] / scenario.chain.limits[i].torque;
  summary["max_torque_ratio"] = PerJoint(n, ratio);
  summary["rms_tracking_error"] =
      Number(tally.samples > 0 ? std::sqrt(tally.squared_error / (tally.samples * n)) : NAN);
  json guard;
  guard["enabled"] = scenario.guarded;
  guard["samples"] = scenario.guarded ? tally.samples : 0;
  for (const safety::GuardMode mode :
       {safety::GuardMode::kTrack, safety::GuardMode::kLimit, safety::GuardMode::kBrake}) {
    const auto it = tally.modes.find(static_cast<int>(mode));
    guard[ModeKey(mode)] = it == tally.modes.end() ? 0 : it->second;
  }
  guard["enclosures_median"] = tally.Percentile(0.5);
  guard["enclosures_p99"] = tally.Percentile(0.99);
  guard["enclosures_max"] = tally.enclosures.empty() ? 0 : tally.enclosures.rbegin()->first;
  guard["budget_cut_samples"] = tally.cut;
  summary["guard"] = guard;
  summary["simulation"] = {{"samples", result.samples},
                           {"simulated_s", result.simulated},
                           {"duration_s", scenario.duration},
                           {"wall_s", wall_s},
                           {"realtime_factor", Number(result.simulated / wall_s)}};
  return summary;
}

}  // namespace

std::string ChainLogHeader(int joints) {
  std::string header = "t";
  for (const char* name : {"q", "v", "qd", "qr", "vr", "ar", "tau"}) {
    for (int i = 1; i <= joints; ++i) header += "," + std::string(name) + std::to_string(i);
  }
  return header + ",mode";
}

ChainScenario LoadChainScenarioFile(const std::string& path) {
  return ParseChainScenarioText(ReadScenarioFileText(path), path);
}

int SimulateChainToDirectory(const ChainScenario& scenario, const std::string& source,
                             const std::string& dir, std::ostream& out, std::ostream& err) {
  RunFolder folder("simulate", dir);
  const std::string log_csv = folder.writing() + "/log.csv";
  const std::string scenario_yaml = folder.writing() + "/scenario.yaml";
  const int n = scenario.chain.size();
  diagrams::ChainSimulationResult result;
  RunStatus status = RunStatus::kFailed;
  std::string error;
  try {
    {
      std::ofstream file(scenario_yaml);
      file << ChainScenarioToYaml(scenario, "resolved scenario of this run; replay with:\n"
                                            "  armguard simulate " +
                                                folder.final() + "/scenario.yaml --out DIR");
      if (!file) throw std::runtime_error("cannot write " + scenario_yaml);
    }
    std::ofstream log(log_csv);
    if (!log) throw std::runtime_error("cannot write " + log_csv);
    log.precision(17);
    log << ChainLogHeader(n) << "\n";
    RunTally tally(scenario);
    diagrams::ChainSimulationOptions options = ChainSimulationOptionsOf(scenario);
    options.keep_samples = false;
    options.on_sample = [&](const diagrams::ChainSample& s) {
      tally.Add(scenario, s);
      log << s.time;
      for (const multibody::JointVector<double>* x :
           {&s.q, &s.v, &s.reference, &s.plan_q, &s.plan_v, &s.plan_a, &s.torque}) {
        for (int i = 0; i < n; ++i) log << ',' << (*x)[i];
      }
      log << ',' << (scenario.guarded ? ModeName(s.mode) : ToString(LogMode::kOff)) << '\n';
      // Row by row: an interrupted or killed run keeps its log to there.
      log.flush();
      if (!log) throw std::runtime_error("cannot write " + log_csv);
    };
    const StopSignals signals;
    options.stop_requested = [] { return StopSignals::count() > 0; };
    const auto start = std::chrono::steady_clock::now();
    result = diagrams::RunChainSimulation(options);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    status = StatusOf(result);
    WriteJsonFile(folder.writing() + "/summary.json",
                  SummaryOf(scenario, result, tally, status, wall_s));
    const std::string title = std::string("status ") + ToString(status) + ", guard " +
                              (scenario.guarded ? "on" : "off") +
                              ", T = " + FormatNumber(scenario.guard.period) + " s";
    diagrams::PlotChainLog(scenario.chain, log_csv, folder.writing() + "/run", title);
    folder.Commit();
  } catch (const std::exception& e) {
    error = e.what();
  }
  out << "armguard simulate: " << source << " -> " << folder.final() << "\n"
      << "chain " << scenario.chain.name << " (" << n << " joints), status "
      << (error.empty() ? ToString(status) : "failed") << "; " << result.collisions.size()
      << " collisions; peak torque " << FormatNumber(std::round(result.peak_torque_ratio * 1e4) / 1e4)
      << " of tau_max; " << result.samples << " samples, " << FormatNumber(result.simulated)
      << " s simulated\n";
  if (!error.empty()) {
    err << "armguard simulate: " << error << "; what the run wrote is in " << folder.writing()
        << "\n";
    return kExitFailure;
  }
  out << "wrote " << folder.final() << "/log.csv, summary.json, scenario.yaml, run_angles.png\n";
  switch (status) {
    case RunStatus::kSafe:
      return kExitSafe;
    case RunStatus::kInterrupted:
      return kExitInterrupted;
    default:
      return kExitUnsafe;
  }
}

}  // namespace armguard::cli
