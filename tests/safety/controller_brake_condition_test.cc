// The guard's controller-brake condition (controller_brake_condition.h,
// docs/method.md section 7) against the independent oracle: the guard runs
// the paper hardware scenario and the hard one with the condition on (the
// arm follows its committed segments), and at the start, middle and end of
// every period it commits keeping the condition the link is lost: the arm
// holds the torque of that instant (on the plant's model) for the shortest
// and for the longest delay of the controller, then the brake program runs
// (tests/common/brake_program_simulation.h, dense and discrete). No loss may
// reach a joint limit, and every one must end at rest with the motors off.
// Periods the guard reports not verified (BRAKE) are simulated and
// reported, not asserted. The same runs without the condition measure what
// it costs in tracking.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "armguard/diagrams/galil_brake_condition.h"
#include "armguard/multibody/arm_presets.h"
#include "armguard/systems/safety/committed_segment.h"
#include "armguard/systems/safety/guard_step.h"
#include "armguard/testing/paper_arm.h"
#include "armguard/tests/common/brake_program_simulation.h"

namespace armguard::safety {
namespace {

// The heartbeat timeout of the hardware scenarios (cli/scenarios/*_hardware.yaml,
// hardware.controller_brake.watchdog_ms).
constexpr double kWatchdogMs = 30.0;
constexpr double kLoopMs = 4.0;

// cli/scenarios/paper_hardware.yaml's axes.
std::array<drivers::GalilAxisScaling, 2> PaperHardwareAxes() {
  std::array<drivers::GalilAxisScaling, 2> axes;
  axes[0] = {'A', 260760.5855, 0.6, 0.5, 1, 0.0, 0.0, 9.998};
  axes[1] = {'B', 260760.5855, 0.6, 0.2, -1, 0.0, 0.0, 9.998};
  return axes;
}

struct Counts {
  int modes[3] = {0, 0, 0};
  int unverified = 0;
  int losses = 0;              // link losses on periods that keep the condition
  int unverified_losses = 0;   // ... on BRAKE periods not verified to keep it
  int unverified_reached = 0;  // of those, how many reached a limit
  double squared_error = 0.0;
  int samples = 0;
};

// A scenario for the guard: its settings (without the condition), the arm
// it drives (the brake program's model and the oracle's plant), the
// reference and the run's length.
struct Case {
  GuardSettings settings;
  multibody::ArmParameters arm;
  ReferenceSample (*reference)(double);
  double duration;
  bool start_at_rest = false;        // else on the reference
  double watchdog_ms = kWatchdogMs;  // the controller's heartbeat timeout
};

// The guard over the case's run, with (condition true) or without the
// controller-brake condition; every period the guard commits while the
// condition is kept (TRACK and LIMIT, and BRAKE periods reported kept) gets
// link losses at its start, middle and end, each with the shortest and the
// longest delay.
Counts RunAndLoseTheLink(bool condition, const Case& c) {
  const auto axes = PaperHardwareAxes();
  const multibody::ArmLimits& limits = c.settings.limits;
  const diagrams::GalilBrakeCondition brake =
      diagrams::MakeGalilBrakeCondition(c.arm, axes, limits.position_lower, limits.position_upper,
                                        0.02, c.watchdog_ms, kLoopMs, 0.0, 0.0);
  GuardSettings settings = c.settings;
  // Like for like: with the condition the guard encloses the payload folded
  // (guard_model.h), so the run without it does too.
  settings.split_payload = false;
  if (condition) {
    settings.controller_brake = brake.condition;
    // The oracle's arm commands the segments' torque on the plant's model.
    settings.controller_brake->command_payload = c.arm.payload;
  }
  const GuardModel model = MakeGuardModel(c.arm, settings);
  const auto plant = multibody::MakeArmModel(c.arm, c.arm.payload);
  VelocitySearch search(model);
  const Vec2<double> v0 = c.start_at_rest ? Vec2<double>{0.0, 0.0} : c.reference(0.0).v;
  GuardState state = MakeInitialGuardState(model, c.reference(0.0).q, v0, 0.0);
  Counts counts;
  const double period = settings.period;
  const int samples = static_cast<int>(std::lround(c.duration / period));
  const double longest_delay = (c.watchdog_ms + 2.0 * kLoopMs) * 1e-3;
  for (int k = 0; k < samples; ++k) {
    const double t = k * period;
    GuardStatistics statistics;
    GuardStep(model, &search, t, c.reference(t), c.reference(t + period), &state, &statistics);
    ++counts.modes[static_cast<int>(statistics.mode)];
    if (statistics.brake_unverified) ++counts.unverified;
    const ReferenceSample next = c.reference(t + period);
    for (int i = 0; i < 2; ++i) {
      counts.squared_error += (state.q[i] - next.q[i]) * (state.q[i] - next.q[i]);
    }
    ++counts.samples;
    for (const double fraction : {0.0, 0.5, 1.0}) {
      Vec2<double> q, v, a;
      EvaluateSegment(state.segment, t + fraction * period, &q, &v, &a);
      const auto torque = multibody::InverseDynamics(plant, q, v, a);
      for (const double delay : {kLoopMs * 1e-3, longest_delay}) {
        const armguard::test::BrakeOutcome outcome = armguard::test::SimulateBrakeProgram(
            c.arm, brake.constants, brake.condition.brake, {q[0], q[1], v[0], v[1]},
            {torque[0], torque[1]}, delay, kLoopMs * 1e-3);
        // A BRAKE period the condition was not verified on, and every
        // period of a run without it, is simulated too, and reported, not
        // asserted: nothing claims it is covered.
        if (!condition || statistics.brake_unverified) {
          ++counts.unverified_losses;
          if (outcome.reached_limit) ++counts.unverified_reached;
          continue;
        }
        ++counts.losses;
        EXPECT_FALSE(outcome.reached_limit)
            << "link lost at t = " << t + fraction * period << " (q = " << q[0] << ", " << q[1]
            << ", v = " << v[0] << ", " << v[1] << "), delay " << delay;
        EXPECT_TRUE(outcome.motors_off) << "not at rest before the timeout, t = " << t;
        if (::testing::Test::HasFailure()) return counts;
      }
    }
  }
  return counts;
}

double Rms(const Counts& c) { return std::sqrt(c.squared_error / (2.0 * c.samples)); }

// The condition costs little tracking where the brake covers the motion:
// as many TRACK samples within 10 % and an RMS distance to the reference
// within 10 % of the run without it.
void ExpectTrackingKept(const Counts& with, const Counts& without) {
  EXPECT_GE(with.modes[0], 0.9 * without.modes[0]);
  EXPECT_LE(Rms(with), 1.1 * Rms(without));
}

void Report(const std::string& name, const Counts& c) {
  std::printf(
      "[ brake    ] %s: TRACK %d LIMIT %d BRAKE %d (%d not verified to keep the condition), "
      "RMS distance to the reference %.4f rad; link losses %d, none reached a limit; on the "
      "periods not verified %d, %d reached a limit\n",
      name.c_str(), c.modes[0], c.modes[1], c.modes[2], c.unverified, Rms(c), c.losses,
      c.unverified_losses, c.unverified_reached);
}

// cli/scenarios/paper_hardware.yaml's guard: the paper's run with the
// margin (0.05 rad, beyond the brake's 0.02) and torque reserve of a real
// servo loop.
Case PaperHardwareCase() {
  Case c;
  c.settings = test::PaperSettings(test::kHighCapacity, 0.01);
  c.settings.margin = 0.05;
  c.settings.lambda = 0.5;
  c.settings.torque_reserve = 0.2;
  c.arm = multibody::PaperArmParameters();
  c.reference = test::PaperReference;
  c.duration = 4.0;
  return c;
}

TEST(ControllerBrakeCondition, LinkLostAnywhereOnThePaperRunNeverReachesALimit) {
  const Case c = PaperHardwareCase();
  const Counts with = RunAndLoseTheLink(true, c);
  const Counts without = RunAndLoseTheLink(false, c);
  Report("paper run, condition on", with);
  Report("paper run, condition off", without);
  EXPECT_GT(with.losses, 1000);  // the claim is tested on many states
  ExpectTrackingKept(with, without);
}

// With a 100 ms watchdog the brake alone does not cover the paper run:
// some losses without the condition reach a limit (the oracle sees the
// difference the condition makes), none with it; the guard then keeps the
// arm farther from the limits at speed, which costs tracking (reported).
TEST(ControllerBrakeCondition, WithA100msWatchdogTheConditionIsWhatKeepsTheLimits) {
  Case c = PaperHardwareCase();
  c.watchdog_ms = 100.0;
  const Counts with = RunAndLoseTheLink(true, c);
  const Counts without = RunAndLoseTheLink(false, c);
  Report("paper run, 100 ms watchdog, condition on", with);
  Report("paper run, 100 ms watchdog, condition off", without);
  EXPECT_GT(with.losses, 1000);
  EXPECT_GT(without.unverified_reached, 0);
}

// cli/scenarios/hard_hardware.yaml's reference: sinusoids of 2.6 and 2.4
// rad amplitude (the limits are at 2.09 rad) at 0.15 and 0.17 Hz, which
// arrive at the limits at 1.5-1.9 rad/s; the arm starts at rest at 0.
ReferenceSample HardReference(double t) {
  ReferenceSample r;
  const double amplitude[2] = {2.6, 2.4};
  const double w[2] = {2.0 * M_PI * 0.15, 2.0 * M_PI * 0.17};
  for (int i = 0; i < 2; ++i) {
    r.q[i] = amplitude[i] * std::sin(w[i] * t);
    r.v[i] = amplitude[i] * w[i] * std::cos(w[i] * t);
    r.a[i] = -amplitude[i] * w[i] * w[i] * std::sin(w[i] * t);
  }
  return r;
}

TEST(ControllerBrakeCondition, LinkLostAnywhereOnTheHardRunNeverReachesALimit) {
  Case c = PaperHardwareCase();
  c.settings.period = 0.005;
  c.settings.payload_lower = 0.2;
  c.settings.payload_upper = 1.0;
  c.arm.payload = 0.6;
  c.reference = HardReference;
  c.duration = 10.0;
  c.start_at_rest = true;  // the hard scenario's initial state
  const Counts with = RunAndLoseTheLink(true, c);
  const Counts without = RunAndLoseTheLink(false, c);
  Report("hard run, condition on", with);
  Report("hard run, condition off", without);
  EXPECT_GT(with.losses, 1000);
  ExpectTrackingKept(with, without);
}

}  // namespace
}  // namespace armguard::safety
