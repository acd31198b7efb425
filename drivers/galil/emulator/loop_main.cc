// armguard-galil-loop: runs GalilArmDriver for a while and prints its loop
// statistics (cycle latency median / p99 / max, deadline misses, achieved
// rate). Against an in-process emulator (--emulate, the default) or a
// controller at --address HOST:PORT (real hardware: the arm moves! It holds
// the start-up pose with a gentle PD law and a small joint-1 oscillation).
//
//   armguard-galil-loop --seconds 10              # 10 s at 1 kHz, emulator
//   armguard-galil-loop --address 192.168.0.2:23 --q0 0,0 --amplitude 0
//
// Exit status: 0 after a clean run, 3 after a DriverFault, 2 on bad options.

#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include <boost/program_options.hpp>

#include "armguard/drivers/galil/galil_arm_driver.h"
#include "armguard/drivers/galil/galil_emulator.h"
#include "armguard/drivers/galil/per_joint.h"
#include "armguard/drivers/galil/realtime_priority.h"
#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/diagram_builder.h"
#include "armguard/systems/framework/leaf_system.h"

namespace {

namespace po = boost::program_options;
using namespace armguard;

// tau = kp (q_ref - q) - kd q', q_ref = q0 + (amplitude sin(2 pi f t), 0).
class HoldController final : public systems::LeafSystem {
 public:
  HoldController(std::array<double, 2> q0, double amplitude, double frequency)
      : q0_(q0), amplitude_(amplitude), frequency_(frequency) {
    set_name("hold_controller");
    DeclareVectorInputPort("state", 4);
    DeclareVectorOutputPort("torque", 2, &HoldController::CalcTorque);
  }

 private:
  void CalcTorque(const systems::Context& context, Eigen::VectorXd* torque) const {
    const Eigen::VectorXd& x = EvalInput(context, 0);
    const double t = context.get_time();
    const double reference[2] = {q0_[0] + amplitude_ * std::sin(2.0 * M_PI * frequency_ * t),
                                 q0_[1]};
    const double kp[2] = {5.0, 2.0}, kd[2] = {0.3, 0.1};  // Nm/rad, Nm s/rad
    for (int j = 0; j < 2; ++j) (*torque)[j] = kp[j] * (reference[j] - x[j]) - kd[j] * x[2 + j];
  }

  std::array<double, 2> q0_;
  double amplitude_, frequency_;
};

std::array<double, 2> ParsePair(const std::string& text, const char* option) {
  const auto comma = text.find(',');
  if (comma == std::string::npos) {
    throw std::invalid_argument(std::string("--") + option + " '" + text +
                                "' is not accepted: expected 'a,b'");
  }
  return {std::stod(text.substr(0, comma)), std::stod(text.substr(comma + 1))};
}

}  // namespace

