// armguard-galil-sim: an emulated Galil DMC-4020 with the arm behind it, for
// running the hardware path without hardware. See galil_emulator.h.
//
//   armguard-galil-sim [--scenario FILE] [--port 0] [--plant simbody|analytic] [--q0 a,b] ...
//                      [--axes AB] [--counts-per-radian a,b] [--torque-constant a,b] ...
//
// --scenario takes the arm (its true payload, gravity), hard stops at the
// joint limits, the start pose and the axes (the hardware section, as
// `armguard hardware` reads it) from a scenario file; flags given
// explicitly override it. Prints "listening on ADDRESS:PORT" once it serves
// (port 0 picks a free one), logs connections, faults, brakes, motors-off
// events (with the arm's speed) and hard-stop contacts on stdout, and runs
// until SIGINT/SIGTERM or --duration seconds; its last line ("stopped: ...")
// is the run's statistics, which tests parse.

#include <signal.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "armguard/cli/chain_hardware_command.h"
#include "armguard/cli/chain_scenario.h"
#include "armguard/cli/scenario.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/cli/scenario_reader.h"
#include "armguard/diagrams/chain_hardware.h"
#include "armguard/drivers/galil/galil_emulator.h"
#include "armguard/drivers/galil/per_joint.h"

namespace {

namespace po = boost::program_options;
using armguard::drivers::GalilEmulatedPlant;
using armguard::drivers::GalilEmulator;
using armguard::drivers::GalilEmulatorOptions;

// "a,b" -> two numbers; throws naming the option.
std::array<double, 2> ParsePair(const std::string& text, const char* option) {
  std::array<double, 2> values{};
  std::istringstream in(text);
  char comma = 0;
  if (!(in >> values[0] >> comma >> values[1]) || comma != ',' || !in.eof()) {
    throw std::invalid_argument(std::string("--") + option + " '" + text +
                                "' is not accepted: expected two numbers 'a,b'");
  }
  return values;
}

}  // namespace

