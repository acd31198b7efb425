// The hardware diagram against the Galil emulator on loopback: the same
// controller subdiagram as the simulation, the Galil driver in place of the
// plant, paced in real time. The emulator's hard stops sit exactly at the
// joint limits, so a hard-stop contact is a collision.

#include "armguard/diagrams/hardware_diagram.h"

#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "armguard/diagrams/paper_scenario.h"
#include "armguard/drivers/galil/galil_emulator.h"
#include "armguard/tests/common/child_emulator.h"
#include "armguard/tests/common/hardware_scenario.h"
#include "armguard/tests/common/log_lines.h"

namespace armguard::diagrams {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

using test::LogLines;

using test::EmulatorOptionsFor;
using test::HardwareOptionsFor;
using test::HardwareScenario;

bool Contains(const std::vector<std::string>& lines, const std::string& text) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](const std::string& line) { return line.find(text) != std::string::npos; });
}

TEST(HardwareDiagram, PaperScenarioOnTheEmulatorIsSafeAndFollowsTheSimulation) {
  const SimulationOptions run = HardwareScenario(4.0);
  LogLines emulator_log, driver_log;
  drivers::GalilEmulatorOptions emulator_options = EmulatorOptionsFor(run, &emulator_log);
  emulator_options.plant = drivers::GalilEmulatedPlant::kSimbody;
  drivers::GalilEmulator emulator(emulator_options);
  emulator.Start();

  const auto wall_start = Clock::now();
  const HardwareResult result = RunHardware(HardwareOptionsFor(run, emulator.port(), &driver_log));
  const double wall = std::chrono::duration<double>(Clock::now() - wall_start).count();
  ASSERT_FALSE(result.faulted) << result.fault;
  EXPECT_TRUE(result.shutdown_confirmed);
  EXPECT_TRUE(emulator.motor_off(0) && emulator.motor_off(1));  // shut down
  // The emulated arm's own state: at rest with its motors off (it would
  // coast on otherwise: the paper's arm moves in a horizontal plane).
  const std::vector<double> arm_at_end = emulator.arm_state();
  for (int j = 0; j < 2; ++j) EXPECT_LT(std::abs(arm_at_end[2 + j]), 0.01) << "joint " << j + 1;
  ASSERT_FALSE(emulator.failed());

  // Realtime: 4 s of run take 4 s of wall time (plus start-up).
  EXPECT_GT(wall, 3.9);
  // Then the controlled stop: the paper's reference still moves at 0.5 and
  // 0.33 rad/s at 4 s; the motors go off only on an arm at rest.
  EXPECT_TRUE(result.stopped_at_rest);
  EXPECT_GT(result.stop_seconds, 0.1);
  EXPECT_LT(result.stop_seconds, 2.0);
  EXPECT_NEAR(result.simulated_s, 4.0 + result.stop_seconds, 1e-9);
  for (int j = 0; j < 2; ++j) EXPECT_LT(result.speed_at_motors_off[j], 0.01) << "joint " << j + 1;
  EXPECT_GE(result.loop.cycles, 3990);

  // Safe: no hard-stop contact in the emulator, none in the measured state.
  EXPECT_TRUE(emulator.collisions().empty())
      << emulator.collisions().size() << " hard-stop contacts, the first of joint "
      << emulator.collisions().front().joint + 1
      << " at t = " << emulator.collisions().front().time;
  EXPECT_TRUE(result.limit_crossings.empty());
  for (int j = 0; j < 2; ++j) {
    EXPECT_GT(result.metrics.min_distance_lower[j], 0.0) << "joint " << j + 1;
    EXPECT_GT(result.metrics.min_distance_upper[j], 0.0) << "joint " << j + 1;
  }
  EXPECT_FALSE(result.metrics.non_finite);
  // The guard ran every sample and intervened (the reference leaves the
  // allowed region at about 1.2 s).
  EXPECT_GE(result.metrics.guard_time.samples, 399);
  EXPECT_GT(result.metrics.mode_samples[1] + result.metrics.mode_samples[2], 0);

  // The guard started from the measured state: the first logged guarded
  // reference is the start-up measurement, at rest.
  ASSERT_GT(result.log.num_samples(), 3990);
  EXPECT_EQ(result.log.width, static_cast<int>(LogColumnNames().size()));
  for (int j = 0; j < 2; ++j) {
    EXPECT_NEAR(result.start_state[j], run.initial_position[j], 1e-3);
    EXPECT_DOUBLE_EQ(result.log.value(0, 6 + j), result.start_state[j]);      // qr
    EXPECT_DOUBLE_EQ(result.log.value(0, 8 + j), result.start_state[2 + j]);  // vr
  }
  EXPECT_TRUE(Contains(result.driver_log, "start-up: done"));
  EXPECT_TRUE(Contains(result.driver_log, "shutdown: controlled stop"));
  EXPECT_TRUE(Contains(result.driver_log, "shutdown: at rest after"));
  EXPECT_TRUE(Contains(result.driver_log, "shutdown: motors off: MO"));

  // The same run simulated (Simbody plant, continuous feedback) from the
  // state the hardware's guard started from. It must be that state, not the
  // nominal start pose: the guard's plan is the argmin of (53) over the
  // verified next states, a discontinuous function of its input, and from
  // rest behind a moving reference the plans from (-0.5, 0.4) and from the
  // encoder-quantised (-0.499984, 0.400003) part by up to 0.07 rad (0.096
  // rad for a 1e-5 rad change of q2) before both rejoin the reference.
  // From the same start the two guards see the same inputs and must commit
  // the same plan, bit for bit: the controller subdiagram is unchanged.
  // What remains is the hardware loop: one cycle of delay, torque held for
  // 1 ms, encoder counts and velocities from differences; on a quiet loop
  // that keeps |q_hw - q_sim| to a few mrad. A stall of the loop (or of the
  // emulator's simulation thread) holds the last torque for its duration,
  // and the error then grows with the stall: the closeness is asserted when
  // the loop never ran more than 5 ms late (5 cycles), and reported
  // otherwise.
  SimulationOptions same_start = run;
  same_start.initial_position = {result.start_state[0], result.start_state[1]};
  same_start.initial_velocity = {result.start_state[2], result.start_state[3]};
  const SimulationResult simulated = RunSimulation(same_start);
  ASSERT_TRUE(simulated.collisions.empty());
  double worst = 0.0;
  double worst_time = 0.0;
  double worst_plan = 0.0;
  int compared = 0;
  for (int k = 0; k < result.log.num_samples(); ++k) {
    const double t = result.log.times[k];
    const int s = static_cast<int>(std::lround(t / run.log_period));
    if (s >= simulated.log.num_samples()) break;
    ASSERT_NEAR(simulated.log.times[s], t, 1e-9);
    for (int j = 0; j < 2; ++j) {
      const double error = std::abs(result.log.value(k, j) - simulated.log.value(s, j));
      if (error > worst) {
        worst = error;
        worst_time = t;
      }
      // The guarded reference qr, qr', qr'' (columns 6..11).
      for (int c = 6 + j; c < 12; c += 2) {
        worst_plan =
            std::max(worst_plan, std::abs(result.log.value(k, c) - simulated.log.value(s, c)));
      }
    }
    ++compared;
  }
  // The hardware's guard plans on its planner thread one period ahead: the
  // same plans as the simulation's synchronous guard as long as every plan
  // was ready in time (a late one follows the verified stop instead).
  if (result.planner.late_samples == 0) {
    EXPECT_EQ(worst_plan, 0.0) << "the hardware's guard planned differently from the simulation's";
  } else {
    std::cout << "[ compare  ] plans not compared: " << result.planner.late_samples
              << " late samples followed the verified stop\n";
  }
  EXPECT_GE(result.planner.samples_taken, 390);
  EXPECT_GT(compared, 3990);
  std::cout << "[ compare  ] largest |q_hw - q_sim| = " << worst << " rad at t = " << worst_time
            << " s over " << compared << " samples; loop: " << result.loop.Summary()
            << "; emulator realtime rate " << emulator.achieved_realtime_rate() << ", lag max "
            << emulator.max_realtime_lag() * 1e3 << " ms"
            << "; max torque ratio hw " << result.metrics.max_torque_ratio[0]
            << " (t = " << result.metrics.max_torque_ratio_time[0] << "), "
            << result.metrics.max_torque_ratio[1]
            << " (t = " << result.metrics.max_torque_ratio_time[1] << "), sim "
            << simulated.metrics.max_torque_ratio[0] << ", "
            << simulated.metrics.max_torque_ratio[1] << "; max plan error hw "
            << result.metrics.max_plan_error[0] << ", " << result.metrics.max_plan_error[1] << "\n";
  RecordProperty("largest_q_difference_rad", std::to_string(worst));
  RecordProperty("loop_lateness_max_us", std::to_string(result.loop.lateness_max_us));
  // Both ends must have kept time: the host's loop and the emulator's
  // simulation thread (a stall there also holds the torque).
  const double emulator_lag_us = emulator.max_realtime_lag() * 1e6;
  RecordProperty("emulator_lag_max_us", std::to_string(emulator_lag_us));
  if (result.loop.lateness_max_us < 5000.0 && emulator_lag_us < 5000.0) {
    // 0.05 rad: the guard's margin (what the plan leaves for tracking
    // errors), several times what a punctual loop shows.
    EXPECT_LT(worst, 0.05) << "largest |q_hardware - q_simulated|";
    // The commanded torque within the limits: the guard plans with 80 % of
    // them, feedback on a punctual loop needs far less than the rest.
    for (int j = 0; j < 2; ++j) {
      EXPECT_LE(result.metrics.max_torque_ratio[j], 1.0) << "joint " << j + 1;
    }
  } else {
    std::cout << "[ compare  ] not asserted: the loop ran up to "
              << result.loop.lateness_max_us / 1000.0 << " ms late, the emulator up to "
              << emulator_lag_us / 1000.0 << " ms\n";
  }
}

