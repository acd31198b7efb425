#include "armguard/cli/chain_hardware_command.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <vector>

#include "armguard/cli/chain_mismatch_estimate.h"
#include "armguard/cli/chain_run.h"
#include "armguard/cli/chain_simulate.h"
#include "armguard/cli/commands.h"
#include "armguard/cli/hardware.h"
#include "armguard/cli/hardware_json.h"
#include "armguard/cli/run_folder.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/cli/signal_stopped_run.h"
#include "armguard/cli/simulate.h"
#include "armguard/cli/summary.h"
#include "armguard/diagrams/chain_plots.h"

namespace armguard::cli {
namespace {

using json = nlohmann::ordered_json;

json DriverJson(const diagrams::ChainHardwareResult& r, const std::string& host, std::uint16_t port,
                double period) {
  json driver{{"address", host + ":" + std::to_string(port)},
              {"period", period},
              {"start_state", r.start_state}};
  AddRunEnd(r, &driver);
  return driver;
}

// The controlled stop before the motors went off; null after a fault that
// ended the run at once.
json StopJson(const diagrams::ChainHardwareResult& r) {
  if (r.faulted) return json(nullptr);
  return json{{"seconds", r.stop_seconds},
              {"at_rest", r.stopped_at_rest},
              {"speed_at_motors_off", r.speed_at_motors_off}};
}

// The run's status: the measured crossings and torques first; a fault,
// survived or not, is the run's failure.
int ExitStatusOf(const ChainRunSummary& summary, const diagrams::ChainHardwareResult& r) {
  if (summary.status == RunStatus::kCollision || summary.status == RunStatus::kTorqueExceeded) {
    return kExitUnsafe;
  }
  switch (r.end) {
    case diagrams::HardwareEnd::kCompleted:
      return kExitSafe;
    case diagrams::HardwareEnd::kInterrupted:
      return kExitInterrupted;
    default:
      return kExitFailure;
  }
}

}  // namespace

diagrams::ChainHardwareOptions ChainHardwareOptionsOf(const ChainScenario& scenario,
                                                      const std::string& host, std::uint16_t port) {
  const diagrams::ChainSimulationOptions simulation = ChainSimulationOptionsOf(scenario);
  for (double v : simulation.v0) {
    if (v != 0.0) {
      throw std::invalid_argument(
          "initial_state.v is not accepted on hardware: all zero (the arm starts at rest)");
    }
  }
  diagrams::ChainHardwareOptions options;
  options.chain = simulation.chain;
  // On hardware the arm carries what it carries: the chain's payload is
  // the one the controller's model assumes.
  options.chain.payload = scenario.controller_payload;
  options.guard = simulation.guard;
  options.guarded = simulation.guarded;
  options.kv = simulation.kv;
  options.reference = simulation.reference;
  options.duration = simulation.duration;
  options.initial_position = simulation.q0;
  const HardwareSpec& h = scenario.hardware;
  options.driver = DriverSettingsOf(h);
  options.driver.host = host;
  options.driver.port = port;
  options.stop_time_constant = h.stop.time_constant;
  options.stop_speed = h.stop.speed;
  options.stop_timeout = h.stop.timeout;
  options.guard_keeps_brake = h.controller_brake.guard_keeps;
  options.brake_position_allowance = h.controller_brake.position_allowance;
  options.brake_velocity_allowance = h.controller_brake.velocity_allowance;
  options.keep_samples = false;
  return options;
}

int ChainHardwareToDirectory(const ChainScenario& scenario, const std::string& source,
                             const std::string& host, std::uint16_t port,
                             const SchedulingRequest& scheduling, const std::string& dir,
                             std::ostream& out, std::ostream& err) {
  const std::string mismatch = ChainMismatchWarning(scenario);
  if (!mismatch.empty()) err << "armguard hardware: " << mismatch << "\n";
  diagrams::ChainHardwareOptions options;
  try {
    options = ChainHardwareOptionsOf(scenario, host, port);
    drivers::Validate(diagrams::ChainDriverOptionsOf(options));
  } catch (const std::invalid_argument& e) {
    err << "armguard hardware: " << source << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  const int n = scenario.chain.size();
  RunFolder folder("hardware", dir);
  const std::string log_csv = folder.writing() + "/log.csv";
  const std::string driver_log_path = folder.writing() + "/driver.log";
  const std::string scenario_yaml = folder.writing() + "/scenario.yaml";
  {
    std::ofstream yaml(scenario_yaml);
    yaml << ChainScenarioToYaml(scenario,
                                "resolved scenario of this hardware run; replay with:\n"
                                "  armguard hardware " +
                                    folder.final() +
                                    "/scenario.yaml --address HOST:PORT --out DIR");
    if (!yaml) {
      err << "armguard hardware: cannot write " << scenario_yaml << "\n";
      return kExitFailure;
    }
  }
  // The controller's brake program this run expects (start-up refuses
  // another): written first, so that a refused start-up leaves it to load.
  const std::string brake_path = folder.writing() + "/brake_program.dmc";
  const drivers::ChainBrakeProgram brake_program = diagrams::ChainBrakeProgramOf(options);
  {
    std::ofstream brake(brake_path);
    brake << brake_program.text;
    if (!brake) {
      err << "armguard hardware: cannot write " << brake_path << "\n";
      return kExitFailure;
    }
  }
  auto driver_log = std::make_shared<std::ofstream>(driver_log_path);
  std::ofstream log(log_csv);
  if (!*driver_log || !log) {
    err << "armguard hardware: cannot write " << (log ? driver_log_path : log_csv) << "\n";
    return kExitFailure;
  }
  // Streamed as the run goes (an interrupted run keeps both); the driver's
  // lines echoed to the terminal.
  options.driver.log = [driver_log, &err](const std::string& line) {
    *driver_log << line << "\n";
    driver_log->flush();
    err << "driver: " << line << "\n";
  };
  log.precision(17);
  log << ChainLogHeader(n) << "\n";
  ChainRunAccumulator accumulator(scenario);
  bool log_failed = false;
  long brake_unverified = 0;
  options.on_sample = [&](const diagrams::ChainSample& s) {
    accumulator.Add(s);
    brake_unverified += s.brake_unverified;
    WriteChainLogRow(log, s, n, scenario.guarded);
    log_failed = log_failed || !log;
  };

  // The run's thread is the servo loop's; the planner thread applies its
  // own as it starts. A refusal is a warning, never a failure.
  RunScheduling run_scheduling(scheduling, options.driver.log,
                               SchedulingWarningSink(err, driver_log));
  options.planner_scheduling = scheduling.planner;

  diagrams::ChainHardwareResult run;
  const auto start = std::chrono::steady_clock::now();
  if (!RunStoppedBySignals(&options, &diagrams::RunChainHardware, &run, err, folder.writing())) {
    return kExitFailure;
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run_scheduling.Finish(run.planner_scheduling);
  diagrams::ChainSimulationResult measured;
  measured.collisions = run.limit_crossings;  // the measured positions' crossings
  measured.peak_torque = run.peak_torque;
  measured.peak_torque_ratio = run.peak_torque_ratio;
  measured.samples = run.sample_count;
  measured.simulated = run.simulated_s;
  measured.interrupted = run.end == diagrams::HardwareEnd::kInterrupted;
  const ChainRunSummary summary = accumulator.Finish(std::move(measured), wall_s);
  try {
    if (log_failed) throw std::runtime_error("cannot write " + log_csv);
    json json_summary = ChainSummaryJson(scenario, summary);
    json_summary["loop"] = LoopJson(run.loop);
    json_summary["loop"]["planner"] = scenario.guarded ? PlannerJson(run.planner) : json(nullptr);
    json_summary["driver"] = DriverJson(run, host, port, options.driver.period);
    json_summary["stop"] = StopJson(run);
    json_summary["hardware"] = HardwareJson(scenario.hardware, ControllerBrakeKeys::kChain);
    json_summary["brake_program"] = {{"file", "brake_program.dmc"},
                                     {"id", brake_program.id},
                                     {"lines", brake_program.lines},
                                     {"torque_lines", brake_program.torque_lines},
                                     {"variables", brake_program.variables}};
    // Whether the guard kept the controller's brake able to stop the arm
    // (diagrams::ChainGuardSettingsOf()), and the BRAKE periods that were
    // not verified to (the guard follows its stop regardless).
    const bool keeps = scenario.guarded && options.guard_keeps_brake;
    json_summary["controller_brake"] = {
        {"guard_keeps", keeps},
        {"brake_unverified_samples", keeps ? json(brake_unverified) : json(nullptr)}};
    json_summary["scheduling"] = run_scheduling.Json();
    WriteJsonFile(folder.writing() + "/summary.json", json_summary);
    if (run.sample_count > 1) {
      const std::string title = std::string("hardware, status ") + ToString(summary.status) +
                                ", guard " + (scenario.guarded ? "on" : "off") +
                                ", T = " + FormatNumber(scenario.guard.period) + " s";
      diagrams::PlotChainLog(scenario.chain, log_csv, folder.writing() + "/run", title);
    }
    folder.Commit();
  } catch (const std::exception& e) {
    err << "armguard hardware: " << e.what() << "; what the run wrote is in " << folder.writing()
        << "\n";
    return kExitFailure;
  }
  out << "armguard hardware: " << source << " on " << host << ":" << port << " -> "
      << folder.final() << "\n"
      << "chain " << scenario.chain.name << " (" << n << " joints), status "
      << ToString(summary.status) << ", " << diagrams::ToString(run.end) << "; "
      << run.limit_crossings.size() << " limit crossings measured; peak torque "
      << FormatNumber(std::round(run.peak_torque_ratio * 1e4) / 1e4) << " of tau_max; "
      << run.sample_count << " samples, " << FormatNumber(std::round(run.simulated_s * 1e3) / 1e3)
      << " s\n"
      << "stop: "
      << (run.faulted           ? "none (driver fault)"
          : run.stopped_at_rest ? "at rest"
                                : "NOT at rest")
      << " after " << FormatNumber(std::round(run.stop_seconds * 1e3) / 1e3) << " s\n"
      << "loop: " << run.loop.Summary() << "\n"
      << DescribeWritten({log_csv, folder.writing() + "/summary.json", scenario_yaml,
                          driver_log_path, brake_path, folder.writing() + "/run_angles.png"},
                         folder.final())
      << "\n";
  if (run.faulted) {
    err << "armguard hardware: driver fault: " << run.fault << "\n";
  } else if (run.end != diagrams::HardwareEnd::kCompleted &&
             run.end != diagrams::HardwareEnd::kInterrupted) {
    err << "armguard hardware: " << diagrams::ToString(run.end) << ": " << run.end_cause
        << " (the arm was stopped under control)\n";
  }
  return ExitStatusOf(summary, run);
}

}  // namespace armguard::cli
