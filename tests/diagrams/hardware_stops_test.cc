// How a hardware run ends when something goes wrong, against the Galil
// emulator on loopback (hard stops exactly at the joint limits, so a contact
// is a collision): the loop keeps its cycle while the guard's planner is
// late; a stop request and a burst of garbage replies each end the run with
// the guard's controlled stop, a deadline fault with the controller's brake
// (the host's stop without it), the arm at rest before the motors go off.
// The emulator's own record is the oracle.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "armguard/diagrams/hardware_diagram.h"
#include "armguard/diagrams/paper_scenario.h"
#include "armguard/drivers/galil/galil_emulator.h"
#include "armguard/tests/common/hardware_scenario.h"
#include "armguard/tests/common/log_lines.h"

namespace armguard::diagrams {
namespace {

using namespace std::chrono_literals;
using test::LogLines;

using test::HardwareOptionsFor;
using test::HardwareScenario;

// The emulator of test::EmulatorOptionsFor with the closed-form plant (the
// stops are about the loop, not the plant's fidelity).
drivers::GalilEmulatorOptions AnalyticEmulatorFor(const SimulationOptions& run, LogLines* log) {
  drivers::GalilEmulatorOptions options = test::EmulatorOptionsFor(run, log);
  options.plant = drivers::GalilEmulatedPlant::kAnalytic;
  return options;
}

// The hardware options of test::HardwareOptionsFor, with replies allowed to
// be 100 ms late: a late reply on a loaded machine (or under
// AddressSanitizer) is not what these tests inject.
HardwareOptions PatientHardwareOptionsFor(const SimulationOptions& run, std::uint16_t port,
                                          LogLines* log) {
  HardwareOptions hardware = HardwareOptionsFor(run, port, log);
  hardware.driver.cycle_timeout = 100ms;
  return hardware;
}

bool Contains(const std::vector<std::string>& lines, const std::string& text) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](const std::string& line) { return line.find(text) != std::string::npos; });
}

// What every stop must show: no hard-stop contact, the arm at rest (its
// own state, in the emulator) with its motors off, the log kept.
void ExpectStoppedSafely(const HardwareResult& result, const drivers::GalilEmulator& emulator) {
  EXPECT_FALSE(result.faulted) << result.fault;
  EXPECT_TRUE(result.stopped_at_rest);
  EXPECT_TRUE(result.shutdown_confirmed);
  EXPECT_TRUE(emulator.collisions().empty())
      << emulator.collisions().size() << " hard-stop contacts, the first of joint "
      << emulator.collisions().front().joint + 1
      << " at t = " << emulator.collisions().front().time;
  EXPECT_TRUE(emulator.motor_off(0) && emulator.motor_off(1));
  // The arm's own speed once the motors are off: the stop's criterion is
  // the mean measured speed over its last 0.1 s below stop_speed (0.01
  // rad/s), so the speed at the end of that window may be up to about twice
  // that (a joint still settling).
  const std::vector<double> arm = emulator.arm_state();
  for (int j = 0; j < 2; ++j) {
    EXPECT_LT(std::abs(arm[2 + j]), 0.02) << "joint " << j + 1 << ": " << arm[2 + j] << " rad/s";
  }
  EXPECT_TRUE(result.limit_crossings.empty());
  EXPECT_GT(result.log.num_samples(), 100);
  EXPECT_NEAR(result.log.times.back(), result.simulated_s, 0.0011);
  EXPECT_TRUE(Contains(result.driver_log, "shutdown: at rest after"));
  EXPECT_TRUE(Contains(result.driver_log, "shutdown: motors off: MO"));
}

// Largest |q'| of the measured arm in the log between times a and b.
double PeakSpeed(const systems::VectorLog& log, double a, double b) {
  double peak = 0.0;
  for (int k = 0; k < log.num_samples(); ++k) {
    if (log.times[k] < a || log.times[k] > b) continue;
    peak = std::max({peak, std::abs(log.value(k, 2)), std::abs(log.value(k, 3))});
  }
  return peak;
}

constexpr int kModeColumn = 14;  // LogColumnNames(): ..., tau1, tau2, mode

