#pragma once
/// @file
/// Independent double-precision oracles for the guard's tests and
/// benchmarks: the critically damped stop simulated densely with the exact
/// (point-payload) model, and random arms. Nothing here uses intervals or the guard's code.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/arm_parameters.h"
#include "armguard/testing/random_count.h"

namespace armguard::safety::test {

using multibody::ArmLimits;
using multibody::ArmModel;
using multibody::ArmParameters;
using V2 = multibody::Vec2<double>;

using armguard::test::RandomCount;

/// What a dense simulation of a stop saw.
struct StopTruth {
  V2 max_torque{};    ///< max |tau_j| along the stop
  V2 min_position{};  ///< smallest q_i reached
  V2 max_position{};  ///< largest q_i reached
  /// Largest |tau_j - tau_j(exact stop)| over the steps, where the exact
  /// stop is the closed form e_i(s) = e_i exp(-kv_i s / 2): the effect of the
  /// RK4 error on the torque.
  V2 max_torque_error{};
  int steps = 0;
};

/// The stop of docs/method.md section 3 from (q, v) towards `target` (the
/// margin-limit in each joint's direction of motion), simulated as the
/// closed loop it is: the computed-torque set-point controller with the
/// exact model, gains kv_i = 2|v_i| / e_i and kp_i = kv_i^2 / 4. With the
/// exact model that loop makes q'' = u = kp (target - q) - kv q' exactly, so
/// the trajectory is integrated from u with classical RK4 and the torque the
/// stop needs, tau = M(q) u + C(q, q') q' + G(q), is evaluated with the
/// double model at every step. (Integrating the plant's forward dynamics
/// instead would add only the round-off of M^-1 (tau - C q' - G); at the
/// tiny gains of a slow joint's stop that round-off is a steady bias of
/// eps |G| / (M kp), larger than the position slack it would be judged by.)
/// Steps of h = step_fraction / kv while each joint is still moving (the
/// fast joint first), until rho < 1e-10 for every joint; the rest state at
/// the target is included. Joints with v_i = 0 get kv = kp = 0 and stay put.
inline StopTruth SimulateStop(const ArmModel<double>& arm, const V2& q0, const V2& v0,
                              const V2& target, double step_fraction = 0.02) {
  V2 kv{}, kp{};
  for (int i = 0; i < 2; ++i) {
    if (v0[i] == 0.0) continue;
    const double e = std::fabs(target[i] - q0[i]);
    kv[i] = 2.0 * std::fabs(v0[i]) / e;
    kp[i] = kv[i] * kv[i] / 4.0;
  }
  StopTruth truth;
  truth.min_position = q0;
  truth.max_position = q0;
  const auto control = [&](const V2& q, const V2& v) {
    V2 u;
    for (int i = 0; i < 2; ++i) u[i] = kp[i] * (target[i] - q[i]) - kv[i] * v[i];
    return multibody::InverseDynamics(arm, q, v, u);
  };
  const auto accel = [&](const V2& q, const V2& v) {
    V2 u;
    for (int i = 0; i < 2; ++i) u[i] = kp[i] * (target[i] - q[i]) - kv[i] * v[i];
    return u;
  };
  const auto record = [&](const V2& q, const V2& v) {
    const V2 tau = control(q, v);
    for (int j = 0; j < 2; ++j) {
      truth.max_torque[j] = std::max(truth.max_torque[j], std::fabs(tau[j]));
      truth.min_position[j] = std::min(truth.min_position[j], q[j]);
      truth.max_position[j] = std::max(truth.max_position[j], q[j]);
    }
  };
  V2 q = q0, v = v0;
  record(q, v);
  // Joints in order of decreasing gain: integrate until the current one has
  // settled (rho < 1e-10), then put it at rest on its target (a change of
  // 1e-10 of its travel) so that its stiffness no longer limits the step
  // of the slower joint (RK4 is unstable for h kv / 2 > 2.78).
  int order[2] = {0, 1};
  if (kv[1] > kv[0]) std::swap(order[0], order[1]);
  const double settle = 2.0 * std::log(1e10);
  V2 rest = q0;  // where each joint is at rest: its start, or its target
  for (int i = 0; i < 2; ++i) {
    if (kv[i] != 0.0) rest[i] = target[i];
  }
  double s = 0.0;
  for (int joint : order) {
    if (kv[joint] == 0.0) continue;
    const double h = step_fraction / kv[joint];
    const double end = settle / kv[joint];
    while (s < end) {
      const V2 a1 = accel(q, v);
      V2 q2, v2, q3, v3, q4, v4;
      for (int i = 0; i < 2; ++i) {
        q2[i] = q[i] + 0.5 * h * v[i];
        v2[i] = v[i] + 0.5 * h * a1[i];
      }
      const V2 a2 = accel(q2, v2);
      for (int i = 0; i < 2; ++i) {
        q3[i] = q[i] + 0.5 * h * v2[i];
        v3[i] = v[i] + 0.5 * h * a2[i];
      }
      const V2 a3 = accel(q3, v3);
      for (int i = 0; i < 2; ++i) {
        q4[i] = q[i] + h * v3[i];
        v4[i] = v[i] + h * a3[i];
      }
      const V2 a4 = accel(q4, v4);
      for (int i = 0; i < 2; ++i) {
        q[i] += h / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
        v[i] += h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
      }
      // Joints already at rest stay exactly there: the model's solution
      // is at rest, and integrating its round-off over the slow joint's
      // long stop would only make a drift.
      for (int i = 0; i < 2; ++i) {
        if (kv[i] == 0.0) {
          q[i] = rest[i];
          v[i] = 0.0;
        }
      }
      s += h;
      ++truth.steps;
      record(q, v);
      V2 q_exact, v_exact;
      for (int i = 0; i < 2; ++i) {
        if (kv[i] == 0.0) {
          q_exact[i] = q[i];
          v_exact[i] = 0.0;
          continue;
        }
        const double rho = std::exp(-0.5 * kv[i] * s);
        q_exact[i] = target[i] - (target[i] - q0[i]) * rho;
        v_exact[i] = v0[i] * rho;
      }
      const V2 tau = control(q, v), tau_exact = control(q_exact, v_exact);
      for (int j = 0; j < 2; ++j) {
        truth.max_torque_error[j] =
            std::max(truth.max_torque_error[j], std::fabs(tau[j] - tau_exact[j]));
      }
    }
    q[joint] = target[joint];
    v[joint] = 0.0;
    kv[joint] = 0.0;
    kp[joint] = 0.0;
    record(q, v);
  }
  record(rest, V2{0.0, 0.0});
  return truth;
}

/// A random arm: masses 0.5-5 kg, lengths 0.1-0.8 m, centre of mass at
/// 0.3-0.7 of the length, inertia 0.5-1.5 times the slender rod's; gravity
/// 0 or 9.81 (half each).
inline ArmParameters RandomArm(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ArmParameters p;
  for (auto& link : p.links) {
    link.mass = 0.5 + 4.5 * unit(rng);
    link.length = 0.1 + 0.7 * unit(rng);
    link.com = (0.3 + 0.4 * unit(rng)) * link.length;
    link.inertia = (0.5 + unit(rng)) * link.mass * link.length * link.length / 12.0;
  }
  p.gravity = unit(rng) < 0.5 ? 0.0 : 9.81;
  return p;
}

/// Random limits for `arm` (payload up to `payload_max`): ranges of 1-6 rad
/// around 0, speed limits 1-5 rad/s, torque limits from 0.1 to 3 times a
/// typical deceleration torque, plus 1.2 times the largest gravity torque.
inline ArmLimits RandomLimits(std::mt19937_64& rng, const ArmParameters& arm, double payload_max) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ArmLimits limits;
  const ArmModel<double> model = multibody::MakeArmModel<double>(arm, payload_max);
  for (int i = 0; i < 2; ++i) {
    limits.position_lower[i] = -(0.5 + 2.5 * unit(rng));
    limits.position_upper[i] = 0.5 + 2.5 * unit(rng);
    limits.velocity[i] = 1.0 + 4.0 * unit(rng);
  }
  const double inertia[2] = {model.alpha + 2.0 * model.beta, model.delta};
  const double gravity[2] = {std::fabs(model.gravity1) + std::fabs(model.gravity2),
                             std::fabs(model.gravity2)};
  for (int i = 0; i < 2; ++i) {
    const double range = limits.position_upper[i] - limits.position_lower[i];
    const double typical = inertia[i] * limits.velocity[i] * limits.velocity[i] / range;
    limits.torque[i] = 1.2 * gravity[i] + (0.1 + 2.9 * unit(rng)) * typical;
  }
  return limits;
}

}  // namespace armguard::safety::test