int main(int argc, char** argv) {
  std::string address;
  std::string plant = "simbody";
  std::string q0_text = "-0.5,0.4";
  double seconds = 10.0;
  double amplitude = 0.3;
  double frequency = 0.5;
  drivers::GalilArmDriverOptions driver;
  double cycle_timeout_ms = 10.0;
  int priority = 0;
  double watchdog_ms = 100.0;
  po::options_description description(
      "armguard-galil-loop: the Galil driver's loop statistics over a run\nOptions");
  description.add_options()("help,h", "this text")(
      "address", po::value(&address),
      "HOST:PORT of a controller (default: an in-process emulator)")(
      "plant", po::value(&plant)->default_value(plant), "emulator's plant: simbody or analytic")(
      "seconds", po::value(&seconds)->default_value(seconds), "run length, s")(
      "period", po::value(&driver.period)->default_value(driver.period), "driver period, s")(
      "q0", po::value(&q0_text)->default_value(q0_text), "the arm's pose at start-up 'q1,q2', rad")(
      "amplitude", po::value(&amplitude)->default_value(amplitude), "joint-1 oscillation, rad")(
      "frequency", po::value(&frequency)->default_value(frequency), "its frequency, Hz")(
      "heartbeat-every", po::value(&driver.heartbeat_every)->default_value(driver.heartbeat_every),
      "cycles between heartbeats")("cycle-timeout-ms",
                                   po::value(&cycle_timeout_ms)->default_value(cycle_timeout_ms),
                                   "timeout of each command of a cycle, ms")(
      "max-misses",
      po::value(&driver.max_consecutive_deadline_misses)
          ->default_value(driver.max_consecutive_deadline_misses),
      "consecutive deadline misses before a fault")(
      "watchdog-ms", po::value(&watchdog_ms)->default_value(watchdog_ms),
      "the emulator's heartbeat watchdog timeout, ms")(
      "rt-priority", po::value(&priority)->default_value(0),
      "SCHED_FIFO priority of the driver's (and the emulator's) threads, 0: normal");
  std::unique_ptr<drivers::GalilEmulator> emulator;
  try {
    po::variables_map vm;
    po::store(po::parse_command_line(argc, argv, description), vm);
    po::notify(vm);
    if (vm.count("help")) {
      std::cout << description << "\n";
      return 0;
    }
    const auto q0 = ParsePair(q0_text, "q0");
    driver.initial_position = drivers::PerJoint(q0);
    driver.cycle_timeout = std::chrono::nanoseconds(static_cast<long long>(cycle_timeout_ms * 1e6));
    const double limit = 2.0 * M_PI / 3.0;
    driver.position_lower = {-limit, -limit};
    driver.position_upper = {limit, limit};
    driver.max_speed = {3.0, 3.0};
    if (address.empty()) {
      drivers::GalilEmulatorOptions options;
      options.plant = plant == "analytic" ? drivers::GalilEmulatedPlant::kAnalytic
                                          : drivers::GalilEmulatedPlant::kSimbody;
      if (plant != "analytic" && plant != "simbody") {
        throw std::invalid_argument("--plant '" + plant + "' is not accepted: simbody or analytic");
      }
      options.initial_position = drivers::PerJoint(q0);
      options.realtime_priority = priority;
      options.controller.watchdog_timeout_ms = watchdog_ms;
      options.log = [](const std::string& line) { std::cout << "emulator: " << line << "\n"; };
      emulator = std::make_unique<drivers::GalilEmulator>(options);
      emulator->Start();
      driver.host = "127.0.0.1";
      driver.port = emulator->port();
    } else {
      const auto colon = address.rfind(':');
      if (colon == std::string::npos) {
        throw std::invalid_argument("--address '" + address + "' is not accepted: HOST:PORT");
      }
      driver.host = address.substr(0, colon);
      driver.port = static_cast<std::uint16_t>(std::stoi(address.substr(colon + 1)));
    }
    driver.log = [](const std::string& line) { std::cout << "driver: " << line << "\n"; };
    std::string priority_error;
    if (!drivers::SetRealtimePriority(priority, &priority_error)) {
      std::cout << "warning: driver thread: " << priority_error << "\n";
    }

    systems::DiagramBuilder builder;
    auto* arm = builder.AddSystem(std::make_unique<drivers::GalilArmDriver>(driver));
    auto* control = builder.AddSystem(std::make_unique<HoldController>(q0, amplitude, frequency));
    builder.Connect(arm->get_state_output_port(), control->get_input_port(0));
    builder.Connect(control->get_output_port(0), arm->get_torque_input_port());
    auto diagram = builder.Build("galil_loop");
    systems::Simulator simulator(*diagram);
    simulator.set_target_realtime_rate(1.0);
    try {
      simulator.AdvanceTo(seconds);
    } catch (const drivers::DriverFault& fault) {
      std::cout << "FAULT: " << fault.what() << "\n"
                << "loop statistics: " << arm->statistics().Summary() << std::endl;
      return 3;
    }
    arm->Shutdown();
    const auto stats = arm->statistics();
    std::cout << "loop statistics: " << stats.Summary() << "\n";
    if (emulator) {
      std::cout << "emulator: realtime rate " << emulator->achieved_realtime_rate() << ", "
                << emulator->watchdog_trips() << " watchdog trips" << std::endl;
    }
    return 0;
  } catch (const drivers::DriverFault& fault) {
    std::cout << "FAULT: " << fault.what() << std::endl;
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "armguard-galil-loop: " << e.what() << std::endl;
    return 2;
  }
}
