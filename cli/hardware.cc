#include "armguard/cli/hardware.h"

#include <pthread.h>
#include <boost/program_options.hpp>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "armguard/cli/chain_hardware_command.h"
#include "armguard/cli/chain_simulate.h"
#include "armguard/cli/commands.h"
#include "armguard/cli/hardware_json.h"
#include "armguard/cli/hardware_scheduling.h"
#include "armguard/cli/printable_text.h"
#include "armguard/cli/run_folder.h"
#include "armguard/cli/run_options.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/cli/scenario_tables.h"
#include "armguard/cli/signal_stopped_run.h"
#include "armguard/cli/simulate.h"
#include "armguard/cli/summary.h"
#include "armguard/diagrams/galil_brake_condition.h"
#include "armguard/drivers/galil/per_joint.h"

namespace armguard::cli {
namespace {

namespace po = boost::program_options;
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

const char* const kUsage =
    "usage: armguard hardware SCENARIO.yaml [--address HOST:PORT] --out DIR\n"
    "                         [--period S] [--max-late-cycles N] [--max-lateness-ms MS]\n"
    "                         [--cycle-timeout-ms MS]\n"
    "                         [--loop-priority P] [--loop-cpus C] [--planner-priority P]\n"
    "                         [--planner-cpus C] [--lock-memory]\n\n"
    "Runs the scenario's controller diagram (reference -> guard -> controller, as\n"
    "'simulate' runs it) on an arm behind a Galil DMC controller at HOST:PORT (Galil's\n"
    "command port is 23; armguard-galil-sim prints its own), in real time, for the\n"
    "scenario's duration, then stops the arm (the guard's controlled stop) before the\n"
    "motors go off. The arm starts at rest at the scenario's start pose (the\n"
    "reference at t = 0, or initial_state.q with v = 0): the encoders are defined\n"
    "there and the guard plans from the state measured after start-up.\n\n"
    "The scenario's 'hardware' section describes the controller: address, servo\n"
    "period, timeouts, late cycles, velocity source, the axes' scaling, one per joint\n"
    "(axis letter, counts per radian, amplifier gain, torque constant, direction,\n"
    "offsets, voltage limit) and the stop (see cli/README.md; 'armguard check'\n"
    "prints it with every default). Precedence: a flag given here overrides the\n"
    "file's value (--address over hardware.address, --period over hardware.period,\n"
    "--max-late-cycles over hardware.max_late_cycles, --max-lateness-ms over\n"
    "hardware.max_lateness_ms, --cycle-timeout-ms over hardware.cycle_timeout_ms),\n"
    "and the file's value overrides the default. The address must come from one of\n"
    "the two. Without a hardware section the default axes (the emulator's) are\n"
    "used, with a warning if they cannot make the scenario's torque limits.\n\n"
    "A chain scenario (a 'chain' section, docs/chain_scenarios.md) runs the N-joint\n"
    "guard and controller, joint j on hardware.axes[j] (default A, B, ... sized to\n"
    "the torque limits). Its controller runs the brake program generated for the\n"
    "chain, its axes and its limits, which the run writes to DIR/brake_program.dmc\n"
    "before it connects: start-up refuses a controller that runs another (BRKID)\n"
    "or none, and a lost link ends with that brake (docs/drivers.md).\n\n"
    "Writes into DIR as 'simulate' does (log.csv streamed, summary.json, scenario.yaml\n"
    "with the settings used, plots), plus driver.log (start-up, stop, shutdown,\n"
    "faults; streamed), the loop statistics in summary.json \"loop\" (the guard's\n"
    "planner thread in \"loop.planner\"), the stop in \"stop\" and why the run ended\n"
    "in \"driver.end\".\n\n"
    "Stops (IEC 60204-1 categories): SIGINT or SIGTERM (Ctrl-C), a fault the driver\n"
    "survives (too many late cycles; late, malformed or rejected replies with the\n"
    "link open) and a guard fault end the run early with the same controlled stop\n"
    "as its end (category 1): the arm comes to rest, then the motors go off. A\n"
    "second SIGINT or SIGTERM turns the motors off at once (category 0). A lost or\n"
    "unusable link commands zero torque and motors off where it can; the\n"
    "controller's watchdog program handles the rest. Start-up refuses another\n"
    "client on the controller, an arm not at rest and encoders that disagree with\n"
    "the start pose (see hardware.start), with the motors left off. The log is kept\n"
    "in every case. Exit 0 safe, 1 collision (measured position beyond a limit) or\n"
    "torque excess, 2 bad input or usage, 3 driver or guard fault (also when the arm\n"
    "was stopped under control; start-up refusals included), 4 interrupted (the arm\n"
    "stopped under control).\n\n"
    "Scheduling (for a deployment, see docs/drivers.md on PREEMPT_RT): --loop-priority\n"
    "and --planner-priority put the servo loop's thread (the one running the run) and\n"
    "the guard's planner thread under SCHED_FIFO (1-99; 0 leaves them as they are),\n"
    "--loop-cpus and --planner-cpus pin them to CPUs, --lock-memory locks the process\n"
    "in RAM (mlockall). What was asked and what the system granted are in\n"
    "summary.json \"scheduling\"; a refusal (no privilege, no such CPU) is a warning\n"
    "on stderr and in driver.log, and the run goes on as the system allows.";

[[noreturn]] void Usage(const std::string& message) {
  throw std::invalid_argument("armguard hardware: " + message +
                              " (see 'armguard hardware --help')");
}

double PositiveNumber(const std::string& name, const std::string& text, double highest) {
  double value = 0.0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || result.ec != std::errc() || result.ptr != text.data() + text.size() ||
      !std::isfinite(value) || !(value > 0.0) || value > highest) {
    std::ostringstream message;
    message << "--" << name << " = '" << text << "' is not accepted; accepted: a number in (0, "
            << highest << "]";
    Usage(message.str());
  }
  return value;
}

long PositiveInteger(const std::string& name, const std::string& text, long highest) {
  long value = 0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || result.ec != std::errc() || result.ptr != text.data() + text.size() ||
      value < 1 || value > highest) {
    Usage("--" + name + " = '" + text + "' is not accepted; accepted: an integer in [1, " +
          std::to_string(highest) + "]");
  }
  return value;
}