TEST(HardwareStops, ASlowPlannerDoesNotDelayTheCycleAndTheArmFollowsTheVerifiedStop) {
  const SimulationOptions run = HardwareScenario(2.5);
  LogLines emulator_log, driver_log;
  drivers::GalilEmulator emulator(AnalyticEmulatorFor(run, &emulator_log));
  emulator.Start();
  HardwareOptions hardware = PatientHardwareOptionsFor(run, emulator.port(), &driver_log);
  // The plan for t = 1.0 s (the arm near full speed towards the limits)
  // takes 0.3 s: 30 guard periods, 300 driver cycles.
  constexpr double kSlowSample = 1.0;
  hardware.guard_execution.before_sample = [](double sample_time) {
    if (std::abs(sample_time - kSlowSample) < 1e-6) std::this_thread::sleep_for(300ms);
  };
  const HardwareResult result = RunHardware(hardware);
  ExpectStoppedSafely(result, emulator);
  EXPECT_EQ(result.end, HardwareEnd::kCompleted);
  // The loop went on: had it waited for the plan it would have been 300 ms
  // late at once; a shared machine stalls a loop for a few to ~30 ms.
  EXPECT_LT(result.loop.lateness_max_us, 150000.0) << result.loop.Summary();
  EXPECT_GE(result.loop.cycles, 2490);
  // The late samples followed the verified stop (BRAKE) and were counted.
  // About 30 periods of the stall; beyond them, most plans in time (a slow
  // build, e.g. under AddressSanitizer, may make a few more late).
  EXPECT_GE(result.planner.late_samples, 20) << result.planner.late_samples;
  EXPECT_LT(result.planner.late_samples, result.planner.samples_planned / 2)
      << result.planner.late_samples << " of " << result.planner.samples_planned;
  EXPECT_GE(result.planner.max_planning_seconds, 0.3);
  int brake_rows = 0;
  for (int k = 0; k < result.log.num_samples(); ++k) {
    const double t = result.log.times[k];
    if (t > kSlowSample + 0.02 && t < kSlowSample + 0.2) {
      brake_rows += result.log.value(k, kModeColumn) == 2.0;
    }
  }
  EXPECT_GT(brake_rows, 150) << "the arm must follow the verified stop while the plan is late";
  std::cout << "[ planner  ] late samples " << result.planner.late_samples << ", longest plan "
            << result.planner.max_planning_seconds * 1e3 << " ms; loop: " << result.loop.Summary()
            << "\n";
}

TEST(HardwareStops, AStopRequestAtAnyTimeBringsTheArmToRestBeforeTheMotorsGoOff) {
  for (double request_after : {0.5, 1.15, 2.0}) {
    SCOPED_TRACE("stop requested " + std::to_string(request_after) + " s into the run");
    const SimulationOptions run = HardwareScenario(4.0);
    LogLines emulator_log, driver_log;
    drivers::GalilEmulator emulator(AnalyticEmulatorFor(run, &emulator_log));
    emulator.Start();
    HardwareOptions hardware = PatientHardwareOptionsFor(run, emulator.port(), &driver_log);
    std::atomic<bool> requested{false};
    hardware.stop_requested = [&] { return requested.load(); };
    std::thread requester([&] {
      std::this_thread::sleep_for(std::chrono::duration<double>(request_after));
      requested = true;  // as a SIGINT does (cli/stop_signals.h)
    });
    const HardwareResult result = RunHardware(hardware);
    requester.join();
    ExpectStoppedSafely(result, emulator);
    EXPECT_EQ(result.end, HardwareEnd::kInterrupted);
    EXPECT_LT(result.end_time, request_after + 0.5);  // start-up included
    EXPECT_LT(result.simulated_s, 4.0);
    EXPECT_TRUE(Contains(result.driver_log, "run ended early"));
    std::cout << "[ stop     ] requested at " << request_after
              << " s: ended at t = " << result.end_time << " s, at rest " << result.stop_seconds
              << " s later, speed at "
              << "motors off " << result.speed_at_motors_off[0] << ", "
              << result.speed_at_motors_off[1] << " rad/s, peak speed before "
              << PeakSpeed(result.log, result.end_time - 0.1, result.end_time) << " rad/s\n";
  }
}