int main(int argc, char** argv) {
  GalilEmulatorOptions options;
  std::string plant = "simbody";
  std::string q0 = "0,0";
  std::string v0 = "0,0";
  std::string bias = "0,0";
  std::string stops = "2.3";
  // The true scaling of each axis (default DefaultGalilAxes()), as pairs.
  const auto& axes = options.axes;
  const auto pair_text = [](double a, double b) {
    // Shortest text that reads back as the same numbers.
    char text[64];
    char* end = std::to_chars(text, text + 30, a).ptr;
    *end++ = ',';
    end = std::to_chars(end, text + sizeof(text), b).ptr;
    return std::string(text, end);
  };
  std::string axis_letters = {axes[0].axis, axes[1].axis};
  std::string counts = pair_text(axes[0].counts_per_radian, axes[1].counts_per_radian);
  std::string gains = pair_text(axes[0].amplifier_gain, axes[1].amplifier_gain);
  std::string torque_constants = pair_text(axes[0].torque_constant, axes[1].torque_constant);
  std::string directions = pair_text(axes[0].direction, axes[1].direction);
  std::string offsets = pair_text(axes[0].position_offset, axes[1].position_offset);
  double duration = 0.0;
  long latency_us = 0;
  std::string scenario_path;
  int port = 0;
  po::options_description description(
      "armguard-galil-sim: an emulated Galil DMC-40x0 (Ethernet command port) with a "
      "simulated arm behind it: the two-link arm, or the chain of a chain scenario (one axis "
      "per joint)\nOptions");
  description.add_options()("help,h", "this text")(
      "scenario", po::value(&scenario_path),
      "scenario file: arm, payload, gravity, hard stops at its joint limits, start pose and "
      "the axes of its hardware section; the flags below override it (a chain scenario: its "
      "chain, holding brakes under gravity; the two-joint flags are not accepted)")(
      "address", po::value(&options.address)->default_value(options.address),
      "address to listen on")("port", po::value(&port)->default_value(0),
                              "TCP port (0: pick a free one and print it)")(
      "handles", po::value(&options.handle_limit)->default_value(options.handle_limit),
      "Ethernet handles (clients) before new ones are reset; the DMC-40x0 has 8")(
      "plant", po::value(&plant)->default_value(plant), "simbody or analytic")(
      "q0", po::value(&q0)->default_value(q0), "initial joint angles 'q1,q2' (rad)")(
      "v0", po::value(&v0)->default_value(v0), "initial joint speeds 'v1,v2' (rad/s)")(
      "payload", po::value(&options.arm.payload)->default_value(0.0), "payload at the tip, kg")(
      "gravity", po::value(&options.arm.gravity)->default_value(0.0),
      "in-plane gravity, m/s^2 (the paper's arm is horizontal: 0)")(
      "stops", po::value(&stops)->default_value(stops),
      "hard stops: 's' for +-s on both joints, or 'lo1,hi1,lo2,hi2' (rad)")(
      "amplifier-bias", po::value(&bias)->default_value(bias), "volts each amplifier adds 'a,b'")(
      "axes", po::value(&axis_letters)->default_value(axis_letters),
      "the controller axis letters of joints 1 and 2, e.g. 'AB' or 'CD'")(
      "counts-per-radian", po::value(&counts)->default_value(counts),
      "true encoder counts per joint radian 'a,b'")(
      "amplifier-gain", po::value(&gains)->default_value(gains), "true amplifier gains 'a,b', A/V")(
      "torque-constant", po::value(&torque_constants)->default_value(torque_constants),
      "true torque constants at the joints 'a,b', Nm/A")(
      "direction", po::value(&directions)->default_value(directions),
      "joint sign against counts and volts 'a,b', each 1 or -1")(
      "position-offset", po::value(&offsets)->default_value(offsets),
      "joint angle at encoder count 0 'a,b', rad")(
      "watchdog-ms",
      po::value(&options.controller.watchdog_timeout_ms)
          ->default_value(options.controller.watchdog_timeout_ms),
      "heartbeat watchdog timeout (WDT), ms")(
      "watchdog-near-limit-ms",
      po::value(&options.controller.near_limit_timeout_ms)
          ->default_value(options.controller.near_limit_timeout_ms),
      "heartbeat timeout while a joint is near its limit (WDTS), ms (0: 0.3 x --watchdog-ms, "
      "within [30 ms, --watchdog-ms])")("no-watchdog",
                                        "no heartbeat watchdog program on the controller")(
      "latency-us", po::value(&latency_us)->default_value(0),
      "fault: added latency before every reply, us")(
      "latency-after", po::value(&options.latency_after_commands)->default_value(0),
      "fault: ... from this many commands of a connection on")(
      "drop-after", po::value(&options.drop_after_commands)->default_value(-1),
      "fault: close a connection after this many commands")(
      "garbage-after", po::value(&options.garbage_after_commands)->default_value(-1),
      "fault: garbage replies after this many commands")(
      "garbage-count", po::value(&options.garbage_replies)->default_value(-1),
      "fault: how many garbage replies (-1: every one from then on)")(
      "refuse", "fault: refuse every connection (nothing listens on the port)")(
      "rt-priority", po::value(&options.realtime_priority)->default_value(0),
      "SCHED_FIFO priority of the emulator's threads (0: normal scheduling)")(
      "duration", po::value(&duration)->default_value(0.0),
      "stop after this many seconds (0: run until SIGINT/SIGTERM)");
  try {
    po::variables_map vm;
    po::store(po::parse_command_line(argc, argv, description), vm);
    po::notify(vm);
    if (vm.count("help")) {
      std::cout << description << "\n";
      return 0;
    }
    // An option given on the command line (not its default) wins over the scenario.
    const auto given = [&vm](const char* name) {
      return vm.count(name) > 0 && !vm[name].defaulted();
    };
    const bool from_scenario = !scenario_path.empty();
    const bool chain_scenario =
        from_scenario &&
        armguard::cli::IsChainScenarioText(armguard::cli::ReadScenarioFileText(scenario_path));
    if (chain_scenario) {
      // A chain: its joints on the axes of its hardware section, everything
      // the pair flags below say of two joints from the scenario.
      for (const char* flag : {"q0", "v0", "payload", "gravity", "stops", "amplifier-bias", "axes",
                               "counts-per-radian", "amplifier-gain", "torque-constant",
                               "direction", "position-offset"}) {
        if (given(flag)) {
          throw std::invalid_argument(std::string("--") + flag +
                                      " is not accepted with a chain scenario: the scenario "
                                      "gives every joint's (edit its hardware section)");
        }
      }
      const armguard::cli::ChainScenario chain = armguard::cli::ParseChainScenarioText(
          armguard::cli::ReadScenarioFileText(scenario_path), scenario_path);
      const GalilEmulatorOptions emulated = armguard::diagrams::ChainEmulatorOptionsOf(
          armguard::cli::ChainHardwareOptionsOf(chain, "127.0.0.1", 23));
      options.chain = emulated.chain;
      options.chain->payload = chain.chain.payload;  // what the arm really carries
      // Its controller's brake program, the one the scenario's run expects
      // (diagrams::ChainBrakeProgramOf): its model carries the controller's payload.
      options.brake_payload = emulated.brake_payload;
      options.controller.axes = emulated.controller.axes;
      options.controller.model = emulated.controller.model;
      options.axes = emulated.axes;
      options.amplifier_bias = emulated.amplifier_bias;
      options.stop_lower = emulated.stop_lower;
      options.stop_upper = emulated.stop_upper;
      options.initial_position = emulated.initial_position;
      options.initial_velocity = emulated.initial_velocity;
      options.holding_brake = emulated.holding_brake;
      options.brake_slip_speed = emulated.brake_slip_speed;
      options.integrator = emulated.integrator;
      // The heartbeat timeout of the hardware scenarios (the brake program's WDT).
      if (!given("watchdog-ms")) options.controller.watchdog_timeout_ms = 30.0;
      options.plant = chain.plant == armguard::diagrams::ChainPlantKind::kAnalytic
                          ? GalilEmulatedPlant::kAnalytic
                          : GalilEmulatedPlant::kSimbody;
    } else if (from_scenario) {
      const armguard::cli::Scenario scenario = armguard::cli::ParseScenarioFile(scenario_path);
      const auto flags_arm = options.arm;
      options.arm = scenario.arm;  // the plant's true payload and gravity
      if (given("payload")) options.arm.payload = flags_arm.payload;
      if (given("gravity")) options.arm.gravity = flags_arm.gravity;
      // The brake program's model assumes what the controller's model does.
      options.brake_payload = scenario.controller.payload;
      options.stop_lower = armguard::drivers::PerJoint(scenario.limits.position_lower);
      options.stop_upper = armguard::drivers::PerJoint(scenario.limits.position_upper);
      const armguard::cli::JointState start = armguard::cli::InitialState(scenario);
      options.initial_position = armguard::drivers::PerJoint(start.q);
      // A hardware run starts at rest at the start pose; a given state as written.
      options.initial_velocity = armguard::drivers::PerJoint(
          scenario.initial_state.on_reference ? std::array<double, 2>{0.0, 0.0} : start.v);
      options.axes = scenario.hardware.axes;
      // The brake program as the scenario's guard assumes it
      // (hardware.controller_brake): its targets' margin, its heartbeat
      // timeout and its loop.
      const armguard::cli::HardwareControllerBrakeSpec& brake = scenario.hardware.controller_brake;
      options.brake_margin = brake.margin;
      if (!given("watchdog-ms")) options.controller.watchdog_timeout_ms = brake.watchdog_ms;
      options.controller.program_loop_ms = brake.loop_ms;
      options.plant = scenario.simulation.plant == armguard::diagrams::PlantKind::kAnalytic
                          ? GalilEmulatedPlant::kAnalytic
                          : GalilEmulatedPlant::kSimbody;
    }
    if (!from_scenario || given("plant")) {
      if (plant == "simbody") {
        options.plant = GalilEmulatedPlant::kSimbody;
      } else if (plant == "analytic") {
        options.plant = GalilEmulatedPlant::kAnalytic;
      } else {
        throw std::invalid_argument("--plant '" + plant + "' is not accepted: simbody or analytic");
      }
    }
    if (port < 0 || port > 65535) {
      throw std::invalid_argument("--port " + std::to_string(port) +
                                  " is not accepted: 0 to 65535");
    }
    options.port = static_cast<std::uint16_t>(port);
    if (!from_scenario || given("q0"))
      options.initial_position = armguard::drivers::PerJoint(ParsePair(q0, "q0"));
    if (!from_scenario || given("v0"))
      options.initial_velocity = armguard::drivers::PerJoint(ParsePair(v0, "v0"));
    // The two joints' pair flags (a chain scenario gives every joint's).
    if (!chain_scenario) {
      options.amplifier_bias = armguard::drivers::PerJoint(ParsePair(bias, "amplifier-bias"));
      if (axis_letters.size() != 2) {
        throw std::invalid_argument("--axes '" + axis_letters +
                                    "' is not accepted: expected two axis letters, e.g. 'AB'");
      }
      const auto counts_pair = ParsePair(counts, "counts-per-radian");
      const auto gain_pair = ParsePair(gains, "amplifier-gain");
      const auto constant_pair = ParsePair(torque_constants, "torque-constant");
      const auto direction_pair = ParsePair(directions, "direction");
      const auto offset_pair = ParsePair(offsets, "position-offset");
      for (int j = 0; j < 2; ++j) {
        if (direction_pair[j] != 1.0 && direction_pair[j] != -1.0) {
          throw std::invalid_argument("--direction '" + directions +
                                      "' is not accepted: each 1 or -1");
        }
        if (!from_scenario || given("axes")) options.axes[j].axis = axis_letters[j];
        if (!from_scenario || given("counts-per-radian")) {
          options.axes[j].counts_per_radian = counts_pair[j];
        }
        if (!from_scenario || given("amplifier-gain"))
          options.axes[j].amplifier_gain = gain_pair[j];
        if (!from_scenario || given("torque-constant")) {
          options.axes[j].torque_constant = constant_pair[j];
        }
        if (!from_scenario || given("direction")) {
          options.axes[j].direction = static_cast<int>(direction_pair[j]);
        }
        if (!from_scenario || given("position-offset")) {
          options.axes[j].position_offset = offset_pair[j];
        }
      }
      // The rest (letters A-H and distinct, positive scales) the emulator
      // validates (Validate(GalilEmulatorOptions)) when it is built.
      if (from_scenario && !given("stops")) {
        // the scenario's joint limits (above)
      } else if (stops.find(',') == std::string::npos) {
        const double s = std::stod(stops);
        options.stop_lower = {-s, -s};
        options.stop_upper = {s, s};
      } else {
        std::istringstream in(stops);
        char c1 = 0, c2 = 0, c3 = 0;
        if (!(in >> options.stop_lower[0] >> c1 >> options.stop_upper[0] >> c2 >>
              options.stop_lower[1] >> c3 >> options.stop_upper[1]) ||
            c1 != ',' || c2 != ',' || c3 != ',') {
          throw std::invalid_argument("--stops '" + stops +
                                      "' is not accepted: 's' or 'lo1,hi1,lo2,hi2'");
        }
      }
    }
    if (vm.count("no-watchdog")) options.controller.watchdog = false;
    if (latency_us < 0) {
      throw std::invalid_argument("--latency-us " + std::to_string(latency_us) +
                                  " is not accepted: must be >= 0");
    }
    options.reply_latency = std::chrono::microseconds(latency_us);
    options.refuse_connections = vm.count("refuse") > 0;

    // Signals are taken synchronously by this thread, so block them before
    // the emulator's threads start (they inherit the mask).
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    GalilEmulator emulator(options);
    emulator.Start();
    std::cout << "listening on " << options.address << ":" << emulator.port() << std::endl;

    int signal_number = 0;
    if (duration > 0.0) {
      timespec timeout{static_cast<time_t>(duration),
                       static_cast<long>((duration - std::floor(duration)) * 1e9)};
      siginfo_t info;
      signal_number = sigtimedwait(&signals, &info, &timeout);
    } else {
      sigwait(&signals, &signal_number);
    }
    emulator.Stop();
    std::cout << "stopped" << (signal_number > 0 ? " on a signal" : "") << ": "
              << emulator.commands_executed() << " commands, " << emulator.accepted_clients()
              << " clients (" << emulator.reset_clients() << " reset), "
              << emulator.watchdog_trips() << " watchdog trips, " << emulator.collisions().size()
              << " hard-stop contacts, " << emulator.StopReport() << ", realtime rate "
              << emulator.achieved_realtime_rate() << ", realtime lag max "
              << emulator.max_realtime_lag() * 1e3 << " ms"
              << (emulator.failed() ? ", the simulation FAILED" : "") << std::endl;
    return emulator.failed() ? 1 : 0;
  } catch (const std::exception& e) {
    std::cerr << "armguard-galil-sim: " << e.what() << std::endl;
    return 2;
  }
}