json DriverJson(const diagrams::HardwareResult& r, const diagrams::HardwareOptions& options) {
  json driver{{"address", options.driver.host + ":" + std::to_string(options.driver.port)},
              {"period", options.driver.period},
              {"start_state", json::array({r.start_state[0], r.start_state[1], r.start_state[2],
                                           r.start_state[3]})}};
  AddRunEnd(r, &driver);
  if (r.faulted) driver["fault_kind"] = drivers::ToString(r.fault_kind);
  return driver;
}

// The controlled stop before the motors went off; null after a fault that
// ended the run at once (no controlled stop: the driver turned the motors
// off where it could).
json StopJson(const diagrams::HardwareResult& r) {
  if (r.faulted) return json(nullptr);
  return json{
      {"seconds", r.stop_seconds},
      {"wall_s", r.stop_wall_seconds},
      {"late_cycles", r.stop_deadline_misses},
      {"at_rest", r.stopped_at_rest},
      {"speed_at_motors_off", json::array({r.speed_at_motors_off[0], r.speed_at_motors_off[1]})}};
}

}  // namespace

void ParseAddress(const std::string& address, std::string* host, std::uint16_t* port) {
  const auto colon = address.rfind(':');
  const std::string accepted = "; accepted: HOST:PORT with PORT in [1, 65535], e.g. 127.0.0.1:23";
  if (colon == std::string::npos || colon == 0 || colon + 1 == address.size()) {
    throw std::invalid_argument("--address = '" + address + "' is not accepted" + accepted);
  }
  const std::string port_text = address.substr(colon + 1);
  unsigned value = 0;
  const auto result = std::from_chars(port_text.data(), port_text.data() + port_text.size(), value);
  if (result.ec != std::errc() || result.ptr != port_text.data() + port_text.size() || value < 1 ||
      value > 65535) {
    throw std::invalid_argument("--address = '" + address + "': port '" + port_text +
                                "' is not accepted" + accepted);
  }
  *host = address.substr(0, colon);
  *port = static_cast<std::uint16_t>(value);
}