// HardwareScenario(4.0) against an emulator whose replies all come 2 ms
// late from about 0.5 s into the run (3 commands per cycle, heartbeats
// aside; the arm at about 2 rad/s): no cycle fits its 1 ms any more, and
// the 11th late cycle in a row is a deadline fault. The controller runs its
// heartbeat watchdog with `watchdog_ms` (> 0; its brake program with it),
// or none (0: no watchdog, no brake program). `brakes` gets the brakes the
// controller's program started.
HardwareResult RunWithLateReplies(double watchdog_ms,
                                  std::vector<drivers::GalilBrakeRecord>* brakes,
                                  std::array<double, 4>* arm_at_end,
                                  std::vector<multibody::CollisionEvent>* contacts) {
  const SimulationOptions run = HardwareScenario(4.0);
  LogLines emulator_log, driver_log;
  drivers::GalilEmulatorOptions emulator_options = AnalyticEmulatorFor(run, &emulator_log);
  emulator_options.controller.watchdog = watchdog_ms > 0.0;
  if (watchdog_ms > 0.0) emulator_options.controller.watchdog_timeout_ms = watchdog_ms;
  emulator_options.reply_latency = 2ms;
  emulator_options.latency_after_commands = 1500;
  drivers::GalilEmulator emulator(emulator_options);
  emulator.Start();
  HardwareOptions hardware = PatientHardwareOptionsFor(run, emulator.port(), &driver_log);
  hardware.driver.max_consecutive_deadline_misses = 10;
  hardware.driver.require_watchdog = watchdog_ms > 0.0;
  const HardwareResult result = RunHardware(hardware);
  *brakes = emulator.brakes();
  const std::vector<double> arm = emulator.arm_state();
  std::copy(arm.begin(), arm.end(), arm_at_end->begin());
  *contacts = emulator.collisions();
  EXPECT_TRUE(emulator.motor_off(0) && emulator.motor_off(1));
  return result;
}

// The emulator's record after a deadline fault: no hard-stop contact, no
// logged limit crossing, the arm at rest (its own speed; see
// ExpectStoppedSafely for the 0.02 rad/s).
void ExpectNoContactAndAtRest(const HardwareResult& result,
                              const std::vector<multibody::CollisionEvent>& contacts,
                              const std::array<double, 4>& arm) {
  EXPECT_TRUE(contacts.empty()) << contacts.size() << " hard-stop contacts, the first of joint "
                                << contacts.front().joint + 1
                                << " at t = " << contacts.front().time;
  EXPECT_TRUE(result.limit_crossings.empty());
  for (int j = 0; j < 2; ++j) {
    EXPECT_LT(std::abs(arm[2 + j]), 0.02) << "joint " << j + 1 << ": " << arm[2 + j] << " rad/s";
  }
}

// A host that cannot keep its period cannot keep its own controlled stop:
// with the brake program on the controller, the deadline fault hands the
// stop to it (BRK=1), which brakes on the controller's clock.
TEST(HardwareStops, ADeadlineFaultHandsTheStopToTheControllersBrake) {
  std::vector<drivers::GalilBrakeRecord> brakes;
  std::array<double, 4> arm{};
  std::vector<multibody::CollisionEvent> contacts;
  const HardwareResult result = RunWithLateReplies(300.0, &brakes, &arm, &contacts);
  ASSERT_TRUE(result.faulted);
  EXPECT_EQ(result.end, HardwareEnd::kDriverFault);
  EXPECT_EQ(result.fault_kind, drivers::DriverFaultKind::kDeadlines) << result.fault;
  EXPECT_NE(result.fault.find("cycles in a row ended after their deadline"), std::string::npos)
      << result.fault;
  EXPECT_NE(result.fault.find("the controller's brake brought the arm to rest"), std::string::npos)
      << result.fault;
  EXPECT_TRUE(result.motors_off_confirmed);
  EXPECT_TRUE(Contains(result.driver_log, "handed to the controller's brake program (BRK=1)"));
  ASSERT_EQ(brakes.size(), 1u);
  EXPECT_TRUE(brakes[0].requested);  // by the host, not a stale heartbeat
  EXPECT_GE(brakes[0].rest_time, 0.0) << "the brake ended without the arm at rest";
  EXPECT_FALSE(brakes[0].timed_out);
  // Injected at about 0.5 s: the fault came well before the end of the run.
  EXPECT_LT(result.simulated_s, 1.5);
  ExpectNoContactAndAtRest(result, contacts, arm);
  std::cout << "[ deadline ] fault at t = " << result.simulated_s << " s; the controller's brake "
            << "from " << brakes[0].start_speed[0] << ", " << brakes[0].start_speed[1]
            << " rad/s to rest in " << brakes[0].rest_time - brakes[0].start_time << " s\n";
}