using test::ChildEmulator;

TEST(HardwareDiagram, EmulatorKilledMidRunReportsTheFaultAndKeepsTheLog) {
  SimulationOptions run = HardwareScenario(3.0);
  const auto csv = std::filesystem::temp_directory_path() /
                   ("hardware_diagram_test_" + std::to_string(getpid()) + ".csv");
  run.csv_path = csv.string();
  ChildEmulator child(
      {"--port", "0", "--plant", "analytic", "--q0", "-0.5,0.4", "--watchdog-ms", "300"});
  ASSERT_GT(child.port(), 0);
  LogLines driver_log;
  std::thread killer([&] {
    std::this_thread::sleep_for(800ms);
    child.Kill();
  });
  const auto start = Clock::now();
  const HardwareResult result = RunHardware(HardwareOptionsFor(run, child.port(), &driver_log));
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  killer.join();

  ASSERT_TRUE(result.faulted);
  // The killed emulator's sockets close as the process exits: the link is
  // lost (connection), or, when the exit takes longer than the 10 ms cycle
  // timeout (a process under AddressSanitizer unmaps its shadow memory
  // first), the reply is late (timeout). Either is the right fault.
  EXPECT_TRUE(result.fault_kind == drivers::DriverFaultKind::kConnection ||
              result.fault_kind == drivers::DriverFaultKind::kTimeout)
      << result.fault;
  EXPECT_FALSE(result.motors_off_confirmed);  // nobody left to confirm it
  EXPECT_FALSE(result.fault.empty());
  // Killed 0.8 s after the start (start-up included): the next command
  // fails on the closed link at once or within the cycle timeout (10 ms);
  // the run ends well before its 3 s.
  EXPECT_LT(wall, 0.8 + 0.5);
  EXPECT_GT(result.simulated_s, 0.3);
  EXPECT_LT(result.simulated_s, 1.0);
  EXPECT_TRUE(Contains(result.driver_log,
                       std::string("FAULT (") + drivers::ToString(result.fault_kind) + ")"));

  // The log up to the fault is kept, in memory and in the streamed CSV.
  const int samples = result.log.num_samples();
  EXPECT_GT(samples, 300);
  EXPECT_NEAR(result.log.times.back(), result.simulated_s, 0.0011);
  std::ifstream in(csv);
  ASSERT_TRUE(in.good());
  std::string line;
  int rows = -1;  // the header
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, samples);
  std::filesystem::remove(csv);
}

