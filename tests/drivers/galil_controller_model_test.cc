// The emulated controller's command interpreter, servo loop and watchdog
// (drivers/galil/galil_controller_model.h).

#include "armguard/drivers/galil/galil_controller_model.h"
#include "armguard/tests/common/arm_rk4.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "armguard/drivers/galil/galil_axis_scaling.h"
#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/arm_presets.h"

namespace armguard::drivers {
namespace {

using Counts = std::array<long long, GalilControllerModel::kMaxAxes>;

std::string Send(GalilControllerModel& model, std::string_view line) {
  std::string reply;
  model.ExecuteLine(line, &reply);
  return reply;
}

// The TC1 answer after a rejected line.
std::string Why(GalilControllerModel& model) { return Send(model, "TC1"); }

TEST(GalilControllerModel, IdentifiesItself) {
  GalilControllerModel model;
  EXPECT_EQ(Send(model, "\x12\x16"), "DMC4020 Rev 1.2h (armguard emulator)\r\n:");
}

TEST(GalilControllerModel, RejectsUnknownCommandsWithTc1Codes) {
  GalilControllerModel model;
  EXPECT_EQ(Send(model, "XYZZY"), "?");
  EXPECT_EQ(Why(model), "1 Unrecognized command\r\n:");
  EXPECT_EQ(Send(model, "sh"), "?");  // upper case only
  EXPECT_EQ(Why(model), "1 Unrecognized command\r\n:");
  EXPECT_EQ(Send(model, "OF 10"), "?");
  EXPECT_EQ(Why(model), "6 Number out of range\r\n:");
  EXPECT_EQ(Send(model, "OF abc"), "?");
  EXPECT_EQ(Why(model), "4 Operand error\r\n:");
  EXPECT_EQ(Send(model, "OF 1,2,3"), "?");  // more fields than axes
  EXPECT_EQ(Why(model), "4 Operand error\r\n:");
  EXPECT_EQ(Send(model, "SH C"), "?");  // no such axis on a 2-axis controller
  EXPECT_EQ(Why(model), "4 Operand error\r\n:");
  EXPECT_EQ(Send(model, "TC0"), "4\r\n:");
  EXPECT_EQ(model.last_error_code(), 4);
}

TEST(GalilControllerModel, AxisSettersAndInterrogation) {
  GalilControllerModel model;
  EXPECT_EQ(Send(model, "KP ?,?"), "6.0000,6.0000\r\n:");  // power-up gains
  EXPECT_EQ(Send(model, "KD ?,?"), "64.0000,64.0000\r\n:");
  EXPECT_EQ(Send(model, "TL ?,?"), "9.9980,9.9980\r\n:");
  EXPECT_EQ(Send(model, "OF 1,-2.5"), ":");
  EXPECT_EQ(Send(model, "OF ?,?"), "1.0000,-2.5000\r\n:");
  EXPECT_EQ(Send(model, "OF ,0.25"), ":");  // an empty field keeps its axis
  EXPECT_EQ(Send(model, "OF ?,?"), "1.0000,0.2500\r\n:");
  EXPECT_EQ(Send(model, "OFA=-9.998"), ":");
  EXPECT_EQ(Send(model, "OF ?"), "-9.9980\r\n:");
  EXPECT_EQ(Send(model, "TL 2,9.999"), "?");  // checked before anything changes
  EXPECT_EQ(Send(model, "TL ?,?"), "9.9980,9.9980\r\n:");
  EXPECT_EQ(Send(model, "ER 100,200;OE 1,0"), "::");
  EXPECT_EQ(Send(model, "ER ?,?;OE ?,?"), "100,200\r\n:1,0\r\n:");
  EXPECT_EQ(Send(model, "MG _OFA,_TLB,_KPA,_MOA"), "-9.9980 9.9980 6.0000 1.0000\r\n:");
  EXPECT_EQ(Send(model, "TM ?"), "1000\r\n:");
  EXPECT_EQ(Send(model, "MG _TM"), " 1000.0000\r\n:");
  EXPECT_EQ(Send(model, "TM 500"), "?");
}

TEST(GalilControllerModel, SeveralCommandsOnALine) {
  GalilControllerModel model;
  EXPECT_EQ(Send(model, "SH;MO;TP"), "::0,0\r\n:");
  // The rest of a line is dropped after a rejected command.
  EXPECT_EQ(Send(model, "SH;XX;MO"), ":?");
  EXPECT_FALSE(model.motor_off(0));
}

TEST(GalilControllerModel, MessageFormatsLikeGalilVariables) {
  GalilControllerModel model;
  EXPECT_EQ(Send(model, "MG 1,-2,3.5"), " 1.0000 -2.0000 3.5000\r\n:");
  EXPECT_EQ(Send(model, "MG -0.00001"), " 0.0000\r\n:");
  EXPECT_EQ(Send(model, "MG \"POS\",_TPA"), "POS 0.0000\r\n:");
  EXPECT_EQ(Send(model, "MG \"A;B,C\""), "A;B,C\r\n:");  // separators inside quotes
  EXPECT_EQ(Send(model, "MG NOSUCH"), "?");
  EXPECT_EQ(Send(model, "HB=5"), ":");
  EXPECT_EQ(Send(model, "MG HB"), " 5.0000\r\n:");
  EXPECT_EQ(Send(model, "HB="), " 5.0000\r\n:");
  EXPECT_EQ(Send(model, "MG WDT"), " 100.0000\r\n:");  // defined by the watchdog program
  EXPECT_EQ(Send(model, "TOOLONGNAME=1"), "?");
  EXPECT_EQ(Send(model, "HB=abc"), "?");
}

TEST(GalilControllerModel, EncoderPositionsAndDefinePosition) {
  GalilControllerModel model;
  Counts raw{};
  raw[0] = 1234;
  raw[1] = -56;
  model.ServoTick(0.001, raw);
  EXPECT_EQ(Send(model, "TP"), "1234,-56\r\n:");
  EXPECT_EQ(Send(model, "TP B"), "-56\r\n:");
  EXPECT_EQ(Send(model, "DP 1000,-500"), ":");
  EXPECT_EQ(Send(model, "TP AB"), "1000,-500\r\n:");
  raw[0] += 10;
  model.ServoTick(0.002, raw);
  EXPECT_EQ(Send(model, "MG _TPA,_TPB"), " 1010.0000 -500.0000\r\n:");
}

TEST(GalilControllerModel, VelocityIsAveragedOverTheWindow) {
  GalilControllerModel model;
  Counts raw{};
  for (int k = 0; k < 2 * GalilControllerModel::kVelocityWindow; ++k) {
    raw[0] = 10 * k;  // 10 counts per 1 ms tick = 10000 counts/s
    raw[1] = -3 * k;
    model.ServoTick(0.001 * k, raw);
  }
  EXPECT_EQ(Send(model, "TV"), "10000,-3000\r\n:");
  // A step in speed shows only gradually (the averaging filter).
  for (int k = 0; k < 64; ++k) {
    raw[0] += 20;
    model.ServoTick(1.0, raw);
  }
  const double tv = model.position(0);  // keep the compiler honest about raw
  (void)tv;
  std::string reply = Send(model, "MG _TVA");
  const double averaged = std::stod(reply);
  EXPECT_GT(averaged, 10000.0);
  EXPECT_LT(averaged, 20000.0);
}

TEST(GalilControllerModel, TorqueModeOutputsTheOffsetClampedByTheLimit) {
  GalilControllerModel model;
  Counts raw{};
  EXPECT_EQ(Send(model, "KP 0,0;KI 0,0;KD 0,0;OF 1.5,-0.75;SH AB"), ":::::");
  raw[0] = 5000;  // far from the commanded position: no gain, no effect
  auto out = model.ServoTick(0.001, raw);
  EXPECT_EQ(out[0], 1.5);
  EXPECT_EQ(out[1], -0.75);
  EXPECT_EQ(Send(model, "TT"), "1.5000,-0.7500\r\n:");
  EXPECT_EQ(Send(model, "TL 1,0.5"), ":");
  out = model.ServoTick(0.002, raw);
  EXPECT_EQ(out[0], 1.0);
  EXPECT_EQ(out[1], -0.5);
  EXPECT_EQ(Send(model, "MO A"), ":");
  out = model.ServoTick(0.003, raw);
  EXPECT_EQ(out[0], 0.0);
  EXPECT_EQ(out[1], -0.5);
  EXPECT_EQ(Send(model, "MG _MOA,_MOB"), " 1.0000 0.0000\r\n:");
}

TEST(GalilControllerModel, DefaultGainsHoldPositionAndOffOnErrorTrips) {
  GalilControllerModel model;
  Counts raw{};
  model.ServoTick(0.0, raw);
  EXPECT_EQ(Send(model, "SH"), ":");
  raw[0] = 100;  // pushed away: the filter pushes back
  auto out = model.ServoTick(0.001, raw);
  EXPECT_LT(out[0], 0.0);
  EXPECT_EQ(Send(model, "TE"), "-100,0\r\n:");
  EXPECT_EQ(Send(model, "ER 50,50;OE 1,1"), "::");
  out = model.ServoTick(0.002, raw);
  EXPECT_EQ(out[0], 0.0);
  EXPECT_TRUE(model.motor_off(0));
  EXPECT_FALSE(model.motor_off(1));
  const auto events = model.TakeEvents();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_NE(events[0].find("motor A off"), std::string::npos) << events[0];
}

// The paper's arm (the model's default brake constants) on the default axes
// behind the model: every servo tick the encoders' counts go in, the volts
// come out as torque, RK4 over the tick. Records the largest |q| seen.
class ArmBehindModel {
 public:
  explicit ArmBehindModel(GalilControllerModel* model, std::array<double, 4> x)
      : model_(model), x_(x), arm_(multibody::MakeArmModel(multibody::PaperArmParameters(), 0.0)) {}

