#include "armguard/cli/chain_simulate.h"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "armguard/cli/chain_mismatch_estimate.h"
#include "armguard/cli/chain_run.h"
#include "armguard/cli/commands.h"
#include "armguard/cli/log_csv.h"
#include "armguard/cli/run_folder.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/cli/scenario_reader.h"
#include "armguard/cli/stop_signals.h"
#include "armguard/cli/summary.h"
#include "armguard/diagrams/chain_plots.h"
#include "armguard/systems/safety/guard_statistics.h"

namespace armguard::cli {

std::string ChainLogHeader(int joints) {
  std::string header = "t";
  for (const char* name : {"q", "v", "qd", "qr", "vr", "ar", "tau"}) {
    for (int i = 1; i <= joints; ++i) header += "," + std::string(name) + std::to_string(i);
  }
  return header + ",mode";
}

void WriteChainLogRow(std::ostream& log, const diagrams::ChainSample& s, int joints, bool guarded) {
  log << s.time;
  for (const multibody::JointVector<double>* x :
       {&s.q, &s.v, &s.reference, &s.plan_q, &s.plan_v, &s.plan_a, &s.torque}) {
    for (int i = 0; i < joints; ++i) log << ',' << (*x)[i];
  }
  // The two-joint log's mode names (log_csv.h): LogMode's codes are GuardMode's.
  log << ',' << ToString(guarded ? static_cast<LogMode>(s.mode) : LogMode::kOff) << '\n';
  // Row by row: an interrupted or killed run keeps its log to there.
  log.flush();
}

ChainScenario LoadChainScenarioFile(const std::string& path) {
  return ParseChainScenarioText(ReadScenarioFileText(path), path);
}

int SimulateChainToDirectory(const ChainScenario& scenario, const std::string& source,
                             const std::string& dir, std::ostream& out, std::ostream& err) {
  const std::string mismatch = ChainMismatchWarning(scenario);
  if (!mismatch.empty()) err << "armguard simulate: " << mismatch << "\n";
  RunFolder folder("simulate", dir);
  const std::string log_csv = folder.writing() + "/log.csv";
  const std::string scenario_yaml = folder.writing() + "/scenario.yaml";
  const int n = scenario.chain.size();
  ChainRunSummary summary;
  std::string error;
  try {
    {
      std::ofstream file(scenario_yaml);
      file << ChainScenarioToYaml(scenario,
                                  "resolved scenario of this run; replay with:\n"
                                  "  armguard simulate " +
                                      folder.final() + "/scenario.yaml --out DIR");
      if (!file) throw std::runtime_error("cannot write " + scenario_yaml);
    }
    std::ofstream log(log_csv);
    if (!log) throw std::runtime_error("cannot write " + log_csv);
    log.precision(17);
    log << ChainLogHeader(n) << "\n";
    const auto write_row = [&](const diagrams::ChainSample& s) {
      WriteChainLogRow(log, s, n, scenario.guarded);
      if (!log) throw std::runtime_error("cannot write " + log_csv);
    };
    const StopSignals signals(kSimulationStopMessages);
    summary = RunChainScenario(scenario, write_row, [] { return StopSignals::count() > 0; });
    WriteJsonFile(folder.writing() + "/summary.json", ChainSummaryJson(scenario, summary));
    const std::string title = std::string("status ") + ToString(summary.status) + ", guard " +
                              (scenario.guarded ? "on" : "off") +
                              ", T = " + FormatNumber(scenario.guard.period) + " s";
    diagrams::PlotChainLog(scenario.chain, log_csv, folder.writing() + "/run", title);
    folder.Commit();
  } catch (const std::exception& e) {
    error = e.what();
  }
  const diagrams::ChainSimulationResult& result = summary.result;
  const RunStatus status = summary.status;
  out << "armguard simulate: " << source << " -> " << folder.final() << "\n"
      << "chain " << scenario.chain.name << " (" << n << " joints), status "
      << (error.empty() ? ToString(status) : "failed") << "; " << result.collisions.size()
      << " collisions; peak torque "
      << FormatNumber(std::round(result.peak_torque_ratio * 1e4) / 1e4) << " of tau_max; "
      << result.samples << " samples, " << FormatNumber(result.simulated) << " s simulated\n";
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
