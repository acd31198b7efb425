// The emulated Galil controller on loopback (drivers/galil/galil_emulator.h),
// through GalilConnection. Each test runs the emulator in-process on port 0
// for well under a second of realtime.

#include "armguard/drivers/galil/galil_emulator.h"
#include "armguard/tests/common/arm_rk4.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "armguard/drivers/galil/galil_connection.h"
#include "armguard/multibody/arm_model.h"
#include "armguard/tests/common/log_lines.h"

namespace armguard::drivers {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

using test::LogLines;

std::unique_ptr<GalilEmulator> StartEmulator(GalilEmulatorOptions options, LogLines* log) {
  options.log = log->Sink();
  auto emulator = std::make_unique<GalilEmulator>(std::move(options));
  emulator->Start();
  return emulator;
}

std::string Data(GalilConnection& c, const std::string& command) {
  return std::string(c.Command(command, 500ms).data);
}

// q(t1) from q(t0) under constant torque, by RK4 on the closed-form model
// (the plant's own dynamics agree with it to round-off: docs/platform.md).
std::array<double, 4> Integrate(const multibody::ArmParameters& arm, std::array<double, 4> x,
                                const multibody::Vec2<double>& tau, double duration) {
  const auto model = multibody::MakeArmModel(arm, arm.payload);
  const int steps = 2000;
  const double h = duration / steps;
  for (int i = 0; i < steps; ++i) x = test::ArmRk4Step(model, x, tau, h);
  return x;
}

TEST(GalilEmulator, IdentifiesAndAnswersTheProtocol) {
  LogLines log;
  auto emulator = StartEmulator({}, &log);
  ASSERT_GT(emulator->port(), 0);
  GalilConnection c;
  c.Connect("127.0.0.1", emulator->port(), 1s);
  EXPECT_EQ(Data(c, "\x12\x16"), "DMC4020 Rev 1.2h (armguard emulator)");
  EXPECT_EQ(Data(c, "TP"), "0,0");                       // incremental encoders: 0 at power-up
  EXPECT_EQ(Data(c, "MG _MOA,_MOB"), " 1.0000 1.0000");  // motors off at power-up
  try {
    c.Command("FOO", 500ms);
    FAIL() << "no error";
  } catch (const GalilCommandRejected& e) {
    EXPECT_EQ(e.code(), 1);
    EXPECT_EQ(e.text(), "Unrecognized command");
  }
  EXPECT_TRUE(log.Contains("connected (handle 1"));
}

TEST(GalilEmulator, TorqueFromOffsetVoltsMovesTheArmAsTheModelSays) {
  for (const GalilEmulatedPlant plant :
       {GalilEmulatedPlant::kAnalytic, GalilEmulatedPlant::kSimbody}) {
    SCOPED_TRACE(plant == GalilEmulatedPlant::kSimbody ? "simbody" : "analytic");
    LogLines log;
    GalilEmulatorOptions options;
    options.plant = plant;
    options.initial_position = {-0.5, 0.4};
    options.controller.watchdog = false;  // no heartbeat in this test
    auto emulator = StartEmulator(options, &log);
    GalilConnection c;
    c.Connect("127.0.0.1", emulator->port(), 1s);
    for (const char* command : {"KP 0,0", "KI 0,0", "KD 0,0", "OF 2,-1.5", "SH AB"}) {
      c.CommandAccepted(command, 500ms);
    }
    // The torque acts from the first servo tick after SH: take the state
    // there on, and compare a later one with the model under that torque.
    std::this_thread::sleep_for(20ms);
    double t0 = 0.0;
    const auto x0 = emulator->arm_state(&t0);
    std::this_thread::sleep_for(200ms);
    double t1 = 0.0;
    const auto x1 = emulator->arm_state(&t1);
    ASSERT_GT(t1 - t0, 0.15);
    // Volts x Nm/V of the default axes (0.5 A/V x 0.55 and 0.22 Nm/A).
    const multibody::Vec2<double> tau = {2.0 * 0.275, -1.5 * 0.11};
    const auto expected = Integrate(options.arm, {x0[0], x0[1], x0[2], x0[3]}, tau, t1 - t0);
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(x1[j], expected[j], 1e-6) << "state " << j;
    EXPECT_GT(std::abs(x1[0] - x0[0]), 0.01);  // it did move
    // TP is the encoder: whole counts of the angle since power-up. The arm
    // moves on between two looks at it, so TP lies between the counts of
    // the states just before and just after the query.
    const auto before = emulator->arm_state();
    std::array<double, 2> tp{};
    c.CommandNumbers("TP", tp, 500ms);
    const auto after = emulator->arm_state();
    for (int j = 0; j < 2; ++j) {
      auto counts = [&](const std::vector<double>& x) {
        return EncoderCounts(options.axes[j], x[j]) -
               std::floor(EncoderCounts(options.axes[j], options.initial_position[j]));
      };
      EXPECT_GE(tp[j], std::min(counts(before), counts(after)) - 1.0) << "joint " << j;
      EXPECT_LE(tp[j], std::max(counts(before), counts(after)) + 1.0) << "joint " << j;
    }
  }
}

TEST(GalilEmulator, WatchdogTurnsTheMotorsOffWhenTheHostGoesSilent) {
  LogLines log;
  GalilEmulatorOptions options;
  options.plant = GalilEmulatedPlant::kAnalytic;
  options.controller.watchdog_timeout_ms = 100.0;
  auto emulator = StartEmulator(options, &log);
  GalilConnection c;
  c.Connect("127.0.0.1", emulator->port(), 1s);
  for (const char* command : {"KP 0,0", "KI 0,0", "KD 0,0", "OF 0.1,0.1", "HB=1", "SH AB"}) {
    c.CommandAccepted(command, 500ms);
  }
  // A heartbeat every 10 ms keeps the motors on...
  auto silent_from = Clock::now();
  for (int k = 2; k < 20; ++k) {
    c.CommandAccepted("HB=" + std::to_string(k), 500ms);
    silent_from = Clock::now();
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_FALSE(emulator->motor_off(0));
  EXPECT_EQ(emulator->watchdog_trips(), 0);
  // ... silence starts the brake once the timeout has passed; the arm
  // (slow: 0.1 V for a little over 100 ms) is at rest within a few loops,
  // held still for 100 ms, and then the motors go off.
  while (!emulator->motor_off(0) && Clock::now() - silent_from < 2s) {
    std::this_thread::sleep_for(1ms);
  }
  const auto waited = Clock::now() - silent_from;
  EXPECT_TRUE(emulator->motor_off(0));
  EXPECT_TRUE(emulator->motor_off(1));
  // In wall time, about the timeout plus the brake and its hold: the
  // emulator's clock may lag a few ms on a loaded machine and catch up, so
  // only roughly.
  EXPECT_GE(waited, 150ms);
  EXPECT_LT(waited, 700ms);
  EXPECT_EQ(emulator->watchdog_trips(), 1);
  EXPECT_EQ(Data(c, "MG _MOA,_MOB"), " 1.0000 1.0000");
  std::this_thread::sleep_for(30ms);  // the log is drained every 10 ms of simulation
  // In the controller's own time, exactly: the brake starts at the first
  // pass of the program's loop (every 4 servo ticks) after the heartbeat has
  // been silent for more than 100 ms; the arm, barely moving, is at rest
  // within a few passes, and then the motors go off.
  std::string trip;
  {
    std::lock_guard<std::mutex> lock(log.mutex);
    for (const auto& line : log.lines) {
      if (line.find("watchdog: heartbeat HB unchanged for ") != std::string::npos) trip = line;
    }
  }
  ASSERT_FALSE(trip.empty());
  const double silent_ms = std::stod(trip.substr(trip.find(" for ") + 5));
  EXPECT_GT(silent_ms, 100.0) << trip;
  EXPECT_LE(silent_ms, 100.0 + 4 * 0.9765625 + 1e-6) << trip;
  ASSERT_EQ(emulator->brakes().size(), 1u);
  EXPECT_GT(emulator->brakes()[0].rest_time, 0.0);
  const auto offs = emulator->motors_off_records();
  ASSERT_EQ(offs.size(), 1u);
  EXPECT_LT(std::abs(offs[0].speed[0]), 0.02);
  EXPECT_LT(std::abs(offs[0].speed[1]), 0.02);
  EXPECT_NE(emulator->StopReport().find("at rest: yes"), std::string::npos)
      << emulator->StopReport();
}

TEST(GalilEmulator, HandleLimitResetsTheNinthClient) {
  LogLines log;
  GalilEmulatorOptions options;
  options.plant = GalilEmulatedPlant::kAnalytic;
  auto emulator = StartEmulator(options, &log);
  std::vector<std::unique_ptr<GalilConnection>> clients;
  for (int i = 0; i < 8; ++i) {
    clients.push_back(std::make_unique<GalilConnection>());
    clients.back()->Connect("127.0.0.1", emulator->port(), 1s);
    EXPECT_EQ(Data(*clients.back(), "TP A"), "0");
  }
  // The handshake completes, then the reset arrives: the connect or the
  // first command sees it.
  GalilConnection ninth;
  EXPECT_THROW(
      {
        ninth.Connect("127.0.0.1", emulator->port(), 1s);
        ninth.Command("TP A", 500ms);
      },
      GalilConnectionError);
  EXPECT_EQ(emulator->reset_clients(), 1);
  // A freed handle can be used again.
  clients.front()->Close();
  const auto deadline = Clock::now() + 1s;
  while (emulator->connected_clients() > 7 && Clock::now() < deadline) {
    std::this_thread::sleep_for(1ms);
  }
  GalilConnection again;
  again.Connect("127.0.0.1", emulator->port(), 1s);
  EXPECT_EQ(Data(again, "TP A"), "0");
  EXPECT_TRUE(log.Contains("all 8 handles in use"));
}

TEST(GalilEmulator, FaultInjection) {
  GalilEmulatorOptions base;
  base.plant = GalilEmulatedPlant::kAnalytic;
  {
    SCOPED_TRACE("latency after 2 commands");
    LogLines log;
    GalilEmulatorOptions options = base;
    options.reply_latency = 50ms;
    options.latency_after_commands = 2;
    auto emulator = StartEmulator(options, &log);
    GalilConnection c;
    c.Connect("127.0.0.1", emulator->port(), 1s);
    c.Command("TP", 20ms);
    c.Command("TP", 20ms);
    const auto start = Clock::now();
    EXPECT_THROW(c.Command("TP", 20ms), GalilTimeoutError);
    EXPECT_LT(Clock::now() - start, 45ms);
    // The late reply is discarded; the next one is awaited patiently.
    EXPECT_EQ(Data(c, "TP A"), "0");
  }
  {
    SCOPED_TRACE("dropped after 3 commands");
    LogLines log;
    GalilEmulatorOptions options = base;
    options.drop_after_commands = 3;
    auto emulator = StartEmulator(options, &log);
    GalilConnection c;
    c.Connect("127.0.0.1", emulator->port(), 1s);
    for (int i = 0; i < 3; ++i) c.Command("TP", 500ms);
    EXPECT_THROW(c.Command("TP", 500ms), GalilConnectionError);
    EXPECT_TRUE(log.Contains("dropped after 3 commands"));
  }
  {
    SCOPED_TRACE("garbage after 1 command");
    LogLines log;
    GalilEmulatorOptions options = base;
    options.garbage_after_commands = 1;
    auto emulator = StartEmulator(options, &log);
    GalilConnection c;
    c.Connect("127.0.0.1", emulator->port(), 1s);
    c.Command("TP", 500ms);
    EXPECT_THROW(c.Command("TP", 500ms), GalilProtocolError);
  }
  {
    SCOPED_TRACE("refusing connections");
    LogLines log;
    GalilEmulatorOptions options = base;
    options.refuse_connections = true;
    auto emulator = StartEmulator(options, &log);
    GalilConnection c;
    EXPECT_THROW(c.Connect("127.0.0.1", emulator->port(), 1s), GalilConnectionError);
  }
}

TEST(GalilEmulator, HardStopsHoldTheArm) {
  LogLines log;
  GalilEmulatorOptions options;
  options.plant = GalilEmulatedPlant::kAnalytic;
  options.stop_lower = {-0.2, -2.3};
  options.stop_upper = {0.2, 2.3};
  auto emulator = StartEmulator(options, &log);
  GalilConnection c;
  c.Connect("127.0.0.1", emulator->port(), 1s);
  for (const char* command : {"KP 0,0", "KI 0,0", "KD 0,0", "OF 8,0", "SH AB"}) {
    c.CommandAccepted(command, 500ms);
  }
  for (int k = 0; k < 40; ++k) {  // keep the watchdog fed while the arm runs into the stop
    c.CommandAccepted("HB=" + std::to_string(k), 500ms);
    std::this_thread::sleep_for(10ms);
  }
  const auto x = emulator->arm_state();
  EXPECT_GT(x[0], 0.19);
  EXPECT_LT(x[0], 0.21);  // 2 Nm into a 1e4 Nm/rad stop: 2e-4 rad
  ASSERT_FALSE(emulator->collisions().empty());
  EXPECT_EQ(emulator->collisions().front().joint, 0);
  std::this_thread::sleep_for(30ms);
  EXPECT_TRUE(log.Contains("hard stop: joint 1 hit its upper stop"));
}

TEST(GalilEmulator, RunsInRealTime) {
  LogLines log;
  GalilEmulatorOptions options;  // the Simbody plant
  auto emulator = StartEmulator(options, &log);
  std::this_thread::sleep_for(300ms);
  double t = 0.0;
  emulator->arm_state(&t);
  EXPECT_GT(t, 0.2);
  EXPECT_LT(t, 0.31);
  EXPECT_FALSE(emulator->failed());
}

// TH lists the clients connected now, each on the first free handle, with
// its address and port; a handle is free again once its client has left.
TEST(GalilEmulator, ThListsTheConnectedHandles) {
  LogLines log;
  GalilEmulatorOptions options;
  options.plant = GalilEmulatedPlant::kAnalytic;
  auto emulator = StartEmulator(options, &log);
  const std::string port = std::to_string(emulator->port());
  GalilConnection first, second;
  first.Connect("127.0.0.1", emulator->port(), 1s);
  second.Connect("127.0.0.1", emulator->port(), 1s);
  Data(first, "MG TIME");
  Data(second, "MG TIME");
  const auto line = [&](char handle, const GalilConnection& c) {
    return std::string("IH") + handle + " TCP PORT " + port + " TO IP ADDRESS 127,0,0,1 PORT " +
           std::to_string(c.local_port());
  };
  std::string expected = "CONTROLLER IP ADDRESS 127,0,0,1 ETHERNET ADDRESS 00-50-4C-00-00-00\n" +
                         line('A', first) + "\n" + line('B', second);
  for (const char handle : std::string("CDEFGH"))
    expected += std::string("\nIH") + handle + " AVAILABLE";
  EXPECT_EQ(Data(second, "TH"), expected);  // the same listing from any handle
  EXPECT_EQ(Data(first, "TH"), expected);
  first.Close();
  const auto deadline = Clock::now() + 2s;
  while (Data(second, "TH").find("IHA AVAILABLE") == std::string::npos && Clock::now() < deadline) {
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_NE(Data(second, "TH").find("\nIHA AVAILABLE\n" + line('B', second)), std::string::npos);
  GalilConnection third;  // takes the free handle A
  third.Connect("127.0.0.1", emulator->port(), 1s);
  EXPECT_NE(Data(third, "TH").find("\n" + line('A', third) + "\n" + line('B', second)),
            std::string::npos)
      << Data(third, "TH");
  EXPECT_THROW(third.Command("TH 1", 500ms), GalilCommandRejected);
}

}  // namespace
}  // namespace armguard::drivers