  // One servo tick; `between` runs before it (commands from the host).
  void Tick() {
    Counts raw{};
    for (int j = 0; j < 2; ++j) raw[j] = static_cast<long long>(std::floor(x_[j] * kCounts));
    ++ticks_;
    const auto& volts = model_->ServoTick(ticks_ * kTick, raw);
    const multibody::Vec2<double> tau{volts[0] * axes_[0].torque_per_volt(),
                                      volts[1] * axes_[1].torque_per_volt()};
    const int steps = 4;
    for (int i = 0; i < steps; ++i) x_ = test::ArmRk4Step(arm_, x_, tau, kTick / steps);
    for (int j = 0; j < 2; ++j) largest_[j] = std::max(largest_[j], std::abs(x_[j]));
  }
  const std::array<double, 4>& state() const { return x_; }
  const std::array<double, 2>& largest() const { return largest_; }
  double time() const { return ticks_ * kTick; }

  static constexpr double kTick = 0.0009765625;                    // TM 1000
  static constexpr double kCounts = 160000.0 / 6.283185307179586;  // DefaultGalilAxes()

 private:
  GalilControllerModel* model_;
  std::array<double, 4> x_;
  multibody::ArmModel<double> arm_;
  std::array<GalilAxisScaling, 2> axes_ = DefaultGalilAxes();
  std::array<double, 2> largest_{};
  long ticks_ = 0;
};

int CountEvents(const std::vector<std::string>& events, const std::string& text) {
  int n = 0;
  for (const auto& e : events) n += e.find(text) != std::string::npos ? 1 : 0;
  return n;
}

// Servo on in torque mode with the arm moving at `v`; a heartbeat every 10
// ticks for `beating` ticks.
void StartMoving(GalilControllerModel& model, ArmBehindModel& arm, int beating) {
  EXPECT_EQ(Send(model, "KP 0,0;KI 0,0;KD 0,0;OF 0,0;SH AB"), ":::::");
  for (int k = 1; k <= beating; ++k) {
    if (k % 10 == 0) Send(model, "HB=" + std::to_string(k));
    arm.Tick();
  }
}

TEST(GalilControllerModel, StaleHeartbeatBrakesTheArmToRestThenMotorsOff) {
  GalilControllerModel model;  // WDT 100 ms, the paper arm's brake constants
  ArmBehindModel arm(&model, {1.0, -0.5, 2.0, -2.5});
  StartMoving(model, arm, 200);
  EXPECT_EQ(model.watchdog_trips(), 0);
  EXPECT_TRUE(model.brakes().empty());
  const double silent_from = arm.time();
  // Silence: the brake starts once it has lasted more than WDT (at a pass of
  // the program's loop), then the arm comes to rest and the motors go off.
  std::array<double, 4> at_start{};
  while (!model.motor_off(0) && arm.time() < silent_from + 5.0) {
    const bool before = model.braking();
    arm.Tick();
    if (!before && model.braking()) at_start = arm.state();
  }
  ASSERT_TRUE(model.motor_off(0));
  EXPECT_TRUE(model.motor_off(1));
  EXPECT_EQ(model.watchdog_trips(), 1);
  ASSERT_EQ(model.brakes().size(), 1u);
  const GalilBrakeRecord& brake = model.brakes()[0];
  EXPECT_FALSE(brake.requested);
  EXPECT_FALSE(brake.timed_out);
  // Started after WDT of silence, within one program loop (4 ticks) more.
  EXPECT_GT(brake.start_time - silent_from, 0.100);
  EXPECT_LE(brake.start_time - silent_from, 0.100 + 5 * ArmBehindModel::kTick);
  // The speeds it measured then: the arm's (free, coupled: not the initial
  // ones), as the program differentiates them over its last loop.
  EXPECT_GT(std::abs(at_start[2]), 0.5);
  EXPECT_NEAR(brake.start_speed[0], at_start[2], 0.05);
  EXPECT_NEAR(brake.start_speed[1], at_start[3], 0.05);
  EXPECT_GT(brake.rest_time, brake.start_time);
  EXPECT_EQ(brake.motors_off_time, brake.rest_time);
  // At rest when the motors went off (held within a count over 100 ms;
  // below the emulator's 0.02 rad/s for "at rest"), short of the targets
  // (0.02 rad inside the limits +-2 pi / 3), and the motors stay off.
  const double rest = 0.02;
  EXPECT_LT(std::abs(arm.state()[2]), rest);
  EXPECT_LT(std::abs(arm.state()[3]), rest);
  const auto& brake_constants = model.options().brake;
  EXPECT_LT(arm.largest()[0], brake_constants.target_upper[0]);
  EXPECT_LT(arm.largest()[1], brake_constants.target_upper[1]);
  std::printf(
      "[ brake    ] from v = 2, -2.5 rad/s: at rest after %.1f ms, speed at MO %.4f, "
      "%.4f rad/s, largest |q| %.4f, %.4f rad\n",
      (brake.rest_time - brake.start_time) * 1e3, arm.state()[2], arm.state()[3], arm.largest()[0],
      arm.largest()[1]);
  const auto events = model.TakeEvents();
  EXPECT_EQ(CountEvents(events, "watchdog: heartbeat HB unchanged for "), 1);
  EXPECT_EQ(CountEvents(events, "brake started at v = "), 1);
  EXPECT_EQ(CountEvents(events, "brake: joint 1 (axis A) at rest"), 1);
  EXPECT_EQ(CountEvents(events, "brake: joint 2 (axis B) at rest"), 1);
  EXPECT_EQ(CountEvents(events, "brake: arm at rest after "), 1);
  EXPECT_EQ(Send(model, "MG BRKON,BRKN,WDTRIP"), " 0.0000 1.0000 1.0000\r\n:");
  for (int k = 0; k < 500; ++k) arm.Tick();
  EXPECT_TRUE(model.motor_off(0));
  EXPECT_EQ(model.brakes().size(), 1u);
}

TEST(GalilControllerModel, BrkFromTheHostBrakesAtOnceWithTheHeartbeatAlive) {
  GalilControllerModel model;
  ArmBehindModel arm(&model, {-0.5, 0.4, -1.5, 1.0});
  StartMoving(model, arm, 100);
  EXPECT_EQ(Send(model, "BRK=1"), ":");
  const double asked = arm.time();
  int k = 0;
  while (!model.motor_off(0) && arm.time() < asked + 5.0) {
    if (++k % 10 == 0) Send(model, "HB=" + std::to_string(1000 + k));  // still beating
    arm.Tick();
  }
  ASSERT_TRUE(model.motor_off(0));
  EXPECT_EQ(model.watchdog_trips(), 0);
  ASSERT_EQ(model.brakes().size(), 1u);
  EXPECT_TRUE(model.brakes()[0].requested);
  EXPECT_LE(model.brakes()[0].start_time - asked, 5 * ArmBehindModel::kTick);
  EXPECT_GT(model.brakes()[0].rest_time, 0.0);
  const double rest = 0.02;
  EXPECT_LT(std::abs(arm.state()[2]), rest);
  EXPECT_LT(std::abs(arm.state()[3]), rest);
  EXPECT_EQ(Send(model, "MG BRK"), " 0.0000\r\n:");  // the program clears it at MO
  const auto events = model.TakeEvents();
  EXPECT_EQ(CountEvents(events, "brake: BRK=1 from the host"), 1);
  EXPECT_EQ(CountEvents(events, "motors off (MO)"), 1);
}

TEST(GalilControllerModel, LiveHeartbeatNeverBrakes) {
  GalilControllerModelOptions options;
  options.watchdog_timeout_ms = 50.5;  // WDTS 15.15 ms: above the heartbeat's 9.8 ms
  GalilControllerModel model(options);
  ArmBehindModel arm(&model, {0.0, 0.0, 0.5, -0.5});
  EXPECT_EQ(Send(model, "KP 0,0;KI 0,0;KD 0,0;SH AB"), "::::");
  // 5 s of a swinging torque, a heartbeat every 10 ticks (under 10 ms).
  for (int k = 1; k <= 5120; ++k) {
    if (k % 10 == 0) {
      const double phase = 0.002 * k;
      char line[64];
      std::snprintf(line, sizeof(line), "HB=%d;OF %.4f,%.4f", k, 2.0 * std::sin(phase),
                    -2.0 * std::sin(phase));
      Send(model, line);
    }
    arm.Tick();
  }
  EXPECT_FALSE(model.motor_off(0));
  EXPECT_FALSE(model.motor_off(1));
  EXPECT_EQ(model.watchdog_trips(), 0);
  EXPECT_TRUE(model.brakes().empty());
  EXPECT_FALSE(model.braking());
  EXPECT_GT(std::abs(arm.state()[0]) + std::abs(arm.state()[2]), 0.01);  // it moved
}

TEST(GalilControllerModel, WatchdogCountsOnlyWhileServoedAndFollowsWdt) {
  GalilControllerModel model;
  Counts raw{};
  for (int k = 1; k <= 1000; ++k) model.ServoTick(0.001 * k, raw);  // motors off: no trip
  EXPECT_EQ(model.watchdog_trips(), 0);
  EXPECT_EQ(Send(model, "WDT=20.5;SH"), "::");
  int off_after = -1;
  for (int k = 1; k <= 300 && off_after < 0; ++k) {
    model.ServoTick(1.0 + 0.001 * k, raw);
    if (model.motor_off(0)) off_after = k;
  }
  // The program's pass at tick 1024 (every 4 ticks) is the first with more
  // than 20.5 ms of silence (24 x 0.9765625 ms); the arm is at rest there,
  // held still for BHLD = 100 ms (the pass at 104 ticks later), then MO.
  EXPECT_EQ(off_after, 24 + 104);
  EXPECT_EQ(model.watchdog_trips(), 1);
  // AB aborts the program: no watchdog any more until XQ #AUTO.
  EXPECT_EQ(Send(model, "AB;SH"), "::");
  EXPECT_FALSE(model.watchdog_running());
  for (int k = 1; k <= 200; ++k) model.ServoTick(2.0 + 0.001 * k, raw);
  EXPECT_FALSE(model.motor_off(0));
  EXPECT_EQ(Send(model, "XQ #AUTO"), ":");
  EXPECT_TRUE(model.watchdog_running());
  for (int k = 1; k <= 300; ++k) model.ServoTick(3.0 + 0.001 * k, raw);
  EXPECT_TRUE(model.motor_off(0));
  EXPECT_EQ(Send(model, "XQ #OTHER"), "?");
}

TEST(GalilControllerModel, TheMotorsOffWatchdogOfASixAxisArmTurnsEveryMotorOff) {
  // watchdog_motors_off.dmc: no brake, every motor off after WDT of silence.
  GalilControllerModelOptions options;
  options.axes = 6;
  options.brake_program = false;
  options.watchdog_timeout_ms = 20.5;
  GalilControllerModel model(options);
  Counts raw{};
  for (int k = 1; k <= 1000; ++k) model.ServoTick(0.001 * k, raw);  // motors off: no trip
  EXPECT_EQ(model.watchdog_trips(), 0);
  // No brake to hand a stop to: BRKON and BRK are undefined.
  EXPECT_EQ(Send(model, "MG BRKON").back(), '?');
  EXPECT_EQ(Send(model, "SH ABCDEF;OF 1,1,1,1,1,1"), "::");
  // A live heartbeat (every 8 ticks) keeps the motors on.
  for (int k = 1; k <= 400; ++k) {
    if (k % 8 == 0) Send(model, "HB=" + std::to_string(k));
    model.ServoTick(1.0 + 0.001 * k, raw);
  }
  for (int axis = 0; axis < 6; ++axis) EXPECT_FALSE(model.motor_off(axis)) << axis;
  // Then silence: the first program pass (every 4 ticks) with more than
  // 20.5 ms of it (24 ticks of 0.9765625 ms after the last heartbeat, at
  // tick 400) turns every motor off at once, and zeroes the outputs.
  int off_after = -1;
  for (int k = 1; k <= 100 && off_after < 0; ++k) {
    model.ServoTick(2.0 + 0.001 * k, raw);
    if (model.motor_off(0)) off_after = k;
  }
  EXPECT_EQ(off_after, 24);
  for (int axis = 0; axis < 6; ++axis) EXPECT_TRUE(model.motor_off(axis)) << axis;
  EXPECT_EQ(Send(model, "MG _OFF"), " 0.0000\r\n:");
  EXPECT_EQ(model.watchdog_trips(), 1);
  EXPECT_TRUE(model.brakes().empty());
  // With every motor off the silence is no fault: no second trip.
  for (int k = 1; k <= 200; ++k) model.ServoTick(3.0 + 0.001 * k, raw);
  EXPECT_EQ(model.watchdog_trips(), 1);
  EXPECT_EQ(CountEvents(model.TakeEvents(), "no brake program"), 1);
}

TEST(GalilControllerModel, ThListsTheEthernetHandles) {
  GalilControllerModel model;
  model.ethernet().address = "192.168.0.2";
  GalilEthernetHandle host;
  host.connected = true;
  host.controller_port = 23;
  host.peer_address = "192.168.0.5";
  host.peer_port = 49328;
  model.ethernet().handles[2] = host;  // handle C
  EXPECT_EQ(Send(model, "TH"),
            "CONTROLLER IP ADDRESS 192,168,0,2 ETHERNET ADDRESS 00-50-4C-00-00-00\r\n"
            "IHA AVAILABLE\r\nIHB AVAILABLE\r\n"
            "IHC TCP PORT 23 TO IP ADDRESS 192,168,0,5 PORT 49328\r\n"
            "IHD AVAILABLE\r\nIHE AVAILABLE\r\nIHF AVAILABLE\r\nIHG AVAILABLE\r\n"
            "IHH AVAILABLE\r\n:");
  EXPECT_EQ(Send(model, "TH A"), "?");
  EXPECT_EQ(Why(model), "4 Operand error\r\n:");
}

TEST(GalilControllerModel, ValidatesOptions) {
  GalilControllerModelOptions options;
  options.axes = 9;
  EXPECT_THROW(GalilControllerModel{options}, std::invalid_argument);
  options = {};
  options.servo_period_us = 10.0;
  EXPECT_THROW(GalilControllerModel{options}, std::invalid_argument);
  options = {};
  options.heartbeat_variable = "1HB";
  EXPECT_THROW(GalilControllerModel{options}, std::invalid_argument);
}

}  // namespace
}  // namespace armguard::drivers