drivers::GalilArmDriverOptions DriverSettingsOf(const HardwareSpec& h) {
  drivers::GalilArmDriverOptions d;
  d.axes = h.axes;
  // One entry per joint, at the driver's defaults (the run sets them).
  const std::size_t joints = h.axes.size();
  d.initial_position.assign(joints, 0.0);
  d.position_lower.assign(joints, -std::numeric_limits<double>::infinity());
  d.position_upper.assign(joints, std::numeric_limits<double>::infinity());
  d.max_speed.assign(joints, std::numeric_limits<double>::infinity());
  d.period = h.period;
  // Rounded up, so that a positive timeout stays positive.
  const auto ns = [](double ms) {
    return std::chrono::nanoseconds(static_cast<long long>(std::ceil(ms * 1e6)));
  };
  d.cycle_timeout = ns(h.cycle_timeout_ms);
  d.setup_timeout = ns(h.setup_timeout_ms);
  d.connect_timeout = ns(h.connect_timeout_ms);
  d.max_consecutive_deadline_misses = h.max_late_cycles;
  d.max_lateness = ns(h.max_lateness_ms);
  d.velocity_source = h.velocity_source;
  d.define_positions = h.define_positions;
  d.require_watchdog = h.require_watchdog;
  d.heartbeat_every = h.heartbeat_every;
  d.start_speed_limit = h.start.speed;
  d.start_speed_interval = h.start.speed_interval;
  d.start_pose_check = h.start.pose_check;
  d.start_pose_tolerance = h.start.pose_tolerance;
  d.require_sole_client = h.start.sole_client;
  return d;
}

diagrams::HardwareOptions HardwareOptionsOf(const Scenario& scenario, const RunOutputs& outputs,
                                            const std::string& host, std::uint16_t port) {
  diagrams::HardwareOptions options;
  options.run = SimulationOptionsOf(scenario, outputs);
  options.run.keep_log = true;  // the summary's limit crossings come from it
  if (!scenario.initial_state.on_reference &&
      (scenario.initial_state.v[0] != 0.0 || scenario.initial_state.v[1] != 0.0)) {
    std::ostringstream message;
    message << "initial_state.v = [" << scenario.initial_state.v[0] << ", "
            << scenario.initial_state.v[1]
            << "] is not accepted on hardware; accepted: [0, 0] (the arm starts at rest)";
    throw std::invalid_argument(message.str());
  }
  const HardwareSpec& h = scenario.hardware;
  options.driver = DriverSettingsOf(h);
  options.driver.host = host;
  options.driver.port = port;
  options.stop_time_constant = h.stop.time_constant;
  options.stop_speed = h.stop.speed;
  options.stop_timeout = h.stop.timeout;
  const HardwareControllerBrakeSpec& b = h.controller_brake;
  if (b.guard_keeps && scenario.guard.enabled) {
    // The program's model is the controller's (the emulator's --scenario
    // builds it the same way: drivers/galil/emulator/main.cc).
    multibody::ArmParameters program_arm = scenario.arm;
    program_arm.payload = scenario.controller.payload;
    const diagrams::GalilBrakeCondition brake = diagrams::MakeGalilBrakeCondition(
        program_arm, {h.axes.at(0), h.axes.at(1)}, scenario.limits.position_lower,
        scenario.limits.position_upper, b.margin, b.watchdog_ms, b.loop_ms, b.position_allowance,
        b.velocity_allowance);
    safety::ControllerBrakeCondition condition = brake.condition;
    condition.command_payload = scenario.controller.payload;
    const safety::GuardSettings& guard = options.run.guard;
    condition.feedback_torque =
        b.feedback_torque
            ? *b.feedback_torque
            : diagrams::FeedbackTorqueBound(scenario.arm, guard.payload_lower, guard.payload_upper,
                                            scenario.controller.kp, scenario.controller.kv,
                                            b.position_allowance, b.velocity_allowance);
    options.run.guard.controller_brake = condition;
    options.driver.expected_brake = brake.constants;
    options.driver.expected_watchdog_ms = b.watchdog_ms;
  }
  return options;
}

