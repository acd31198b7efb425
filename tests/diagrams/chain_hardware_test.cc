// The N-joint hardware run (issue 13) against the Galil emulator, in real
// time: the planar3 arm on three axes (A-C) and the PUMA 560 on six (A-F),
// the emulator integrating the Simbody chain with hard stops at the joint
// limits, the reference's first two joints leaving both limits
// (testing/chain_sinusoid.h). The oracles are the emulator's own record of
// hard-stop contacts and of the speed at which the motors went off: none
// with the guard and the motors off on an arm at rest; contacts without it.
#include "armguard/diagrams/chain_hardware.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "armguard/drivers/galil/galil_emulator.h"
#include "armguard/multibody/chain_presets.h"
#include "armguard/systems/safety/chain_guard_step.h"
#include "armguard/testing/chain_sinusoid.h"
#include "armguard/tests/common/log_lines.h"

namespace armguard::diagrams {
namespace {

using multibody::SerialChain;

SerialChain Arm(const SerialChain& preset) {
  SerialChain chain = preset;
  chain.payload = chain.name == "planar3" ? 0.3 : 1.0;
  return chain;
}

std::shared_ptr<const systems::Trajectory> Reference(const SerialChain& chain) {
  std::mt19937_64 rng(20261224);
  return testing::ChainSinusoidTrajectory(testing::MakeChainSinusoid(chain, rng));
}

std::vector<double> TorqueLimits(const SerialChain& chain) {
  std::vector<double> limits;
  for (const auto& l : chain.limits) limits.push_back(l.torque);
  return limits;
}

// The guard, controller and driver for `chain`, tolerant of a shared
// machine's late cycles (as the two-joint hardware tests are): the margin
// and torque reserve leave room for what the 1 kHz loop adds to the
// tracking error (a cycle of delay, held torque, encoder counts), and the
// work bound fits the 10 ms period (docs/method.md section 8, "The work
// bound and the period").
ChainHardwareOptions RunOptions(const SerialChain& chain, bool guarded, double duration,
                                test::LogLines* log) {
  ChainHardwareOptions options;
  options.chain = chain;
  options.guard.period = 0.01;
  options.guard.margin = 0.05;
  options.guard.torque_reserve = 0.2;
  options.guard.payload_lower = std::max(0.0, chain.payload - 0.5);
  options.guard.payload_upper = chain.payload + 0.5;
  options.guard.max_enclosures = 300;
  options.guarded = guarded;
  options.kv.assign(chain.size(), 20.0);
  options.reference = Reference(chain);
  options.duration = duration;
  options.driver.axes = drivers::GalilAxesForTorques(TorqueLimits(chain));
  options.driver.max_consecutive_deadline_misses = 1000;
  options.driver.log = log->Sink();
  if (!guarded) {
    // Without the guard the arm is meant to reach its hard stops, and its
    // start (the reference's speed from rest) overshoots: the driver's
    // limit faults would end the run before it does.
    options.driver_limits_from_chain = false;
    const double inf = std::numeric_limits<double>::infinity();
    options.driver.position_lower.assign(chain.size(), -inf);
    options.driver.position_upper.assign(chain.size(), inf);
    options.driver.max_speed.assign(chain.size(), inf);
  }
  return options;
}

// The emulated controller and arm (ChainEmulatorOptionsOf: hard stops at
// the guard's limits, holding brakes for the PUMA), the watchdog's timeout
// for a shared machine.
drivers::GalilEmulatorOptions EmulatorFor(const ChainHardwareOptions& run, test::LogLines* log) {
  drivers::GalilEmulatorOptions options = ChainEmulatorOptionsOf(run);
  options.controller.watchdog_timeout_ms = 300.0;
  options.log = log->Sink();
  return options;
}

struct Outcome {
  ChainHardwareResult result;
  std::vector<multibody::CollisionEvent> contacts;
  std::vector<drivers::GalilMotorsOffRecord> motors_off;
  long watchdog_trips = 0;
};

Outcome RunAgainstEmulator(ChainHardwareOptions options, drivers::GalilEmulatorOptions emulated) {
  drivers::GalilEmulator emulator(std::move(emulated));
  emulator.Start();
  options.driver.port = emulator.port();
  Outcome outcome;
  outcome.result = RunChainHardware(options);
  // The servo tick after the driver's MO records the motors going off.
  for (int wait = 0; wait < 100 && emulator.motors_off_records().empty(); ++wait) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  outcome.contacts = emulator.collisions();
  outcome.motors_off = emulator.motors_off_records();
  outcome.watchdog_trips = emulator.watchdog_trips();
  EXPECT_FALSE(emulator.failed());
  return outcome;
}

long Count(const ChainHardwareResult& result, safety::GuardMode mode) {
  return std::count_if(result.samples.begin(), result.samples.end(),
                       [&](const ChainSample& s) { return s.mode == static_cast<int>(mode); });
}

// The motors went off once the stop's criterion held: every joint's
// measured mean speed over the last 0.1 s below stop_speed (0.01 rad/s).
// The emulator's instantaneous speed at that servo tick is not held to it:
// an arm settling under its controller swings through a few encoder counts
// (the PUMA's elbow at up to 0.03 rad/s here), which the window averages out
// and the holding brakes then stop.
void ExpectMotorsOffAtRest(const Outcome& outcome, const std::string& name) {
  ASSERT_FALSE(outcome.motors_off.empty()) << name;
  ASSERT_EQ(outcome.result.speed_at_motors_off.size(), outcome.motors_off.back().speed.size());
  for (double speed : outcome.result.speed_at_motors_off) EXPECT_LT(speed, 0.01) << name;
}

TEST(ChainHardware, TheGuardKeepsEveryJointOffItsHardStopsOnThreeAndSixAxes) {
  for (const SerialChain& preset : {multibody::Planar3Chain(), multibody::Puma560Chain()}) {
    const SerialChain chain = Arm(preset);
    test::LogLines log;
    ChainHardwareOptions guarded = RunOptions(chain, true, 6.0, &log);
    // planar3 with this payload range (0 to 0.8 kg about a 0.3 kg model)
    // leaves the controller-brake condition's delay enclosure too wide to
    // verify (docs/method.md section 8, "The controller's brake, kept by
    // the guard"): with it the arm would not move. The PUMA keeps it.
    guarded.guard_keeps_brake = chain.name != "planar3";
    const Outcome with = RunAgainstEmulator(guarded, EmulatorFor(guarded, &log));
    const ChainHardwareOptions unguarded = RunOptions(chain, false, 6.0, &log);
    const Outcome without = RunAgainstEmulator(unguarded, EmulatorFor(unguarded, &log));
    const ChainHardwareResult& r = with.result;
    std::printf(
        "%s on %d axes: guarded %zu contacts, %zu limit crossings, TRACK/LIMIT/BRAKE %ld/%ld/%ld, "
        "%ld late plans, peak torque %.3f tau_max, at rest after a %.2f s stop; loop %s; "
        "unguarded %zu contacts\n",
        chain.name.c_str(), chain.size(), with.contacts.size(), r.limit_crossings.size(),
        Count(r, safety::GuardMode::kTrack), Count(r, safety::GuardMode::kLimit),
        Count(r, safety::GuardMode::kBrake), r.planner.late_samples, r.peak_torque_ratio,
        r.stop_seconds, r.loop.Summary().c_str(), without.contacts.size());
    EXPECT_FALSE(r.faulted) << chain.name << ": " << r.fault;
    EXPECT_EQ(r.end, HardwareEnd::kCompleted) << chain.name << ": " << r.end_cause;
    EXPECT_EQ(with.contacts.size(), 0u) << chain.name;
    EXPECT_EQ(r.limit_crossings.size(), 0u) << chain.name;
    EXPECT_GT(Count(r, safety::GuardMode::kLimit) + Count(r, safety::GuardMode::kBrake), 0)
        << chain.name << ": the reference never pressed on a limit";
    EXPECT_GT(Count(r, safety::GuardMode::kTrack) + Count(r, safety::GuardMode::kLimit),
              static_cast<long>(r.samples.size()) / 4)
        << chain.name << ": the guarded arm hardly moved";
    EXPECT_TRUE(r.stopped_at_rest) << chain.name;
    EXPECT_TRUE(r.shutdown_confirmed) << chain.name;
    ExpectMotorsOffAtRest(with, chain.name);
    EXPECT_EQ(with.watchdog_trips, 0) << chain.name;
    EXPECT_GT(without.contacts.size(), 0u) << chain.name;
  }
}

TEST(ChainHardware, AnInterruptStopsTheSixAxisArmUnderControl) {
  const SerialChain chain = Arm(multibody::Puma560Chain());
  test::LogLines log;
  ChainHardwareOptions options = RunOptions(chain, true, 6.0, &log);
  long polls = 0;
  options.stop_requested = [&polls] { return ++polls >= 150; };  // 1.5 s in, the arm moving
  const Outcome outcome = RunAgainstEmulator(options, EmulatorFor(options, &log));
  const ChainHardwareResult& r = outcome.result;
  EXPECT_EQ(r.end, HardwareEnd::kInterrupted) << r.end_cause;
  EXPECT_NEAR(r.end_time, 1.5, 1e-9);
  // It was moving when the stop began.
  const ChainSample& at_request =
      *std::find_if(r.samples.begin(), r.samples.end(),
                    [&](const ChainSample& s) { return s.time >= r.end_time - 1e-9; });
  double fastest = 0.0;
  for (int j = 0; j < chain.size(); ++j) fastest = std::max(fastest, std::abs(at_request.v[j]));
  EXPECT_GT(fastest, 0.1);
  EXPECT_TRUE(r.stopped_at_rest);
  EXPECT_LT(r.stop_seconds, 2.0);
  EXPECT_EQ(outcome.contacts.size(), 0u);
  EXPECT_EQ(r.limit_crossings.size(), 0u);
  ExpectMotorsOffAtRest(outcome, chain.name);
}

TEST(ChainHardware, ALostLinkOnTheSixAxisArmEndsWithTheControllersBrakeAtRest) {
  // The host's stop needs the link; a lost link leaves the arm to the
  // controller's brake program (drivers/galil/chain_brake_program.h): the
  // watchdog's timeout after the last heartbeat it brakes every joint to
  // rest short of its limits, holds it, and turns the motors off (IEC
  // 60204-1 category 1). The watchdog as the hardware scenarios set it.
  const SerialChain chain = Arm(multibody::Puma560Chain());
  test::LogLines log;
  const ChainHardwareOptions options = RunOptions(chain, true, 4.0, &log);
  drivers::GalilEmulatorOptions emulated = EmulatorFor(options, &log);
  emulated.controller.watchdog_timeout_ms = 30.0;
  emulated.drop_after_commands = 1500;  // about 0.5 s into the run
  drivers::GalilEmulator emulator(std::move(emulated));
  emulator.Start();
  ChainHardwareOptions connected = options;
  connected.driver.port = emulator.port();
  const ChainHardwareResult r = RunChainHardware(connected);
  EXPECT_TRUE(r.faulted);
  EXPECT_EQ(r.end, HardwareEnd::kDriverFault);
  EXPECT_NE(r.fault.find("connection"), std::string::npos) << r.fault;
  EXPECT_NE(r.fault.find("the controller's brake program brakes the arm to rest"),
            std::string::npos)
      << r.fault;
  EXPECT_FALSE(r.motors_off_confirmed);
  auto finished = [&emulator] {
    const auto brakes = emulator.brakes();
    return !brakes.empty() && brakes.back().motors_off_time >= 0.0;
  };
  for (int wait = 0; wait < 500 && !finished(); ++wait) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(emulator.watchdog_trips(), 1);
  const auto brakes = emulator.brakes();
  ASSERT_EQ(brakes.size(), 1u);
  EXPECT_FALSE(brakes[0].requested);
  EXPECT_GE(brakes[0].rest_time, 0.0) << "not at rest when the motors went off";
  EXPECT_FALSE(brakes[0].timed_out);
  double fastest = 0.0;
  for (int j = 0; j < chain.size(); ++j)
    fastest = std::max(fastest, std::abs(brakes[0].start_speed[j]));
  std::printf("link lost: brake from %.3f rad/s at most, motors off %.3f s later, %zu contacts\n",
              fastest, brakes[0].motors_off_time - brakes[0].start_time,
              emulator.collisions().size());
  EXPECT_GT(fastest, 0.1) << "the arm was not moving when the link was lost";
  EXPECT_EQ(emulator.collisions().size(), 0u);
  for (int j = 0; j < chain.size(); ++j) EXPECT_TRUE(emulator.motor_off(j)) << "joint " << j + 1;
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // its log drains every 10 ms
  EXPECT_TRUE(log.Contains("brake: arm at rest"));
}

TEST(ChainHardware, StartUpRefusesAControllerWithoutThisArmsBrakeProgram) {
  const SerialChain chain = Arm(multibody::Planar3Chain());
  test::LogLines log;
  const ChainHardwareOptions options = RunOptions(chain, true, 1.0, &log);
  {
    SCOPED_TRACE("no brake program (the motors-off watchdog)");
    drivers::GalilEmulatorOptions emulated = EmulatorFor(options, &log);
    emulated.controller.brake_program = false;
    const Outcome outcome = RunAgainstEmulator(options, emulated);
    EXPECT_TRUE(outcome.result.faulted);
    EXPECT_NE(outcome.result.fault.find("the controller runs no brake program"), std::string::npos)
        << outcome.result.fault;
    EXPECT_NE(outcome.result.fault.find("brake_program.dmc"), std::string::npos);
    EXPECT_EQ(outcome.result.sample_count, 0);
  }
  {
    SCOPED_TRACE("the program for other limits (its targets 0.03 rad inside them)");
    drivers::GalilEmulatorOptions emulated = EmulatorFor(options, &log);
    emulated.brake_margin = 0.03;
    const long expected = ChainBrakeProgramOf(options).id;
    const Outcome outcome = RunAgainstEmulator(options, emulated);
    EXPECT_TRUE(outcome.result.faulted);
    EXPECT_NE(outcome.result.fault.find("the one for this arm, its axes and its limits is "
                                        "BRKID = " +
                                        std::to_string(expected)),
              std::string::npos)
        << outcome.result.fault;
    EXPECT_EQ(outcome.result.sample_count, 0);
  }
  {
    SCOPED_TRACE("this arm's program");
    test::LogLines accepted;
    const Outcome outcome = RunAgainstEmulator(RunOptions(chain, true, 0.2, &accepted),
                                               EmulatorFor(options, &accepted));
    EXPECT_FALSE(outcome.result.faulted) << outcome.result.fault;
    EXPECT_TRUE(accepted.Contains("the controller's brake program is this arm's (BRKID = " +
                                  std::to_string(ChainBrakeProgramOf(options).id) + ")"));
  }
}

}  // namespace
}  // namespace armguard::diagrams