TEST(HardwareDiagram, RefusedConnectionIsAStartUpFault) {
  SimulationOptions run = HardwareScenario(1.0);
  LogLines emulator_log, driver_log;
  drivers::GalilEmulatorOptions emulator_options = EmulatorOptionsFor(run, &emulator_log);
  emulator_options.plant = drivers::GalilEmulatedPlant::kAnalytic;
  emulator_options.refuse_connections = true;
  drivers::GalilEmulator emulator(emulator_options);
  emulator.Start();
  HardwareOptions hardware = HardwareOptionsFor(run, emulator.port(), &driver_log);
  const auto start = Clock::now();
  const HardwareResult result = RunHardware(hardware);
  EXPECT_LT(Clock::now() - start, hardware.driver.connect_timeout + 500ms);
  ASSERT_TRUE(result.faulted);
  // The killed emulator's sockets close as the process exits: the link is
  // lost (connection), or, when the exit takes longer than the 10 ms cycle
  // timeout (a process under AddressSanitizer unmaps its shadow memory
  // first), the reply is late (timeout). Either is the right fault.
  EXPECT_TRUE(result.fault_kind == drivers::DriverFaultKind::kConnection ||
              result.fault_kind == drivers::DriverFaultKind::kTimeout)
      << result.fault;
  EXPECT_EQ(result.log.num_samples(), 0);
  EXPECT_EQ(result.loop.cycles, 0);
}

