#include "armguard/cli/simulate.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "armguard/cli/commands.h"
#include "armguard/cli/run_folder.h"
#include "armguard/cli/run_options.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/cli/stop_signals.h"
#include "armguard/cli/summary.h"

namespace armguard::cli {

namespace fs = std::filesystem;

Scenario LoadScenarioForRun(const std::string& path) {
  Scenario scenario = ParseScenarioFile(path);
  try {
    ValidateForRun(scenario);
  } catch (const std::invalid_argument& e) {
    // The scenario rules should have caught it; still a bad input, with the
    // library's own message.
    throw ScenarioError(path, 0, 0, "(scenario)", "(resolved scenario)", e.what(),
                        "a scenario the simulation libraries accept");
  }
  return scenario;
}

SimulateFiles SimulateFilesIn(const std::string& dir) {
  SimulateFiles files;
  files.log_csv = dir + "/log.csv";
  files.summary_json = dir + "/summary.json";
  files.scenario_yaml = dir + "/scenario.yaml";
  return files;
}

SimulateFiles SimulateInto(const Scenario& scenario, const std::string& dir,
                           const std::string& final_dir, bool plots, RunResult* result) {
  SimulateFiles files = SimulateFilesIn(dir);
  {
    std::ofstream out(files.scenario_yaml);
    out << ScenarioToYaml(scenario,
                          "resolved scenario of this run; replay with:\n"
                          "  armguard simulate " +
                              SimulateFilesIn(final_dir).scenario_yaml + " --out DIR");
    if (!out) throw std::runtime_error("cannot write " + files.scenario_yaml);
  }
  {
    // From here a SIGINT or SIGTERM ends the run at the next step, with its
    // log, summary and plots, instead of killing the process.
    const StopSignals signals(kSimulationStopMessages);
    RunOutputs outputs;
    outputs.log_csv = files.log_csv;
    outputs.stop_requested = [] { return StopSignals::count() > 0; };
    *result = RunScenario(scenario, outputs);
  }
  WriteJsonFile(files.summary_json, SummaryJson(scenario, *result));
  if (plots && fs::exists(files.log_csv)) {
    std::ostringstream title;
    title << "status " << ToString(result->status) << ", guard "
          << (scenario.guard.enabled ? "on" : "off")
          << ", T = " << FormatNumber(scenario.guard.period) << " s";
    files.plots = PlotScenarioRun(scenario, files.log_csv, dir + "/run", title.str());
  }
  return files;
}

std::string DescribeWritten(const std::vector<std::string>& files, const std::string& final_dir) {
  std::string text;
  for (const std::string& file : files) {
    const std::string named = final_dir + "/" + fs::path(file).filename().string();
    std::error_code error;
    if (!fs::exists(named, error)) continue;
    text += (text.empty() ? "wrote " : ", ") + named;
  }
  return text;
}

std::string DescribeResult(const RunResult& r) {
  std::ostringstream text;
  // "n/a" where a figure is not defined (no guard sample timed, ...).
  const auto n = [](double x) {
    return std::isfinite(x) ? FormatNumber(std::round(x * 1e6) / 1e6) : std::string("n/a");
  };
  text << "status: " << ToString(r.status);
  if (!r.error.empty()) text << " (" << r.error << ")";
  text << "\n";
  text << "collisions: " << r.collisions.size();
  for (std::size_t k = 0; k < r.collisions.size() && k < 4; ++k) {
    const auto& c = r.collisions[k];
    text << "  [joint " << c.joint << " at t = " << n(c.time) << " s, " << n(c.speed) << " rad/s]";
  }
  if (r.collisions.size() > 4) text << "  ... (all in summary.json)";
  text << "\n";
  text << "min limit distance: [" << n(r.min_limit_distance[0]) << ", "
       << n(r.min_limit_distance[1]) << "] rad; max torque ratio: [" << n(r.max_torque_ratio[0])
       << ", " << n(r.max_torque_ratio[1]) << "]; rms tracking error: " << n(r.rms_tracking_error)
       << " rad\n";
  const auto& g = r.guard;
  const auto count = [](long c) { return c >= 0 ? std::to_string(c) : std::string("n/a"); };
  text << "guard: " << g.samples << " samples (track " << g.track << ", limit " << g.limit
       << ", brake " << g.brake << ", faults " << count(g.faults) << ")";
  if (g.samples > 0) {
    text << "; time per sample median " << n(g.time_us_median) << " us, p99 " << n(g.time_us_p99)
         << " us, max " << n(g.time_us_max) << " us";
  }
  text << "; boxes max " << count(g.boxes_max);
  if (g.brake_unverified > 0) {
    text << "; " << g.brake_unverified
         << " BRAKE periods not verified to keep the controller brake (docs/method.md section 7)";
  }
  text << "\n";
  const auto& s = r.simulation;
  text << "simulation: " << s.steps << " steps, " << s.derivative_evaluations
       << " derivative evaluations, wall " << n(s.wall_s) << " s (" << n(s.realtime_factor)
       << " x real time)\n";
  return text.str();
}

int SimulateToDirectory(const Scenario& scenario, const std::string& source, const std::string& dir,
                        std::ostream& out, std::ostream& err) {
  RunFolder folder("simulate", dir);
  RunResult result;
  SimulateFiles files;
  try {
    files = SimulateInto(scenario, folder.writing(), folder.final(), /*plots=*/true, &result);
    folder.Commit();
  } catch (const std::exception& e) {
    out << "armguard simulate: " << source << " -> " << dir << "\n" << DescribeResult(result);
    err << "armguard simulate: " << e.what() << "; what the run wrote is in " << folder.writing()
        << "\n";
    return kExitFailure;
  }
  out << "armguard simulate: " << source << " -> " << folder.final() << "\n"
      << DescribeResult(result);
  std::vector<std::string> written = {files.log_csv, files.summary_json, files.scenario_yaml};
  written.insert(written.end(), files.plots.begin(), files.plots.end());
  out << DescribeWritten(written, folder.final()) << "\n";
  if (result.interrupted) {
    out << "interrupted at t = " << FormatNumber(result.simulated_s) << " s of "
        << FormatNumber(scenario.simulation.duration) << " s: the files hold the run up to there\n";
  }
  return ExitStatusOf(result, "simulate", err);
}

}  // namespace armguard::cli
