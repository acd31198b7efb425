// GalilArmDriver against the emulator on loopback (in-process on port 0, or
// the armguard-galil-sim executable as a child process where the test kills
// it). Every run is short and realtime; each fault must end the run within
// a stated time with a clear DriverFault.

#include "armguard/drivers/galil/galil_arm_driver.h"
#include "armguard/systems/framework/configuration_error.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "armguard/drivers/galil/galil_connection.h"
#include "armguard/drivers/galil/galil_emulator.h"
#include "armguard/multibody/arm_model.h"
#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/diagram_builder.h"
#include "armguard/systems/primitives/constant_source.h"
#include "armguard/systems/primitives/recorder.h"
#include "armguard/tests/common/child_emulator.h"
#include "armguard/tests/common/log_lines.h"

namespace {
// Per thread: the emulator's threads allocate freely.
thread_local long t_allocations = 0;
}  // namespace

// Out of line, so that GCC does not pair the malloc and free it would see
// inlined at each call site (-Wmismatched-new-delete).
[[gnu::noinline]] void* operator new(std::size_t size) {
  ++t_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace armguard::drivers {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

using test::LogLines;

// The machine running the tests is shared: a thread may stall for tens of
// milliseconds. The emulator's watchdog timeout and the driver's deadline
// threshold are therefore generous here, except in the tests about them.
GalilEmulatorOptions EmulatorOptions(LogLines* log) {
  GalilEmulatorOptions options;
  options.plant = GalilEmulatedPlant::kAnalytic;  // the Simbody one in one test below
  options.initial_position = {-0.5, 0.4};
  options.controller.watchdog_timeout_ms = 300.0;
  options.log = log->Sink();
  return options;
}

GalilArmDriverOptions DriverOptions(std::uint16_t port, LogLines* log) {
  GalilArmDriverOptions options;
  options.port = port;
  options.initial_position = {-0.5, 0.4};
  const double limit = 2.0 * M_PI / 3.0;  // the paper's limits (50)
  options.position_lower = {-limit, -limit};
  options.position_upper = {limit, limit};
  options.max_speed = {5.0, 5.0};
  options.max_consecutive_deadline_misses = 1000;
  options.log = log->Sink();
  return options;
}

// torque source -> driver -> recorder (every cycle).
struct Rig {
  std::unique_ptr<systems::Diagram> diagram;
  const GalilArmDriver* driver = nullptr;
  const systems::Recorder* recorder = nullptr;
  std::unique_ptr<systems::Simulator> simulator;

  Rig(const GalilArmDriverOptions& options, const Eigen::Vector2d& torque, bool record = true) {
    systems::DiagramBuilder builder;
    auto* source = builder.AddSystem(std::make_unique<systems::ConstantSource>(torque));
    auto* d = builder.AddSystem(std::make_unique<GalilArmDriver>(options));
    builder.Connect(source->get_value_output(), d->get_torque_input_port());
    if (record) {
      systems::RecorderSettings settings;
      settings.period = options.period;
      settings.reserve = 10000;
      auto* r = builder.AddSystem(std::make_unique<systems::Recorder>(4, settings));
      builder.Connect(d->get_state_output_port(), r->get_input_port(0));
      recorder = r;
    }
    diagram = builder.Build("driver_rig");
    driver = d;
    simulator = std::make_unique<systems::Simulator>(*diagram);
    simulator->set_target_realtime_rate(1.0);
  }
  const systems::VectorLog& log() const {
    return recorder->GetLog(diagram->GetSubsystemContext(*recorder, simulator->get_context()));
  }
};

// Runs until `end` and returns the fault (fails the test without one).
DriverFault RunUntilFault(Rig& rig, double end) {
  try {
    rig.simulator->AdvanceTo(end);
  } catch (const DriverFault& fault) {
    return fault;
  }
  ADD_FAILURE() << "the run ended without a fault";
  return DriverFault(DriverFaultKind::kInput, 0.0, false, "none");
}

std::string Ask(std::uint16_t port, const std::string& command) {
  GalilConnection c;
  c.Connect("127.0.0.1", port, 1s);
  return std::string(c.Command(command, 500ms).data);
}

TEST(GalilArmDriver, StartUpAndShutdownSequences) {
  LogLines emulator_log, driver_log;
  GalilEmulator emulator(EmulatorOptions(&emulator_log));
  emulator.Start();
  GalilArmDriver driver(DriverOptions(emulator.port(), &driver_log));
  driver.StartUp();
  EXPECT_TRUE(driver.started());
  EXPECT_EQ(driver.controller_identity(), "DMC4020 Rev 1.2h (armguard emulator)");
  // The sequence, in order.
  const std::vector<std::string> steps = {
      "connected to 127.0.0.1:",
      "TCP_NODELAY on",
      "identifies as 'DMC4020",
      "Ethernet handles (TH): this driver on IHA, no other client",
      "servo period TM 1000 us",
      "motors off: MO",
      "zero command: OF 0.0000,0.0000",
      "proportional gain to zero: KP 0.0000,0.0000",
      "integral gain to zero: KI",
      "derivative gain to zero: KD",
      "off-on-error off (no position loop): OE 0,0",
      "torque (voltage) limits: TL 9.9980,9.9980",
      "heartbeat watchdog present: timeout 300 ms",
      "reset the heartbeat: HB=0",
      "start-up: at rest: q' = (0, 0) rad/s from the positions over",
      "not checked against the start pose: DP defines them",
      "define positions from the initial pose: DP -12732,10186",
      "start-up: q = (-0.49998",
      "servo on: SH AB",
      "arm the heartbeat: HB=1",
      "start-up: done"};
  const auto lines = driver.log_lines();
  std::string all;
  for (const auto& line : lines) all += line + "\n";
  std::size_t at = 0;
  for (const std::string& step : steps) {
    while (at < lines.size() && lines[at].find(step) == std::string::npos) ++at;
    ASSERT_LT(at, lines.size()) << "missing or out of order: " << step << "\nlog:\n" << all;
  }
  // What the controller holds now.
  EXPECT_EQ(Ask(emulator.port(), "KP ?,?"), "0.0000,0.0000");
  EXPECT_EQ(Ask(emulator.port(), "KI ?,?"), "0.0000,0.0000");
  EXPECT_EQ(Ask(emulator.port(), "KD ?,?"), "0.0000,0.0000");
  EXPECT_EQ(Ask(emulator.port(), "OE ?,?"), "0,0");
  EXPECT_EQ(Ask(emulator.port(), "TP"), "-12732,10186");
  EXPECT_FALSE(emulator.motor_off(0));
  EXPECT_FALSE(emulator.motor_off(1));
  EXPECT_EQ(emulator.servo_on_commands(), 1);

  EXPECT_TRUE(driver.Shutdown());
  EXPECT_TRUE(emulator.motor_off(0));
  EXPECT_TRUE(emulator.motor_off(1));
  EXPECT_EQ(Ask(emulator.port(), "OF ?,?"), "0.0000,0.0000");
  const auto after = driver.log_lines();
  EXPECT_NE(after[after.size() - 3].find("shutdown: zero command: OF 0,0"), std::string::npos);
  EXPECT_NE(after[after.size() - 2].find("shutdown: motors off: MO"), std::string::npos);
  EXPECT_NE(after.back().find("shutdown: connection closed"), std::string::npos);
}

// q(t) under constant torque from rest, RK4 on the closed-form model.
std::array<double, 4> Integrate(const multibody::ArmParameters& arm, std::array<double, 4> x,
                                const multibody::Vec2<double>& tau, double duration) {
  const auto model = multibody::MakeArmModel(arm, arm.payload);
  const int steps = 4000;
  const double h = duration / steps;
  auto f = [&](const std::array<double, 4>& s) {
    const auto a = multibody::ForwardDynamics(model, {s[0], s[1]}, {s[2], s[3]}, tau);
    return std::array<double, 4>{s[2], s[3], a[0], a[1]};
  };
  auto add = [](const std::array<double, 4>& a, const std::array<double, 4>& b, double k) {
    return std::array<double, 4>{a[0] + k * b[0], a[1] + k * b[1], a[2] + k * b[2],
                                 a[3] + k * b[3]};
  };
  for (int i = 0; i < steps; ++i) {
    const auto k1 = f(x), k2 = f(add(x, k1, h / 2)), k3 = f(add(x, k2, h / 2)),
               k4 = f(add(x, k3, h));
    for (int j = 0; j < 4; ++j) x[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
  }
  return x;
}

TEST(GalilArmDriver, TorqueCommandsProduceTheExpectedMotion) {
  for (const GalilEmulatedPlant plant :
       {GalilEmulatedPlant::kAnalytic, GalilEmulatedPlant::kSimbody}) {
    SCOPED_TRACE(plant == GalilEmulatedPlant::kSimbody ? "simbody" : "analytic");
    LogLines emulator_log, driver_log;
    GalilEmulatorOptions emulator_options = EmulatorOptions(&emulator_log);
    emulator_options.plant = plant;
    GalilEmulator emulator(emulator_options);
    emulator.Start();
    const double options_counts_per_radian = emulator_options.axes[0].counts_per_radian;
    const Eigen::Vector2d torque(0.15, 0.02);
    Rig rig(DriverOptions(emulator.port(), &driver_log), torque);
    rig.driver->StartUp();
    // The arm is at rest and unforced until the first cycle, right after
    // this: the torque acts from te0 + d in the emulator's clock, d about a
    // round trip and a servo tick. (The emulator's clock, not the wall's: on
    // a loaded machine its simulation may fall behind realtime.)
    double te0 = 0.0;
    const auto x0 = emulator.arm_state(&te0);
    rig.simulator->AdvanceTo(0.5);
    double te1 = 0.0;
    const auto truth = emulator.arm_state(&te1);
    const auto stats = rig.driver->statistics();
    EXPECT_TRUE(rig.driver->Shutdown());

    // Physics: with q - q0 ~ t^2 and v ~ t, an onset offset d shifts them
    // by about 2 d / T and d / T; under 2 % for d < 4 ms over T > 0.4 s.
    ASSERT_GT(te1 - te0, 0.4);
    const auto expected = Integrate(emulator_options.arm, {x0[0], x0[1], x0[2], x0[3]},
                                    {torque[0], torque[1]}, te1 - te0);
    for (int j = 0; j < 2; ++j) {
      const double expected_moved = expected[j] - x0[j];
      EXPECT_GT(std::abs(expected_moved), 0.1) << "joint " << j;
      EXPECT_NEAR(truth[j] - x0[j], expected_moved, 0.02 * std::abs(expected_moved))
          << "joint " << j;
      EXPECT_NEAR(truth[2 + j], expected[2 + j], 0.02 * std::abs(expected[2 + j])) << "joint " << j;
    }
    // Measurement: the driver's last state against the arm's. The arm moves
    // on between the two (by v dt, dt from the controller's own clock: TIME
    // counts ticks from 1 at t = 0); the position then agrees to a count,
    // and the velocity, differentiated over one or two servo ticks, to one
    // count per tick (0.04 rad/s) plus the change of v over dt.
    const systems::VectorLog& log = rig.log();
    ASSERT_GT(log.num_samples(), 400);
    const int last = log.num_samples() - 1;
    const double tick = 1e-3 * 1000.0 / 1024.0;
    const double dt = te1 - (rig.driver->last_measurement_time() - tick);
    EXPECT_GE(dt, -1e-9);
    for (int j = 0; j < 2; ++j) {
      const double count = 1.0 / options_counts_per_radian;
      EXPECT_NEAR(log.value(last, j) + truth[2 + j] * dt, truth[j],
                  2 * count + 0.5 * 10.0 * dt * dt)
          << "joint " << j;
      EXPECT_NEAR(log.value(last, 2 + j), truth[2 + j], 0.05 + 10.0 * dt) << "joint " << j;
    }
    EXPECT_EQ(stats.cycles + 1, log.num_samples());  // the recorder also logs t = 0
    EXPECT_LE(stats.latency_median_us, stats.latency_p99_us);
    EXPECT_LE(stats.latency_p99_us, stats.latency_max_us);
    EXPECT_GT(stats.heartbeats, 40);
    EXPECT_EQ(emulator.watchdog_trips(), 0);
    EXPECT_TRUE(emulator.motor_off(0));  // shut down
    std::cout << "[ stats    ] " << stats.Summary() << "; emulator realtime rate "
              << emulator.achieved_realtime_rate() << "\n";
  }
}

TEST(GalilArmDriver, CycleDoesNotAllocate) {
  LogLines emulator_log, driver_log;
  GalilEmulator emulator(EmulatorOptions(&emulator_log));
  emulator.Start();
  // No recorder: this is about the driver's cycle (and the Simulator).
  Rig rig(DriverOptions(emulator.port(), &driver_log), Eigen::Vector2d(0.05, 0.0), false);
  rig.simulator->AdvanceTo(0.05);  // start-up and the first cycles
  const long before = t_allocations;
  const long cycles_before = rig.driver->statistics().cycles;
  rig.simulator->AdvanceTo(0.25);
  const long allocations = t_allocations - before;
  const long cycles = rig.driver->statistics().cycles - cycles_before;
  EXPECT_GT(cycles, 150);
  EXPECT_EQ(allocations, 0) << "over " << cycles << " cycles";
  rig.driver->Shutdown();
}

TEST(GalilArmDriver, RefusedConnectionFailsStartUp) {
  LogLines emulator_log, driver_log;
  GalilEmulatorOptions options = EmulatorOptions(&emulator_log);
  options.refuse_connections = true;
  GalilEmulator emulator(options);
  emulator.Start();
  Rig rig(DriverOptions(emulator.port(), &driver_log), Eigen::Vector2d::Zero());
  const auto start = Clock::now();
  const DriverFault fault = RunUntilFault(rig, 0.1);
  EXPECT_LT(Clock::now() - start, 500ms);
  EXPECT_EQ(fault.kind(), DriverFaultKind::kConnection);
  EXPECT_FALSE(fault.motors_off_confirmed());
  EXPECT_NE(std::string(fault.what()).find("start-up failed at 'connect'"), std::string::npos)
      << fault.what();
  EXPECT_NE(std::string(fault.what()).find("refused"), std::string::npos) << fault.what();
}

TEST(GalilArmDriver, StartUpChecksTheController) {
  {
    SCOPED_TRACE("no watchdog program");
    LogLines emulator_log, driver_log;
    GalilEmulatorOptions options = EmulatorOptions(&emulator_log);
    options.controller.watchdog = false;
    GalilEmulator emulator(options);
    emulator.Start();
    GalilArmDriver driver(DriverOptions(emulator.port(), &driver_log));
    try {
      driver.StartUp();
      FAIL() << "no fault";
    } catch (const DriverFault& fault) {
      EXPECT_EQ(fault.kind(), DriverFaultKind::kStartUp);
      EXPECT_TRUE(fault.motors_off_confirmed());
      EXPECT_NE(std::string(fault.what()).find("runs no heartbeat watchdog"), std::string::npos)
          << fault.what();
    }
    EXPECT_TRUE(emulator.motor_off(0));
  }
  {
    SCOPED_TRACE("heartbeat too slow for the watchdog");
    LogLines emulator_log, driver_log;
    GalilEmulator emulator(EmulatorOptions(&emulator_log));
    emulator.Start();
    GalilArmDriverOptions options = DriverOptions(emulator.port(), &driver_log);
    options.heartbeat_every = 200;  // 200 ms against a 300 ms timeout
    GalilArmDriver driver(options);
    EXPECT_THROW(driver.StartUp(), DriverFault);
  }
  {
    SCOPED_TRACE("another controller model");
    LogLines emulator_log, driver_log;
    GalilEmulator emulator(EmulatorOptions(&emulator_log));
    emulator.Start();
    GalilArmDriverOptions options = DriverOptions(emulator.port(), &driver_log);
    options.expected_model_prefix = "DMC18";
    GalilArmDriver driver(options);
    try {
      driver.StartUp();
      FAIL() << "no fault";
    } catch (const DriverFault& fault) {
      EXPECT_EQ(fault.kind(), DriverFaultKind::kStartUp);
      EXPECT_NE(std::string(fault.what()).find("expected a model starting with 'DMC18'"),
                std::string::npos);
    }
  }
}

// ---- start-up refuses what it cannot make safe ----------------------------------

// StartUp() must throw a start-up DriverFault whose message holds every one
// of `texts`, with the motors commanded off; returns the message.
std::string ExpectRefused(const GalilArmDriver& driver, const std::vector<std::string>& texts) {
  try {
    driver.StartUp();
  } catch (const DriverFault& fault) {
    EXPECT_EQ(fault.kind(), DriverFaultKind::kStartUp) << fault.what();
    EXPECT_TRUE(fault.motors_off_confirmed()) << fault.what();
    EXPECT_TRUE(std::isnan(fault.time()));
    for (const std::string& text : texts) {
      EXPECT_NE(std::string(fault.what()).find(text), std::string::npos)
          << "missing: " << text << "\nin: " << fault.what();
    }
    return fault.what();
  }
  ADD_FAILURE() << "start-up was not refused";
  return std::string();
}

// The number right after `label` in `text` (NaN when absent).
double NumberAfter(const std::string& text, const std::string& label) {
  const auto at = text.find(label);
  if (at == std::string::npos) return std::numeric_limits<double>::quiet_NaN();
  return std::stod(text.substr(at + label.size()));
}

// The emulator's own record after a refusal: both motors off, and no SH
// beyond the `servo_on_before` the test itself sent.
void ExpectMotorsLeftOff(const GalilEmulator& emulator, long servo_on_before) {
  EXPECT_TRUE(emulator.motor_off(0));
  EXPECT_TRUE(emulator.motor_off(1));
  EXPECT_EQ(emulator.servo_on_commands(), servo_on_before) << "SH was sent";
}

TEST(GalilArmDriverStartUp, RefusesAnArmMovingWithTheMotorsOff) {
  LogLines emulator_log, driver_log;
  GalilEmulatorOptions options = EmulatorOptions(&emulator_log);
  options.initial_velocity = {1.0, -0.4};  // coasting (horizontal arm, motors off)
  GalilEmulator emulator(options);
  emulator.Start();
  GalilArmDriver driver(DriverOptions(emulator.port(), &driver_log));
  const std::string what =
      ExpectRefused(driver, {"the arm is moving with the motors off: joint 1 at q' = ",
                             "ms of the controller's clock; TV ",
                             "accepted: at most start_speed_limit = 0.02 rad/s on every joint"});
  // What the driver measured is what the emulated arm does (its own state).
  const double measured = NumberAfter(what, "joint 1 at q' = ");
  const auto arm = emulator.arm_state();
  EXPECT_NEAR(measured, arm[2], 0.05 * std::abs(arm[2])) << what;
  ExpectMotorsLeftOff(emulator, 0);
  EXPECT_FALSE(driver.started());
}

TEST(GalilArmDriverStartUp, RefusesAnArmASecondClientSetMoving) {
  // Another program drives the arm with OF, then leaves it coasting: TV
  // still reads what the 0.25 s average lags behind; the two position reads
  // over the controller's clock see the motion as it is.
  LogLines emulator_log, driver_log;
  GalilEmulator emulator(EmulatorOptions(&emulator_log));
  emulator.Start();
  {
    GalilConnection other;
    other.Connect("127.0.0.1", emulator.port(), 1s);
    for (const char* command : {"KP 0,0", "KI 0,0", "KD 0,0", "OF 1.5,0", "SH AB"}) {
      other.CommandAccepted(command, 500ms);
    }
    std::this_thread::sleep_for(400ms);
    other.CommandAccepted("MO", 500ms);
  }
  std::this_thread::sleep_for(50ms);  // the other client has left
  GalilArmDriver driver(DriverOptions(emulator.port(), &driver_log));
  const std::string what =
      ExpectRefused(driver, {"the arm is moving with the motors off: joint ",
                             "accepted: at most start_speed_limit = 0.02 rad/s"});
  EXPECT_TRUE(driver_log.Contains("no other client")) << what;
  ExpectMotorsLeftOff(emulator, 1);  // the other client's SH only
}

TEST(GalilArmDriverStartUp, RefusesWhileAnotherClientIsConnected) {
  LogLines emulator_log, driver_log;
  GalilEmulator emulator(EmulatorOptions(&emulator_log));
  emulator.Start();
  GalilConnection other;  // e.g. a terminal left open
  other.Connect("127.0.0.1", emulator.port(), 1s);
  other.Command("MG TIME", 500ms);
  const std::string others_line = "IHA TCP PORT " + std::to_string(emulator.port()) +
                                  " TO IP ADDRESS 127,0,0,1 PORT " +
                                  std::to_string(other.local_port());
  GalilArmDriver driver(DriverOptions(emulator.port(), &driver_log));
  ExpectRefused(driver, {"another client is connected to the controller: TH lists " + others_line +
                             " besides this driver's IHB TCP PORT ",
                         "accepted: no Ethernet handle in use but this driver's"});
  ExpectMotorsLeftOff(emulator, 0);
  EXPECT_TRUE(other.is_open());  // refused without touching the other client's link

  // Without the other client, the same start-up goes through.
  other.Close();
  std::this_thread::sleep_for(50ms);
  LogLines second_log;
  GalilArmDriver second(DriverOptions(emulator.port(), &second_log));
  second.StartUp();
  EXPECT_TRUE(second_log.Contains("Ethernet handles (TH): this driver on IHA, no other client"));
  EXPECT_EQ(emulator.servo_on_commands(), 1);
  EXPECT_TRUE(second.Shutdown());
}

TEST(GalilArmDriverStartUp, RefusesEncodersThatDisagreeWithTheStartPose) {
  LogLines emulator_log, driver_log;
  GalilEmulator emulator(EmulatorOptions(&emulator_log));  // the arm at (-0.5, 0.4), counts 0
  emulator.Start();
  {
    SCOPED_TRACE("define_positions off: the counts are the pose");
    GalilArmDriverOptions options = DriverOptions(emulator.port(), &driver_log);
    options.define_positions = false;
    GalilArmDriver driver(options);
    ExpectRefused(driver, {"the encoders disagree with the start pose: joint 1 reads q = 0 rad, "
                           "initial_position[0] = -0.5 rad, off by 0.5 rad; accepted: at most "
                           "start_pose_tolerance = 0.01 rad (checked because define_positions "
                           "is off: the counts are the pose)"});
    ExpectMotorsLeftOff(emulator, 0);
  }
  {
    SCOPED_TRACE("absolute encoders that read the pose");
    LogLines log;
    GalilArmDriverOptions options = DriverOptions(emulator.port(), &log);
    options.define_positions = false;
    options.axes[0].position_offset = -0.5;  // count 0 is the arm's angle
    options.axes[1].position_offset = 0.4;
    GalilArmDriver driver(options);
    driver.StartUp();
    EXPECT_TRUE(log.Contains("the encoders read q = (-0.5, 0.4) rad"));
    EXPECT_FALSE(log.Contains("define positions"));
    EXPECT_TRUE(driver.Shutdown());
  }
  {
    SCOPED_TRACE("required before DP: encoders never referenced");
    LogLines log;
    GalilArmDriverOptions options = DriverOptions(emulator.port(), &log);
    options.start_pose_check = GalilStartPoseCheck::kRequired;
    GalilArmDriver driver(options);
    ExpectRefused(driver, {"joint 1 reads q = 0 rad", "start_pose_check is 'required'"});
    EXPECT_EQ(emulator.servo_on_commands(), 1);  // the absolute-encoder run's only
  }
  {
    SCOPED_TRACE("required before DP: referenced by an earlier run's DP");
    LogLines first_log, log;
    GalilArmDriver first(DriverOptions(emulator.port(), &first_log));  // DP to the pose
    first.StartUp();
    EXPECT_TRUE(first.Shutdown());
    GalilArmDriverOptions options = DriverOptions(emulator.port(), &log);
    options.start_pose_check = GalilStartPoseCheck::kRequired;
    GalilArmDriver driver(options);
    driver.StartUp();
    EXPECT_TRUE(log.Contains("start-up: the encoders read q = (-0.49998"));
    EXPECT_TRUE(driver.Shutdown());
  }
}

TEST(GalilArmDriverStartUp, ChecksCanBeTurnedOff) {
  LogLines emulator_log, driver_log;
  GalilEmulator emulator(EmulatorOptions(&emulator_log));
  emulator.Start();
  GalilConnection other;
  other.Connect("127.0.0.1", emulator.port(), 1s);
  GalilArmDriverOptions options = DriverOptions(emulator.port(), &driver_log);
  options.require_sole_client = false;
  options.define_positions = false;
  options.start_pose_check = GalilStartPoseCheck::kOff;
  GalilArmDriver driver(options);
  driver.StartUp();
  EXPECT_TRUE(driver_log.Contains("other clients on the controller are not checked"));
  EXPECT_TRUE(driver_log.Contains("not checked against the start pose (start_pose_check off)"));
  EXPECT_TRUE(driver.Shutdown());
}

using test::ChildEmulator;

TEST(GalilArmDriver, EmulatorKilledMidRun) {
  ChildEmulator child({"--port", "0", "--plant", "analytic", "--q0", "-0.5,0.4"});
  ASSERT_GT(child.port(), 0);
  LogLines driver_log;
  Rig rig(DriverOptions(child.port(), &driver_log), Eigen::Vector2d(0.05, 0.0));
  rig.simulator->AdvanceTo(0.2);
  const long samples = rig.log().num_samples();
  std::thread killer([&] {
    std::this_thread::sleep_for(100ms);
    child.Kill();
  });
  const auto start = Clock::now();
  const DriverFault fault = RunUntilFault(rig, 2.0);
  const auto ended = Clock::now() - start;
  killer.join();
  // Killed after 100 ms: the next command fails on the closed connection
  // at once, or times out (cycle_timeout = 10 ms) when the process takes
  // longer than that to exit and close its sockets (under AddressSanitizer
  // it unmaps its shadow memory first). Either is the right fault.
  EXPECT_GT(ended, 90ms);
  EXPECT_LT(ended, 100ms + 10ms + 50ms);
  EXPECT_TRUE(fault.kind() == DriverFaultKind::kConnection ||
              fault.kind() == DriverFaultKind::kTimeout)
      << fault.what();
  EXPECT_FALSE(fault.motors_off_confirmed());
  EXPECT_NE(std::string(fault.what())
                .find("the controller's brake program brakes the arm to "
                      "rest and then turns them off"),
            std::string::npos)
      << fault.what();
  // The log up to the fault is kept.
  EXPECT_GT(rig.log().num_samples(), samples + 50);
  EXPECT_TRUE(driver_log.Contains(std::string("FAULT (") + ToString(fault.kind()) + ")"));
}

// Late replies are survived (each such cycle keeps the last measurement);
// more than max_failed_cycles in a row are a fault survived so that the run
// can stop the arm, after which the commands wait up to stop_cycle_timeout;
// when even that does not help, the run ends.
TEST(GalilArmDriver, RepliesDelayedPastTheTimeout) {
  LogLines emulator_log, driver_log;
  GalilEmulatorOptions options = EmulatorOptions(&emulator_log);
  options.reply_latency = 80ms;
  options.latency_after_commands = 200;  // start-up and about 60 cycles first
  GalilEmulator emulator(options);
  emulator.Start();
  GalilArmDriverOptions driver_options = DriverOptions(emulator.port(), &driver_log);
  Rig rig(driver_options, Eigen::Vector2d(0.05, 0.0));
  const auto start = Clock::now();
  const DriverFault fault = RunUntilFault(rig, 2.0);
  const auto ended = Clock::now() - start;
  ASSERT_TRUE(rig.driver->has_pending_fault());
  EXPECT_EQ(rig.driver->pending_fault_kind(), DriverFaultKind::kTimeout);
  EXPECT_NE(rig.driver->pending_fault().find("6 cycles in a row without a reply in time"),
            std::string::npos)
      << rig.driver->pending_fault();
  EXPECT_EQ(fault.kind(), DriverFaultKind::kTimeout) << fault.what();
  EXPECT_NE(std::string(fault.what()).find("6 failed cycles in a row"), std::string::npos)
      << fault.what();
  // 6 x 10 ms, then 6 x 50 ms, then the OF 0 and MO attempts (200 ms each),
  // which a link this slow (its queue of late replies grows) may not
  // confirm: then the controller's watchdog acts once the heartbeat stops.
  EXPECT_LT(ended, 1500ms);
  const auto silent_from = Clock::now();
  while (!(emulator.motor_off(0) && emulator.motor_off(1)) && Clock::now() - silent_from < 3s) {
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_TRUE(emulator.motor_off(0));
  EXPECT_TRUE(emulator.motor_off(1));
  EXPECT_GE(rig.driver->statistics().failed_cycles, 12);
  EXPECT_GT(rig.log().num_samples(), 50);
}

TEST(GalilArmDriver, GarbageRepliesAndDroppedConnections) {
  for (const bool garbage : {true, false}) {
    SCOPED_TRACE(garbage ? "garbage" : "dropped");
    LogLines emulator_log, driver_log;
    GalilEmulatorOptions options = EmulatorOptions(&emulator_log);
    options.controller.watchdog_timeout_ms = 100.0;
    (garbage ? options.garbage_after_commands : options.drop_after_commands) = 150;
    GalilEmulator emulator(options);
    emulator.Start();
    Rig rig(DriverOptions(emulator.port(), &driver_log), Eigen::Vector2d(0.05, 0.0));
    const auto start = Clock::now();
    const DriverFault fault = RunUntilFault(rig, 2.0);
    EXPECT_EQ(fault.kind(), garbage ? DriverFaultKind::kProtocol : DriverFaultKind::kConnection)
        << fault.what();
    if (garbage) {
      // The first garbage reply is survived (a fault to stop on), each cycle
      // after it resynchronizes in vain: 5 x 50 ms, then the OF 0 and MO
      // attempts (200 ms each).
      EXPECT_TRUE(rig.driver->has_pending_fault());
      EXPECT_NE(rig.driver->pending_fault().find("malformed reply"), std::string::npos)
          << rig.driver->pending_fault();
      EXPECT_NE(std::string(fault.what()).find("6 failed cycles in a row"), std::string::npos)
          << fault.what();
      EXPECT_LT(Clock::now() - start, 1500ms);
    } else {
      EXPECT_LT(Clock::now() - start, 500ms);
    }
    // The link was closed on the fault: the controller's watchdog turns the
    // motors off after its 100 ms.
    EXPECT_FALSE(fault.motors_off_confirmed());
    const auto silent_from = Clock::now();
    while (!emulator.motor_off(0) && Clock::now() - silent_from < 1s) {
      std::this_thread::sleep_for(1ms);
    }
    EXPECT_TRUE(emulator.motor_off(0));
    // About the 100 ms timeout in wall time (the emulator's clock may lag
    // and catch up on a loaded machine); its own log says how long exactly.
    // With garbage, no heartbeat got through the failing cycles either: the
    // watchdog may have acted before the driver gave up.
    if (!garbage) {
      EXPECT_GE(Clock::now() - silent_from, 50ms);
    }
    std::this_thread::sleep_for(30ms);  // the emulator logs every 10 ms of its time
    EXPECT_TRUE(emulator_log.Contains("watchdog: heartbeat HB unchanged for 10"));
    EXPECT_EQ(emulator.watchdog_trips(), 1);
  }
}

TEST(GalilArmDriver, HostSilentTheWatchdogTurnsTheMotorsOff) {
  LogLines emulator_log, driver_log;
  GalilEmulatorOptions options = EmulatorOptions(&emulator_log);
  options.controller.watchdog_timeout_ms = 100.0;
  GalilEmulator emulator(options);
  emulator.Start();
  Rig rig(DriverOptions(emulator.port(), &driver_log), Eigen::Vector2d(0.05, 0.0));
  rig.simulator->AdvanceTo(0.1);
  EXPECT_FALSE(emulator.motor_off(0));
  // The host stalls (no cycles) for longer than the 100 ms timeout: the
  // controller's program brakes the arm to rest, holds it 100 ms, then MO.
  const auto stalled = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(300ms);
  while (!emulator.motor_off(0) && std::chrono::steady_clock::now() - stalled < 3s) {
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_TRUE(emulator.motor_off(0));
  EXPECT_TRUE(emulator.motor_off(1));
  EXPECT_EQ(emulator.watchdog_trips(), 1);
  // When it comes back, the first cycle sees the motors off and stops.
  const DriverFault fault = RunUntilFault(rig, 1.0);
  EXPECT_EQ(fault.kind(), DriverFaultKind::kMotorOff);
  EXPECT_NE(std::string(fault.what()).find("turned motor A (joint 1) off by itself"),
            std::string::npos)
      << fault.what();
  EXPECT_TRUE(fault.motors_off_confirmed());
}

TEST(GalilArmDriver, StateOutsideTheJointLimitsIsAFault) {
  LogLines emulator_log, driver_log;
  GalilEmulator emulator(EmulatorOptions(&emulator_log));
  emulator.Start();
  GalilArmDriverOptions options = DriverOptions(emulator.port(), &driver_log);
  options.position_upper[0] = -0.45;  // 50 mrad ahead of joint 1
  Rig rig(options, Eigen::Vector2d(1.0, 0.0));
  const DriverFault fault = RunUntilFault(rig, 2.0);
  EXPECT_EQ(fault.kind(), DriverFaultKind::kLimits);
  EXPECT_NE(std::string(fault.what()).find("joint 1 measured at q = "), std::string::npos)
      << fault.what();
  EXPECT_TRUE(fault.motors_off_confirmed());
  EXPECT_TRUE(emulator.motor_off(0));
  // The recorded state reached the limit just before the fault.
  const auto& log = rig.log();
  EXPECT_GT(log.value(log.num_samples() - 1, 0), -0.46);
}

// Too many late cycles in a row, with the controller's brake program
// loaded: a host that cannot keep its period cannot keep its own stop, so
// the driver hands the stop to the controller (BRK=1) and the run ends.
TEST(GalilArmDriver, TooManyMissedDeadlinesHandTheStopToTheControllersBrake) {
  LogLines emulator_log, driver_log;
  GalilEmulatorOptions options = EmulatorOptions(&emulator_log);
  options.reply_latency = 2ms;  // every reply: a cycle takes about 4 ms of a 1 ms period
  GalilEmulator emulator(options);
  emulator.Start();
  GalilArmDriverOptions driver_options = DriverOptions(emulator.port(), &driver_log);
  driver_options.max_consecutive_deadline_misses = 10;  // the default
  Rig rig(driver_options, Eigen::Vector2d::Zero());
  const DriverFault fault = RunUntilFault(rig, 0.2);
  EXPECT_EQ(fault.kind(), DriverFaultKind::kDeadlines);
  EXPECT_NE(std::string(fault.what()).find("11 cycles in a row ended after their deadline"),
            std::string::npos)
      << fault.what();
  EXPECT_TRUE(fault.motors_off_confirmed());
  EXPECT_TRUE(driver_log.Contains("handed to the controller's brake program (BRK=1)"));
  ASSERT_EQ(emulator.brakes().size(), 1u);
  EXPECT_TRUE(emulator.brakes()[0].requested);
  EXPECT_TRUE(emulator.motor_off(0) && emulator.motor_off(1));
}

// A raised late-cycle tolerance does not let the schedule slip without
// bound: each cycle about 4 ms for a 1 ms period, the loop falls behind by
// about 3 ms a cycle and is past max_lateness within 0.05 s of schedule.
TEST(GalilArmDriver, ALoopFallingBehindItsScheduleIsADeadlineFaultHoweverManyLateCyclesAreAllowed) {
  LogLines emulator_log, driver_log;
  GalilEmulatorOptions options = EmulatorOptions(&emulator_log);
  options.reply_latency = 2ms;
  GalilEmulator emulator(options);
  emulator.Start();
  GalilArmDriverOptions driver_options = DriverOptions(emulator.port(), &driver_log);
  driver_options.max_consecutive_deadline_misses = 1000000;
  driver_options.max_lateness = 100ms;
  Rig rig(driver_options, Eigen::Vector2d::Zero());
  const DriverFault fault = RunUntilFault(rig, 1.0);
  EXPECT_EQ(fault.kind(), DriverFaultKind::kDeadlines);
  EXPECT_NE(std::string(fault.what()).find("ms behind its schedule (at most 100 ms allowed)"),
            std::string::npos)
      << fault.what();
  EXPECT_LT(fault.time(), 0.2);
  EXPECT_TRUE(fault.motors_off_confirmed());
  ASSERT_EQ(emulator.brakes().size(), 1u);
  EXPECT_TRUE(emulator.brakes()[0].requested);
}

// Without the brake program the deadline fault is survived: it is reported
// for the run to stop the arm, and the cycles go on, late.
TEST(GalilArmDriver, TooManyMissedDeadlinesWithoutTheBrakeProgramIsAFaultToStopOn) {
  LogLines emulator_log, driver_log;
  GalilEmulatorOptions options = EmulatorOptions(&emulator_log);
  options.reply_latency = 2ms;
  options.controller.watchdog = false;  // no watchdog, no brake program
  GalilEmulator emulator(options);
  emulator.Start();
  GalilArmDriverOptions driver_options = DriverOptions(emulator.port(), &driver_log);
  driver_options.max_consecutive_deadline_misses = 10;
  driver_options.require_watchdog = false;
  Rig rig(driver_options, Eigen::Vector2d::Zero());
  rig.simulator->AdvanceTo(0.2);
  ASSERT_TRUE(rig.driver->has_pending_fault());
  EXPECT_EQ(rig.driver->pending_fault_kind(), DriverFaultKind::kDeadlines);
  EXPECT_NE(rig.driver->pending_fault().find("11 cycles in a row ended after their deadline"),
            std::string::npos)
      << rig.driver->pending_fault();
  const auto stats = rig.driver->statistics();
  EXPECT_GE(stats.max_consecutive_misses, 11);
  EXPECT_GE(stats.cycles, 200);  // every cycle ran, late
  EXPECT_EQ(stats.failed_cycles, 0);
  EXPECT_TRUE(driver_log.Contains("FAULT survived (deadlines"));
  EXPECT_TRUE(emulator.brakes().empty());
  EXPECT_TRUE(rig.driver->Shutdown());
  EXPECT_TRUE(emulator.motor_off(0));
}

TEST(GalilArmDriver, NonFiniteTorqueIsAFault) {
  LogLines emulator_log, driver_log;
  GalilEmulator emulator(EmulatorOptions(&emulator_log));
  emulator.Start();
  Rig rig(DriverOptions(emulator.port(), &driver_log),
          Eigen::Vector2d(std::numeric_limits<double>::quiet_NaN(), 0.0));
  const DriverFault fault = RunUntilFault(rig, 0.1);
  EXPECT_EQ(fault.kind(), DriverFaultKind::kInput);
  EXPECT_TRUE(fault.motors_off_confirmed());
  EXPECT_TRUE(emulator.motor_off(0));
}

TEST(GalilArmDriver, ValidatesOptions) {
  GalilArmDriverOptions options;
  options.axes[1].axis = 'A';
  EXPECT_THROW(GalilArmDriver{options}, std::invalid_argument);
  options = {};
  options.period = 0.0;
  EXPECT_THROW(GalilArmDriver{options}, std::invalid_argument);
  options = {};
  options.heartbeat_variable = "hb";
  EXPECT_THROW(GalilArmDriver{options}, std::invalid_argument);
  options = {};
  options.position_upper = {-1.0, 1.0};  // initial position 0 outside
  EXPECT_THROW(GalilArmDriver{options}, std::invalid_argument);
  // The speed check must resolve its limit: one count over 1 ms of the
  // default encoders is 0.039 rad/s.
  options = {};
  options.start_speed_interval = 0.001;
  try {
    GalilArmDriver driver(options);
    ADD_FAILURE() << "accepted";
  } catch (const systems::ConfigurationError& e) {
    EXPECT_EQ(e.field(), "start_speed_interval");
    EXPECT_EQ(e.value(), "0.001");
    EXPECT_NE(e.accepted().find("one encoder count of joint 1 over it is 0.0392699 rad/s"),
              std::string::npos)
        << e.what();
  }
  options = {};
  options.start_speed_limit = 0.0;
  EXPECT_THROW(GalilArmDriver{options}, std::invalid_argument);
  options = {};
  options.start_pose_tolerance = 1e-6;  // below one count (39 urad)
  EXPECT_THROW(GalilArmDriver{options}, std::invalid_argument);
}

}  // namespace
}  // namespace armguard::drivers