TEST(HardwareDiagram, LimitCrossingsFromTheLog) {
  systems::VectorLog log;
  log.width = 4;
  multibody::ArmLimits limits;
  limits.position_lower = {-1.0, -1.0};
  limits.position_upper = {1.0, 1.0};
  // q1 goes out above at t = 1 and comes back; q2 goes out below at t = 2.
  const std::vector<std::array<double, 4>> rows = {
      {0.5, 0.0, 0.1, 0.0}, {1.01, 0.0, 0.3, 0.0}, {1.02, -1.1, 0.2, -0.4}, {0.9, -1.2, -0.1, 0.0}};
  for (int k = 0; k < 4; ++k) {
    log.times.push_back(k);
    log.data.insert(log.data.end(), rows[k].begin(), rows[k].end());
  }
  const auto crossings = LimitCrossings(log, limits);
  ASSERT_EQ(crossings.size(), 2u);
  EXPECT_EQ(crossings[0].joint, 0);
  EXPECT_EQ(crossings[0].limit, multibody::JointLimitSide::kUpper);
  EXPECT_EQ(crossings[0].time, 1.0);
  EXPECT_EQ(crossings[0].speed, 0.3);
  EXPECT_EQ(crossings[1].joint, 1);
  EXPECT_EQ(crossings[1].limit, multibody::JointLimitSide::kLower);
  EXPECT_EQ(crossings[1].time, 2.0);
  EXPECT_EQ(crossings[1].speed, 0.4);
}

}  // namespace
}  // namespace armguard::diagrams
