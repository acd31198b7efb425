#pragma once
/// @file
/// A brake of the chain's controller-resident program
/// (drivers/galil/chain_brake_program.h) run as the controller runs it, on
/// the emulated controller (drivers/galil/galil_controller_model.h), against
/// a densely integrated arm: the oracle of the brake program's tests and of
/// the N-joint guard's controller-brake condition
/// (systems/safety/chain_controller_brake.h).

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "armguard/drivers/galil/chain_brake_program.h"
#include "armguard/drivers/galil/galil_axis_scaling.h"
#include "armguard/drivers/galil/galil_controller_model.h"
#include "armguard/multibody/chain_dynamics.h"
#include "armguard/multibody/chain_model.h"
#include "armguard/multibody/serial_chain.h"

namespace armguard::testing {

using drivers::ChainBrakeConstants;
using drivers::GalilAxisScaling;
using drivers::GalilBrakeRecord;
using drivers::GalilControllerModel;
using drivers::GalilControllerModelOptions;
using multibody::JointVector;
using multibody::SerialChain;

/// Servo ticks of the approach Brake() drives before the brake, and their
/// length in seconds (the emulated controller's tick, 1000 us x 1000 / 1024:
/// GalilControllerModelOptions::servo_period_us at its default): the
/// approach starts v0 x kBrakeApproachSeconds behind q0.
inline constexpr int kBrakeApproachTicks = 60;
inline constexpr double kBrakeApproachSeconds = kBrakeApproachTicks * 1e-3 * 1000.0 / 1024.0;

/// One brake of the emulated controller, from (q0, v0), with the arm
/// integrated densely (RK4, 4 steps a servo tick, torque held over the tick
/// as the amplifiers hold it) on the chain's own dynamics. The host drives
/// the arm at constant speed to (q0, v0) and then asks for the brake
/// (BRK=1), or with `lost_link` falls silent there: its last command, the
/// computed torque for `held_acceleration` at the state it reached (zero:
/// the torque that holds the speed), stays applied until the watchdog's
/// timeout starts the brake.
struct BrakeOutcome {
  bool at_rest = false;    ///< the program's MO with every joint held still
  bool timed_out = false;  ///< MO after BTMX without rest
  double seconds = 0.0;    ///< brake start to MO
  double closest = 1e9;    ///< least distance to a joint limit over the brake, rad
  int closest_joint = -1;  ///< the joint that came closest
  /// The state at which the host sent its last command (lost_link).
  JointVector<double> q_last_command{}, v_last_command{};
};

inline BrakeOutcome Brake(const SerialChain& arm, const ChainBrakeConstants& c,
                          const std::string& program, const std::vector<GalilAxisScaling>& axes,
                          const JointVector<double>& q0, const JointVector<double>& v0,
                          bool lost_link, const JointVector<double>& held_acceleration = {}) {
  const int n = arm.size();
  GalilControllerModelOptions options;
  options.axes = n;
  options.program = program;
  options.watchdog_timeout_ms = c.watchdog_ms;
  GalilControllerModel controller(options);
  const double tick = options.servo_period_us * 1e-6 * 1000.0 / 1024.0;
  JointVector<double> q = q0, v = v0;
  std::array<long long, 8> counts{};
  auto read_encoders = [&] {
    for (int j = 0; j < n; ++j) counts[j] = std::llround(drivers::EncoderCounts(axes[j], q[j]));
  };
  read_encoders();
  std::string reply;
  // #AUTO runs over the first ticks with the arm held where it is.
  for (int k = 0; k < 20; ++k) controller.ServoTick(k * tick, counts);
  // Torque mode on every axis, motors on.
  std::string zeros = "0", letters = "A";
  for (int j = 1; j < n; ++j) {
    zeros += ",0";
    letters += static_cast<char>('A' + j);
  }
  auto command = [&](const std::string& line) {
    reply.clear();
    controller.ExecuteLine(line, &reply);
    EXPECT_EQ(reply, ":") << line;
  };
  for (const std::string& line :
       {"KP " + zeros, "KI " + zeros, "KD " + zeros, "OF " + zeros, "SH " + letters}) {
    command(line);
  }
  const auto model =
      multibody::MakeChainModel<double>(multibody::MakeCanonicalChain(arm), arm.payload);
  BrakeOutcome out;
  double t = 20 * tick;
  // The host drives the arm at constant speed for kApproachTicks (the
  // program measuring it all along, as on a run), arriving at (q0, v0);
  // then it asks for the brake.
  constexpr int kApproachTicks = kBrakeApproachTicks;
  for (int j = 0; j < n; ++j) q[j] -= v[j] * kApproachTicks * tick;
  read_encoders();
  for (int k = 0; k < 6000; ++k) {
    if (k < kApproachTicks) {
      const bool last = k == kApproachTicks - 1 && lost_link;
      if (last) {
        out.q_last_command = q;
        out.v_last_command = v;
      }
      const JointVector<double> hold =
          multibody::InverseDynamics(model, q, v, last ? held_acceleration : JointVector<double>{});
      std::string of = "OF ";
      for (int j = 0; j < n; ++j) {
        char field[32];
        std::snprintf(field, sizeof(field), "%s%.4f", j == 0 ? "" : ",",
                      drivers::CommandVolts(axes[j], hold[j]));
        of += field;
      }
      command(of);
      command("HB=" + std::to_string(k + 1));
    } else if (k == kApproachTicks && !lost_link) {
      command("BRK=1");
    }
    const auto& volts = controller.ServoTick(t, counts);
    if (!controller.brakes().empty() && controller.brakes().back().motors_off_time >= 0.0) break;
    JointVector<double> tau{};
    for (int j = 0; j < n; ++j) tau[j] = drivers::TorqueFromVolts(axes[j], volts[j]);
    const double h = tick / 4.0;
    for (int s = 0; s < 4; ++s) {
      auto f = [&](const JointVector<double>& x, const JointVector<double>& y) {
        return multibody::ForwardDynamics(model, x, y, tau);
      };
      JointVector<double> q2{}, v2{}, q3{}, v3{}, q4{}, v4{};
      const auto a1 = f(q, v);
      for (int j = 0; j < n; ++j) q2[j] = q[j] + 0.5 * h * v[j], v2[j] = v[j] + 0.5 * h * a1[j];
      const auto a2 = f(q2, v2);
      for (int j = 0; j < n; ++j) q3[j] = q[j] + 0.5 * h * v2[j], v3[j] = v[j] + 0.5 * h * a2[j];
      const auto a3 = f(q3, v3);
      for (int j = 0; j < n; ++j) q4[j] = q[j] + h * v3[j], v4[j] = v[j] + h * a3[j];
      const auto a4 = f(q4, v4);
      for (int j = 0; j < n; ++j) {
        q[j] += h / 6.0 * (v[j] + 2.0 * v2[j] + 2.0 * v3[j] + v4[j]);
        v[j] += h / 6.0 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j]);
        const double room =
            std::min(q[j] - arm.limits[j].position_lower, arm.limits[j].position_upper - q[j]);
        if (room < out.closest) {
          out.closest = room;
          out.closest_joint = j;
        }
      }
    }
    read_encoders();
    t += tick;
    for (const std::string& e : controller.TakeEvents()) {
      EXPECT_EQ(e.find("program stopped"), std::string::npos) << e;
    }
  }
  EXPECT_EQ(controller.brakes().size(), 1u);
  if (!controller.brakes().empty()) {
    const GalilBrakeRecord& record = controller.brakes().back();
    EXPECT_EQ(record.requested, !lost_link);
    out.at_rest = record.rest_time >= 0.0;
    out.timed_out = record.timed_out;
    out.seconds = record.motors_off_time - record.start_time;
  }
  return out;
}

}  // namespace armguard::testing
