#pragma once
/// @file
/// The tests' own model of what happens when the host's link is lost: the
/// controller holds the last command for a delay, then its brake program
/// (drivers/galil/watchdog.dmc's law, written out here again in plain
/// double) runs in discrete loops on the closed-form arm, measuring by
/// encoder counts. The independent oracle of the controller-brake check
/// (systems/safety/controller_brake.h) and of the guard's condition.

#include <algorithm>
#include <array>
#include <cmath>

#include "armguard/drivers/galil/galil_brake_program.h"
#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/arm_parameters.h"
#include "armguard/systems/safety/controller_brake.h"
#include "armguard/tests/common/arm_rk4.h"

namespace armguard::test {

/// Joint limits of the oracle: +-2 pi / 3, the paper's (50).
constexpr double kBrakeOracleLimit = 2.0943951023931953;

/// What a simulated link loss ended in.
struct BrakeOutcome {
  bool reached_limit = false;
  bool motors_off = false;
  double speed_at_off = 0.0;
};

/// From x = (q1, q2, q1', q2'): the delay (torque `held` for `delay` s) and
/// the discrete program: every `loop` s the speeds from the encoder counts'
/// difference over the loop (the resolution of
/// cli/scenarios/paper_hardware.yaml's axes), the law of
/// galil_brake_program.h, the torque held for the loop (clamped to the
/// axes' torque, as the controller's TL clamps). RK4 in steps of loop / 8.
/// `reached_limit` if any joint touched +-2 pi / 3.
inline BrakeOutcome SimulateBrakeProgram(const multibody::ArmParameters& arm,
                                         const drivers::GalilBrakeConstants& c,
                                         const safety::ControllerBrakeParameters& p,
                                         std::array<double, 4> x, const std::array<double, 2>& held,
                                         double delay, double loop) {
  const auto model = multibody::MakeArmModel(arm, arm.payload);
  constexpr double kCounts = 260760.5855;
  BrakeOutcome out;
  multibody::Vec2<double> tau{held[0], held[1]};
  auto advance = [&](double duration) {
    const int steps = std::max(1, static_cast<int>(std::ceil(duration / (loop / 8.0))));
    const double h = duration / steps;
    for (int i = 0; i < steps; ++i) {
      x = ArmRk4Step(model, x, tau, h);
      for (int j = 0; j < 2; ++j)
        out.reached_limit = out.reached_limit || std::abs(x[j]) >= kBrakeOracleLimit;
    }
  };
  auto counts = [&](double q) { return std::floor(q * kCounts); };
  // The delay, with the program's loop measuring as it goes.
  // The delay: the brake's first pass comes `delay` (at least a loop) after
  // t = 0, the pass before it a loop earlier.
  advance(delay - loop);
  std::array<double, 2> previous{counts(x[0]), counts(x[1])};
  advance(loop);
  std::array<bool, 2> rest{false, false};
  bool holding = false;
  std::array<double, 2> held_counts{};
  double held_since = 0.0;
  std::array<double, 2> hold_speed{};
  for (double t = 0.0; t < p.timeout; t += loop) {
    const std::array<double, 2> now{counts(x[0]), counts(x[1])};
    std::array<double, 2> v{}, q{}, a{};
    for (int j = 0; j < 2; ++j) {
      v[j] = (now[j] - previous[j]) / kCounts / loop;
      q[j] = now[j] / kCounts;
    }
    previous = now;
    for (int j = 0; j < 2; ++j) {
      if (!rest[j] && std::abs(v[j]) < c.rest_speed) rest[j] = true;
      if (rest[j]) {
        a[j] = -c.damping * (holding ? hold_speed[j] : v[j]);
        continue;
      }
      const double e = v[j] > 0.0 ? c.target_upper[j] - q[j] : q[j] - c.target_lower[j];
      double d = e > 0.001 ? v[j] * v[j] / (2.0 * e) : c.max_deceleration[j];
      d = std::clamp(d, c.min_deceleration[j], c.max_deceleration[j]);
      d = std::min(d,
                   std::abs(v[j]) / loop);  // not through zero within the loop
      a[j] = v[j] > 0.0 ? -d : d;
    }
    if (rest[0] && rest[1] && std::abs(v[0]) < c.rest_speed && std::abs(v[1]) < c.rest_speed) {
      if (!holding) {
        holding = true;
        held_counts = now;
        held_since = t;
      } else {
        for (int j = 0; j < 2; ++j) {
          hold_speed[j] = (now[j] - held_counts[j]) / kCounts / (t - held_since);
        }
      }
      if (holding && t - held_since >= c.hold_ms * 1e-3 - 1e-12) {
        if (std::abs(now[0] - held_counts[0]) <= 1.0 && std::abs(now[1] - held_counts[1]) <= 1.0) {
          out.motors_off = true;
          out.speed_at_off = std::max(std::abs(x[2]), std::abs(x[3]));
          return out;
        }
        held_counts = now;
        held_since = t;
      }
    } else {
      holding = false;
    }
    const auto computed =
        multibody::InverseDynamics(model, {q[0], q[1]}, {v[0], v[1]}, {a[0], a[1]});
    for (int j = 0; j < 2; ++j)
      tau[j] = std::clamp(computed[j], -p.torque_limit[j], p.torque_limit[j]);
    advance(loop);
  }
  return out;
}

}  // namespace armguard::test