// Without the brake program the host's controlled stop is what there is
// (better than motors off for a moving arm): the cycles go on, late, while
// the guard stops the arm at the rate the link allows.
TEST(HardwareStops, WithoutTheBrakeProgramADeadlineFaultIsTheHostsStopAtTheRateTheLinkAllows) {
  std::vector<drivers::GalilBrakeRecord> brakes;
  std::array<double, 4> arm{};
  std::vector<multibody::CollisionEvent> contacts;
  const HardwareResult result = RunWithLateReplies(0.0, &brakes, &arm, &contacts);
  EXPECT_FALSE(result.faulted) << result.fault;
  EXPECT_EQ(result.end, HardwareEnd::kSurvivedFault) << result.end_cause;
  EXPECT_NE(result.end_cause.find("deadlines"), std::string::npos) << result.end_cause;
  EXPECT_GT(result.stop_deadline_misses, 10);  // the stop ran late, and finished
  EXPECT_TRUE(Contains(result.driver_log, "FAULT survived (deadlines"));
  EXPECT_TRUE(brakes.empty());
  EXPECT_TRUE(result.stopped_at_rest);
  EXPECT_TRUE(result.shutdown_confirmed);
  ExpectNoContactAndAtRest(result, contacts, arm);
  EXPECT_TRUE(Contains(result.driver_log, "shutdown: at rest after"));
  std::cout << "[ deadline ] ended at t = " << result.end_time << " s (" << result.end_cause
            << "); stop " << result.stop_seconds << " s simulated in " << result.stop_wall_seconds
            << " s wall, " << result.stop_deadline_misses << " late cycles\n";
}

// The same with the hardware scenarios' 30 ms watchdog: the late cycles
// (about 6 ms each) before the fault must not space the heartbeats beyond
// it, or the controller's brake would start on a stale heartbeat instead
// of the host's request.
TEST(HardwareStops, LateCyclesKeepTheHeartbeatWithinA30msWatchdog) {
  std::vector<drivers::GalilBrakeRecord> brakes;
  std::array<double, 4> arm{};
  std::vector<multibody::CollisionEvent> contacts;
  const HardwareResult result = RunWithLateReplies(30.0, &brakes, &arm, &contacts);
  EXPECT_EQ(result.fault_kind, drivers::DriverFaultKind::kDeadlines) << result.fault;
  ASSERT_EQ(brakes.size(), 1u);
  EXPECT_TRUE(brakes[0].requested);
  EXPECT_TRUE(contacts.empty());
}

TEST(HardwareStops, GarbageRepliesWithTheLinkOpenStopTheArmUnderControl) {
  const SimulationOptions run = HardwareScenario(4.0);
  LogLines emulator_log, driver_log;
  drivers::GalilEmulatorOptions emulator_options = AnalyticEmulatorFor(run, &emulator_log);
  // Three garbage replies about 0.6 s into the run (the arm at about 2
  // rad/s), then the link works.
  emulator_options.garbage_after_commands = 1800;
  emulator_options.garbage_replies = 3;
  drivers::GalilEmulator emulator(emulator_options);
  emulator.Start();
  const HardwareResult result =
      RunHardware(PatientHardwareOptionsFor(run, emulator.port(), &driver_log));
  ExpectStoppedSafely(result, emulator);
  EXPECT_EQ(result.end, HardwareEnd::kSurvivedFault) << result.end_cause;
  EXPECT_NE(result.end_cause.find("protocol"), std::string::npos) << result.end_cause;
  EXPECT_GE(result.loop.failed_cycles, 1);
  EXPECT_GE(result.loop.resynchronizations, 1);
  std::cout << "[ garbage  ] ended at t = " << result.end_time << " s; " << result.loop.Summary()
            << "\n";
}

TEST(HardwareStops, EndlessGarbageEndsTheRunAfterTheSurvivableFailedCycles) {
  const SimulationOptions run = HardwareScenario(4.0);
  LogLines emulator_log, driver_log;
  drivers::GalilEmulatorOptions emulator_options = AnalyticEmulatorFor(run, &emulator_log);
  emulator_options.garbage_after_commands = 3300;
  drivers::GalilEmulator emulator(emulator_options);
  emulator.Start();
  HardwareOptions hardware = PatientHardwareOptionsFor(run, emulator.port(), &driver_log);
  const HardwareResult result = RunHardware(hardware);
  ASSERT_TRUE(result.faulted);
  EXPECT_EQ(result.end, HardwareEnd::kDriverFault);
  EXPECT_EQ(result.fault_kind, drivers::DriverFaultKind::kProtocol) << result.fault;
  // One more than the survivable failed cycles, each tried on a
  // resynchronized stream.
  EXPECT_NE(result.fault.find(std::to_string(hardware.driver.max_failed_cycles + 1) +
                              " failed cycles in a row"),
            std::string::npos)
      << result.fault;
  EXPECT_GT(result.log.num_samples(), 900);
}

}  // namespace
}  // namespace armguard::diagrams