std::vector<std::string> TorqueShortfalls(const Scenario& scenario) {
  std::vector<std::string> problems;
  for (int j = 0; j < 2; ++j) {
    const drivers::GalilAxisScaling& a = scenario.hardware.axes[j];
    const double most = (a.voltage_limit - std::abs(a.voltage_offset)) * a.torque_per_volt();
    if (!(most >= scenario.limits.torque[j])) {
      problems.push_back("hardware.axes[" + std::to_string(j) + "] makes at most " +
                         FormatNumber(most) + " Nm, less than limits.torque[" + std::to_string(j) +
                         "] = " + FormatNumber(scenario.limits.torque[j]) + " Nm");
    }
  }
  return problems;
}

RunResult RunResultOf(const diagrams::HardwareResult& h) {
  RunResult r;
  CollectRunResult(h.metrics, h.limit_crossings, h.simulator, &r);
  r.simulated_s = h.simulated_s;
  // A driver fault is the run's error (before a non-finite signal's), as is
  // a fault the run survived to stop the arm under control.
  if (h.faulted) {
    r.error = std::string("driver fault (") + drivers::ToString(h.fault_kind) + "): " + h.fault;
  } else if (h.end == diagrams::HardwareEnd::kSurvivedFault ||
             h.end == diagrams::HardwareEnd::kGuardFault) {
    r.error = std::string(diagrams::ToString(h.end)) + " at t = " + FormatNumber(h.end_time) +
              " s: " + h.end_cause + "; the arm was stopped under control";
  }
  r.interrupted = h.end == diagrams::HardwareEnd::kInterrupted;
  r.status = Classify(r);
  return r;
}

