// The Galil driver and emulator beyond two joints (issue 13): an arm of
// eight joints on all eight axes, in a scrambled order, against the
// emulated DMC-4080; the six-axis cycle allocates nothing (against the
// emulator in a process of its own); the per-joint options' checks; the
// emulator's holding brakes on an arm that carries its weight.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "armguard/drivers/galil/galil_arm_driver.h"
#include "armguard/drivers/galil/galil_emulator.h"
#include "armguard/multibody/chain_presets.h"
#include "armguard/multibody/serial_chain.h"
#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/configuration_error.h"
#include "armguard/systems/framework/diagram_builder.h"
#include "armguard/systems/primitives/constant_source.h"
#include "armguard/tests/common/allocation_counter.h"
#include "armguard/tests/common/child_emulator.h"
#include "armguard/tests/common/log_lines.h"

namespace armguard::drivers {
namespace {

using namespace std::chrono_literals;

// Eight light links in a horizontal plane (no gravity: nothing moves the
// arm but the torques).
multibody::SerialChain EightLinks() {
  std::vector<multibody::PlanarLink> links(8);
  for (auto& link : links) {
    link.mass = 0.5;
    link.length = 0.2;
  }
  multibody::SerialChain chain = multibody::PlanarChain(links, 0.0);
  multibody::ChainJointLimits limits;
  limits.position_lower = -2.0;
  limits.position_upper = 2.0;
  limits.velocity = 5.0;
  limits.torque = 2.0;
  chain.limits.assign(links.size(), limits);
  return chain;
}

std::vector<double> TorqueLimits(const multibody::SerialChain& chain) {
  std::vector<double> limits;
  for (const auto& l : chain.limits) limits.push_back(l.torque);
  return limits;
}

// Joint j on axis H - j: the reverse of the letters' order, so that a
// command or a reading that mixed the joints up could not pass.
std::vector<GalilAxisScaling> ReversedAxes(const multibody::SerialChain& chain) {
  std::vector<GalilAxisScaling> axes = GalilAxesForTorques(TorqueLimits(chain));
  for (std::size_t j = 0; j < axes.size(); ++j) axes[j].axis = static_cast<char>('H' - j);
  return axes;
}

GalilEmulatorOptions EmulatorFor(const multibody::SerialChain& chain, test::LogLines* log) {
  const int n = chain.size();
  GalilEmulatorOptions options;
  options.chain = chain;
  options.plant = GalilEmulatedPlant::kAnalytic;
  options.controller.axes = n;
  options.controller.model = "DMC4080";
  options.controller.watchdog_timeout_ms = 300.0;
  options.axes = ReversedAxes(chain);
  options.amplifier_bias.assign(n, 0.0);
  options.stop_lower.assign(n, -2.3);
  options.stop_upper.assign(n, 2.3);
  options.initial_position.assign(n, 0.0);
  for (int j = 0; j < n; ++j) options.initial_position[j] = 0.1 * (j - 3.5);
  options.initial_velocity.assign(n, 0.0);
  options.log = log->Sink();
  return options;
}

// The driver of EmulatorFor()'s emulator: its axes and start angles,
// limits inside the emulated hard stops.
GalilArmDriverOptions DriverFor(const multibody::SerialChain& chain,
                                const GalilEmulator& emulator) {
  const int n = chain.size();
  GalilArmDriverOptions options;
  options.port = emulator.port();
  options.axes = ReversedAxes(chain);
  options.initial_position = emulator.options().initial_position;
  options.position_lower.assign(n, -2.2);
  options.position_upper.assign(n, 2.2);
  options.max_speed.assign(n, 10.0);
  return options;
}

TEST(GalilAxes, EightJointsOnAxesHToAReadAndCommandTheirOwnJoint) {
  const multibody::SerialChain chain = EightLinks();
  const int n = chain.size();
  test::LogLines log;
  GalilEmulator emulator(EmulatorFor(chain, &log));
  emulator.Start();

  GalilArmDriverOptions options = DriverFor(chain, emulator);
  options.max_consecutive_deadline_misses = 1000;
  options.log = log.Sink();
  // Torque on joints 1 and 8 only, opposite signs; the others get none.
  Eigen::VectorXd torque = Eigen::VectorXd::Zero(n);
  torque[0] = 0.3;
  torque[n - 1] = -0.05;
  systems::DiagramBuilder builder;
  auto* source = builder.AddSystem(std::make_unique<systems::ConstantSource>(torque));
  auto* driver = builder.AddSystem(std::make_unique<GalilArmDriver>(options));
  builder.Connect(source->get_value_output(), driver->get_torque_input_port());
  auto diagram = builder.Build("eight_axes");
  systems::Simulator simulator(*diagram);
  simulator.set_target_realtime_rate(1.0);
  ASSERT_EQ(driver->get_state_output_port().size(), 2 * n);

  driver->StartUp();
  EXPECT_TRUE(log.Contains("servo on: SH HGFEDCBA"));
  const Eigen::VectorXd start = driver->last_measurement();
  for (int j = 0; j < n; ++j) {
    // DP put each joint's start angle on its own axis (to an encoder count).
    EXPECT_NEAR(start[j], options.initial_position[j], 1e-4) << "joint " << j + 1;
  }
  simulator.AdvanceTo(0.4);
  const Eigen::VectorXd& x = driver->last_measurement();
  const std::vector<double> truth = emulator.arm_state();
  EXPECT_TRUE(driver->Shutdown());
  // The measurement is the emulated arm's, joint by joint (a cycle and an
  // encoder count apart).
  for (int j = 0; j < n; ++j) {
    EXPECT_NEAR(x[j], truth[j], 0.02) << "joint " << j + 1;
  }
  // Joint 1 turned forwards and joint 8 backwards, as commanded.
  EXPECT_GT(x[0] - start[0], 0.01);
  EXPECT_LT(x[n - 1] - start[n - 1], -0.01);
  EXPECT_EQ(driver->statistics().failed_cycles, 0);
  EXPECT_GT(driver->statistics().cycles, 300);
  EXPECT_FALSE(emulator.failed());
}

// A moving start is refused on N axes as on two, and the refusal names the
// joint that moves (here the seventh, on axis B): the arm coasts, the
// motors stay off. (armguard-galil-sim starts a chain scenario's arm at
// rest, so this case has no command-line form.)
TEST(GalilAxes, StartUpRefusesAnEightAxisArmWhoseSeventhJointMoves) {
  const multibody::SerialChain chain = EightLinks();
  test::LogLines log;
  GalilEmulatorOptions emulated = EmulatorFor(chain, &log);
  emulated.initial_velocity[6] = 0.4;
  GalilEmulator emulator(emulated);
  emulator.Start();
  GalilArmDriverOptions options = DriverFor(chain, emulator);
  options.log = log.Sink();
  GalilArmDriver driver(options);
  std::string what;
  try {
    driver.StartUp();
  } catch (const std::exception& e) {
    what = e.what();
  }
  EXPECT_NE(what.find("the arm is moving with the motors off: joint 7 at q' = "), std::string::npos)
      << what;
  EXPECT_FALSE(driver.started());
  EXPECT_EQ(emulator.servo_on_commands(), 0) << "SH was sent";
  EXPECT_FALSE(emulator.failed());
}

TEST(GalilAxes, TheSixAxisCycleAllocatesNothing) {
  // The PUMA 560's scenario emulated by armguard-galil-sim, a process of
  // its own: every allocation counted here is this process's.
  const std::string scenario =
      std::string(ARMGUARD_SOURCE_DIR) + "/cli/scenarios/puma560_hardware.yaml";
  test::ChildEmulator emulator({"--scenario", scenario, "--port", "0", "--watchdog-ms", "300"});
  ASSERT_GT(emulator.port(), 0);
  const multibody::SerialChain puma = multibody::Puma560Chain();
  const int n = puma.size();
  test::LogLines log;
  GalilArmDriverOptions options;
  options.port = emulator.port();
  options.axes = GalilAxesForTorques(TorqueLimits(puma));
  // DP makes the encoders read 0 wherever the emulated arm starts (the
  // pose check is off with DP: start_pose_check auto).
  options.initial_position.assign(n, 0.0);
  const double inf = std::numeric_limits<double>::infinity();
  options.position_lower.assign(n, -inf);  // the arm sags under gravity: no limit faults
  options.position_upper.assign(n, inf);
  options.max_speed.assign(n, inf);
  options.max_consecutive_deadline_misses = 1000;
  options.log = log.Sink();
  systems::DiagramBuilder builder;
  auto* source = builder.AddSystem(
      std::make_unique<systems::ConstantSource>(Eigen::VectorXd::Constant(n, 1.0)));
  auto* driver = builder.AddSystem(std::make_unique<GalilArmDriver>(options));
  builder.Connect(source->get_value_output(), driver->get_torque_input_port());
  auto diagram = builder.Build("six_axes");
  systems::Simulator simulator(*diagram);
  simulator.set_target_realtime_rate(1.0);
  simulator.AdvanceTo(0.05);  // start-up and the first cycles
  const long cycles_before = driver->statistics().cycles;
  g_allocations = 0;
  g_counting = true;
  simulator.AdvanceTo(0.25);
  g_counting = false;
  const long cycles = driver->statistics().cycles - cycles_before;
  EXPECT_GT(cycles, 150);
  EXPECT_EQ(g_allocations.load(), 0) << "over " << cycles << " cycles";
  EXPECT_TRUE(driver->Shutdown());
}

TEST(GalilAxes, PerJointOptionsAreCheckedJointByJoint) {
  const auto rejected = [](const GalilArmDriverOptions& o) -> std::string {
    try {
      Validate(o);
    } catch (const systems::ConfigurationError& e) {
      return e.what();
    }
    return "accepted";
  };
  GalilArmDriverOptions nine;
  nine.axes.assign(9, GalilAxisScaling{});
  EXPECT_NE(rejected(nine).find("axes = 9 entries"), std::string::npos) << rejected(nine);

  GalilArmDriverOptions three;
  three.axes = GalilAxesForTorques(std::vector<double>{10.0, 5.0, 1.0});
  EXPECT_NE(rejected(three).find("initial_position = 2 entries"), std::string::npos)
      << rejected(three);
  three.initial_position.assign(3, 0.0);
  three.position_lower.assign(3, -1.0);
  three.position_upper.assign(3, 1.0);
  three.max_speed.assign(3, 2.0);
  EXPECT_EQ(rejected(three), "accepted");
  three.axes[2].axis = 'A';
  EXPECT_NE(rejected(three).find("axes[2].axis"), std::string::npos) << rejected(three);
  three.axes[2].axis = 'C';
  three.expected_brake = GalilBrakeConstants{};
  EXPECT_NE(rejected(three).find("expected_brake"), std::string::npos) << rejected(three);
}

double FastestJoint(const std::vector<double>& state) {
  const std::size_t n = state.size() / 2;
  double fastest = 0.0;
  for (std::size_t j = 0; j < n; ++j) fastest = std::max(fastest, std::abs(state[n + j]));
  return fastest;
}

TEST(GalilAxes, HoldingBrakesHoldAnArmThatCarriesItsWeight) {
  // The PUMA 560 with its motors off, its shoulder holding up the arm.
  multibody::SerialChain puma = multibody::Puma560Chain();
  const int n = puma.size();
  test::LogLines log;
  GalilEmulatorOptions options;
  options.chain = puma;
  options.controller.axes = n;
  options.axes = GalilAxesForTorques(TorqueLimits(puma));
  options.amplifier_bias.assign(n, 0.0);
  options.stop_lower.clear();
  options.stop_upper.clear();
  for (const auto& l : puma.limits) {
    options.stop_lower.push_back(l.position_lower);
    options.stop_upper.push_back(l.position_upper);
  }
  options.initial_position.assign(n, 0.0);
  options.initial_velocity.assign(n, 0.0);
  options.plant = GalilEmulatedPlant::kAnalytic;
  options.integrator = systems::IntegratorKind::kCvodeBdf;
  options.log = log.Sink();

  GalilEmulatorOptions braked = options;
  for (const auto& l : puma.limits) braked.holding_brake.push_back(2.0 * l.torque);
  braked.brake_slip_speed = 0.01;
  {
    GalilEmulator emulator(braked);
    emulator.Start();
    std::this_thread::sleep_for(400ms);
    const std::vector<double> x = emulator.arm_state();
    // Held: creeping at most slip speed x load / capacity (<= 0.005 rad/s).
    EXPECT_LT(FastestJoint(x), 0.006);
    for (int j = 0; j < n; ++j) EXPECT_NEAR(x[j], 0.0, 0.01) << "joint " << j + 1;
  }
  {
    GalilEmulator emulator(options);
    emulator.Start();
    std::this_thread::sleep_for(400ms);
    // Without brakes the arm falls.
    EXPECT_GT(FastestJoint(emulator.arm_state()), 0.5);
  }
  {
    // The brakes hold with their own capacity, not the motors': motors too
    // weak to hold the arm up (a tenth of the torque constants) do not cut
    // what the brakes can do.
    GalilEmulatorOptions weak_motors = braked;
    for (GalilAxisScaling& axis : weak_motors.axes) axis.torque_constant *= 0.1;
    // No brake program can be made for such axes (MakeChainBrakeConstants
    // refuses them): the controller runs the motors-off watchdog.
    weak_motors.controller.brake_program = false;
    GalilEmulator emulator(weak_motors);
    emulator.Start();
    std::this_thread::sleep_for(400ms);
    EXPECT_LT(FastestJoint(emulator.arm_state()), 0.006);
  }
  GalilEmulatorOptions wrong = braked;
  wrong.holding_brake.resize(2);
  EXPECT_THROW(GalilEmulator bad(wrong), std::invalid_argument);
}

}  // namespace
}  // namespace armguard::drivers