int HardwareCommand(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  po::options_description options("options");
  options.add_options()("help,h", "print this help")(
      "address,a", po::value<std::string>(),
      "the controller, HOST:PORT (overrides hardware.address)")(
      "out,o", po::value<std::string>(), "output directory (created if missing)")(
      "period", po::value<std::string>(),
      "driver cycle, s (overrides hardware.period; default 0.001: 1 kHz)")(
      "max-late-cycles", po::value<std::string>(),
      "late cycles in a row that are a fault (overrides hardware.max_late_cycles; default 10)")(
      "max-lateness-ms", po::value<std::string>(),
      "a cycle this far behind its schedule is a fault, however many late cycles in a row "
      "are allowed, ms (overrides hardware.max_lateness_ms; default 100)")(
      "cycle-timeout-ms", po::value<std::string>(),
      "timeout of each command of a cycle, ms (overrides hardware.cycle_timeout_ms; "
      "default 10)")("loop-priority", po::value<std::string>(),
                     "SCHED_FIFO priority of the servo loop's thread, 1-99 (default 0: as it is)")(
      "loop-cpus", po::value<std::string>(), "CPUs of the servo loop's thread, e.g. 3 or 2,3")(
      "planner-priority", po::value<std::string>(),
      "SCHED_FIFO priority of the guard's planner thread, 1-99 (default 0: as it is)")(
      "planner-cpus", po::value<std::string>(), "CPUs of the guard's planner thread")(
      "lock-memory",
      "lock the process's memory in RAM (mlockall), so the loop never waits "
      "for a page")("scenario", po::value<std::string>(), "scenario file (YAML)");
  po::positional_options_description positional;
  positional.add("scenario", 1);
  po::variables_map values;
  std::string host;
  std::uint16_t port = 0;
  std::string dir, path;
  diagrams::HardwareOptions hardware;
  Scenario scenario;
  SchedulingRequest scheduling;
  try {
    StoreArguments(args, options, positional, &values);
    if (values.count("help")) {
      out << kUsage << "\n\n" << options << "\n";
      return kExitSafe;
    }
    po::notify(values);
    if (!values.count("scenario")) Usage("the scenario file is missing");
    if (!values.count("out")) Usage("--out DIR is missing");
    dir = values["out"].as<std::string>();
    if (dir.empty()) Usage("--out is empty");
    std::error_code error;
    const auto status = fs::status(dir, error);
    if (fs::exists(status) && !fs::is_directory(status)) {
      Usage("--out '" + dir +
            "' exists and is not a directory; accepted: a directory (created if missing)");
    }
    if (values.count("address")) {
      try {
        ParseAddress(values["address"].as<std::string>(), &host, &port);
      } catch (const std::invalid_argument& e) {
        Usage(e.what());
      }
    }
    path = values["scenario"].as<std::string>();
    try {
      const auto text = [&](const char* flag) { return values[flag].as<std::string>(); };
      if (values.count("loop-priority")) {
        scheduling.loop.fifo_priority = ParsePriority("loop-priority", text("loop-priority"));
      }
      if (values.count("loop-cpus"))
        scheduling.loop.cpus = ParseCpuList("loop-cpus", text("loop-cpus"));
      if (values.count("planner-priority")) {
        scheduling.planner.fifo_priority =
            ParsePriority("planner-priority", text("planner-priority"));
      }
      if (values.count("planner-cpus")) {
        scheduling.planner.cpus = ParseCpuList("planner-cpus", text("planner-cpus"));
      }
      scheduling.lock_memory = values.count("lock-memory") > 0;
    } catch (const std::invalid_argument& e) {
      Usage(e.what());
    }
  } catch (const po::error& e) {
    err << "armguard hardware: " << PrintableText(e.what())
        << " (see 'armguard hardware --help')\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    err << PrintableText(e.what()) << "\n";
    return kExitBadInput;
  }
  // The address and the flags, folded into the scenario's hardware
  // section (and recorded in scenario.yaml); false: a message was written.
  const auto apply_flags = [&](HardwareSpec& spec) -> bool {
    if (values.count("address")) {
      spec.address = values["address"].as<std::string>();
    } else if (!spec.address.empty()) {
      ParseAddress(spec.address, &host, &port);  // the parser checked it
    } else {
      err << "armguard hardware: no address: give --address HOST:PORT or hardware.address in "
          << path << " (see 'armguard hardware --help')\n";
      return false;
    }
    try {
      // The flags override the file (and are recorded in scenario.yaml).
      if (values.count("period")) {
        spec.period = PositiveNumber("period", values["period"].as<std::string>(), 1.0);
      }
      if (values.count("max-late-cycles")) {
        spec.max_late_cycles = static_cast<int>(PositiveInteger(
            "max-late-cycles", values["max-late-cycles"].as<std::string>(), 1000000));
      }
      if (values.count("max-lateness-ms")) {
        spec.max_lateness_ms =
            PositiveNumber("max-lateness-ms", values["max-lateness-ms"].as<std::string>(), 60000);
      }
      if (values.count("cycle-timeout-ms")) {
        spec.cycle_timeout_ms =
            PositiveNumber("cycle-timeout-ms", values["cycle-timeout-ms"].as<std::string>(), 10000);
      }
    } catch (const std::invalid_argument& e) {
      err << PrintableText(e.what()) << "\n";
      return false;
    }
    return true;
  };
  // The flags folded in, the scenario must still be valid (e.g. a --period
  // longer than guard.period); ScenarioError: exit 2.
  const auto report_invalid = [&](const ScenarioError& e) {
    err << "armguard hardware: " << path << " with the command's flags: " << e.key() << " = "
        << e.value() << ": " << e.problem() << "; accepted: " << e.accepted() << "\n";
    return kExitBadInput;
  };
  // A scenario that does not validate throws ScenarioError (exit 2).
  if (IsChainScenarioText(ReadScenarioFileText(path))) {
    ChainScenario chain = LoadChainScenarioFile(path);
    if (!apply_flags(chain.hardware)) return kExitBadInput;
    try {
      ValidateChainScenario(chain);
    } catch (const ScenarioError& e) {
      return report_invalid(e);
    }
    return ChainHardwareToDirectory(chain, path, host, port, scheduling, dir, out, err);
  }
  scenario = LoadScenarioForRun(path);
  if (!apply_flags(scenario.hardware)) return kExitBadInput;
  const HardwareSpec& spec = scenario.hardware;
  try {
    ValidateScenario(scenario);
  } catch (const ScenarioError& e) {
    return report_invalid(e);
  }
  try {
    // The log's path is the run folder's, known once it exists (below).
    hardware = HardwareOptionsOf(scenario, RunOutputs{}, host, port);
    drivers::Validate(hardware.driver);
    diagrams::Validate(hardware);
    diagrams::DriverOptionsOf(hardware);
  } catch (const std::invalid_argument& e) {
    err << "armguard hardware: " << PrintableText(path) << ": " << PrintableText(e.what()) << "\n";
    return kExitBadInput;
  }
  if (!spec.given) {
    for (const std::string& problem : TorqueShortfalls(scenario)) {
      err << "armguard hardware: warning: " << path << " has no hardware section, and the "
          << "default " << problem << ": the guard may plan torques the amplifier cannot make\n";
    }
  }

  // Validated: from here on files are written, into the folder's incomplete
  // copy until the run is done (run_folder.h).
  RunFolder folder("hardware", dir);
  const SimulateFiles files = SimulateFilesIn(folder.writing());
  hardware.run.csv_path = files.log_csv;
  const std::string driver_log_path = folder.writing() + "/driver.log";
  auto driver_log = std::make_shared<std::ofstream>(driver_log_path);
  if (!*driver_log) {
    err << "armguard hardware: cannot write " << driver_log_path << "\n";
    return kExitFailure;
  }
  // Streamed (the driver logs from the run's thread), so an interrupted run
  // keeps it; echoed to the terminal.
  hardware.driver.log = [driver_log, &err](const std::string& line) {
    *driver_log << line << "\n";
    driver_log->flush();
    err << "driver: " << line << "\n";
  };
  {
    std::ofstream yaml(files.scenario_yaml);
    yaml << ScenarioToYaml(scenario,
                           "resolved scenario of this hardware run; replay with:\n"
                           "  armguard hardware " +
                               SimulateFilesIn(folder.final()).scenario_yaml +
                               " --address HOST:PORT --out DIR");
    if (!yaml) {
      err << "armguard hardware: cannot write " << files.scenario_yaml << "\n";
      return kExitFailure;
    }
  }

  // Scheduling: the run's thread (this one) is the servo loop's. Asked and
  // granted are reported; a refusal is a warning, never a failure. The
  // planner thread is the hardware diagram's: it applies
  // scheduling.planner as it starts, and the run returns what was granted.
  RunScheduling run_scheduling(scheduling, hardware.driver.log,
                               SchedulingWarningSink(err, driver_log));
  hardware.planner_scheduling = scheduling.planner;

  diagrams::HardwareResult run;
  if (!RunStoppedBySignals(&hardware, &diagrams::RunHardware, &run, err, folder.writing())) {
    return kExitFailure;
  }
  run_scheduling.Finish(run.planner_scheduling);
  const RunResult result = RunResultOf(run);
  std::vector<std::string> plots;
  try {
    json summary = SummaryJson(scenario, result);
    summary["loop"] = LoopJson(run.loop);
    summary["loop"]["planner"] = scenario.guard.enabled ? PlannerJson(run.planner) : json(nullptr);
    summary["driver"] = DriverJson(run, hardware);
    summary["stop"] = StopJson(run);
    summary["scenario"]["hardware"] =
        HardwareJson(scenario.hardware, ControllerBrakeKeys::kTwoLink);
    summary["scheduling"] = run_scheduling.Json();
    WriteJsonFile(files.summary_json, summary);
    if (fs::exists(files.log_csv) && run.log.num_samples() > 1) {
      std::ostringstream title;
      title << "hardware, status " << ToString(result.status) << ", guard "
            << (scenario.guard.enabled ? "on" : "off")
            << ", T = " << FormatNumber(scenario.guard.period) << " s";
      plots = PlotScenarioRun(scenario, files.log_csv, folder.writing() + "/run", title.str());
    }
    driver_log->flush();
    folder.Commit();
  } catch (const std::exception& e) {
    out << "armguard hardware: " << path << " -> " << dir << "\n" << DescribeResult(result);
    err << "armguard hardware: " << e.what() << "; what the run wrote is in " << folder.writing()
        << "\n";
    return kExitFailure;
  }
  out << "armguard hardware: " << path << " on " << host << ":" << port << " -> " << folder.final()
      << "\n"
      << DescribeResult(result) << "loop: " << run.loop.Summary() << "\n";
  std::vector<std::string> written = {files.log_csv, files.summary_json, files.scenario_yaml,
                                      driver_log_path};
  written.insert(written.end(), plots.begin(), plots.end());
  out << DescribeWritten(written, folder.final()) << "\n";
  if (run.faulted) {
    err << "armguard hardware: driver fault (" << drivers::ToString(run.fault_kind)
        << "): " << run.fault << "\n";
    return kExitFailure;
  }
  return ExitStatusOf(result, "hardware", err);
}

}  // namespace armguard::cli
