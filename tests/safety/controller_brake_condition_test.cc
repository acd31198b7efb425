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

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "armguard/diagrams/galil_brake_condition.h"
#include "armguard/drivers/galil/galil_axis_scaling.h"
#include "armguard/multibody/arm_presets.h"
#include "armguard/systems/primitives/reference_trajectories.h"
#include "armguard/systems/safety/committed_segment.h"
#include "armguard/systems/safety/guard_step.h"
#include "armguard/testing/paper_arm.h"
#include "armguard/testing/trajectory_sample.h"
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
// The controller's brake of the case's axes and watchdog.
diagrams::GalilBrakeCondition BrakeOf(const Case& c) {
  const multibody::ArmLimits& limits = c.settings.limits;
  return diagrams::MakeGalilBrakeCondition(c.arm, PaperHardwareAxes(), limits.position_lower,
                                           limits.position_upper, 0.02, c.watchdog_ms, kLoopMs, 0.0,
                                           0.0);
}

// The case's guard, with or without the condition.
GuardModel ModelOf(const Case& c, bool condition) {
  GuardSettings settings = c.settings;
  // Like for like: with the condition the guard encloses the payload folded
  // (guard_model.h) and its bisections start at the middle
  // (velocity_search.cc), so the run without it does too.
  settings.split_payload = false;
  settings.bisection_probe = false;
  if (condition) {
    settings.controller_brake = BrakeOf(c).condition;
    // The oracle's arm commands the segments' torque on the plant's model.
    settings.controller_brake->command_payload = c.arm.payload;
  }
  return MakeGuardModel(c.arm, settings);
}

Counts RunAndLoseTheLink(bool condition, const Case& c) {
  const diagrams::GalilBrakeCondition brake = BrakeOf(c);
  const GuardModel model = ModelOf(c, condition);
  const GuardSettings& settings = model.settings;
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

// A controlled stop requested as joint 1 nears its margin-limit: the end
// of a 2 s hardware run of the paper's reference
// (tests/cli/armguard_hardware_test.cc,
// RunsTheScenarioOnTheEmulatorAndWritesEveryOutput), with that run's
// condition. Asked for 0.1 s, the stop would come to rest 2.4 mrad beyond
// the margin-limit; in that hardware run the plan then swung at up to
// 0.07 rad/s by the margin-limit until the stop timed out and the motors
// went off on a moving arm. (The guard alone, with its settings taken from
// that scenario file through cli::HardwareOptionsOf(), swung the same way
// from 2.15 s; this replay, its settings written out here, does not, for
// a difference I did not find.)
// RequestControlledStop() shortens the time constant so that the stop
// ends inside (ControlledStopTimeConstant()): it must come to rest there,
// on TRACK.
TEST(ControllerBrakeCondition, AControlledStopNearAMarginLimitComesToRestInsideIt) {
  Case c = PaperHardwareCase();
  // That test's hardware section: the emulator's default axes, a 100 ms
  // watchdog, and the condition with the command line's default tracking
  // allowances (1 mrad, 0.02 rad/s) and the feedback they bound
  // (cli/hardware.cc, HardwareOptionsOf()).
  const double position_allowance = 0.001, velocity_allowance = 0.02;
  const multibody::ArmLimits& limits = c.settings.limits;
  const diagrams::GalilBrakeCondition brake = diagrams::MakeGalilBrakeCondition(
      c.arm, drivers::DefaultGalilAxes(), limits.position_lower, limits.position_upper, 0.02, 100.0,
      kLoopMs, position_allowance, velocity_allowance);
  GuardSettings settings = c.settings;
  settings.feedback_reserve = kDefaultFeedbackReserve;  // the command line's
  settings.controller_brake = brake.condition;
  settings.controller_brake->command_payload = c.arm.payload;
  settings.controller_brake->feedback_torque = diagrams::FeedbackTorqueBound(
      c.arm, settings.payload_lower, settings.payload_upper, {100.0, 100.0}, {20.0, 20.0},
      position_allowance, velocity_allowance);
  const GuardModel model = MakeGuardModel(c.arm, settings);
  VelocitySearch search(model);
  const double period = model.settings.period;
  // The paper's reference as a run samples it, to 2 s.
  const systems::PiecewisePolynomial reference = systems::MakePaperReference();
  const auto sample = [&](double t) { return test::SampleOf(reference, t); };
  GuardState state = MakeInitialGuardState(model, sample(0.0).q, sample(0.0).v, 0.0);
  const int request = 200;
  GuardStatistics statistics;
  for (int k = 0; k < request; ++k) {
    GuardStep(model, &search, k * period, sample(k * period), sample((k + 1) * period), &state,
              &statistics);
  }
  const double tau = 0.1;
  const double room = model.stop_upper[0] - state.q[0];
  ASSERT_GT(state.v[0], 0.0);
  ASSERT_GT(2.0 * state.v[0] * tau, room);  // asked for, it would end beyond
  const double q_start = state.q[0], v_start = state.v[0];
  RequestControlledStop(model, tau, &state);
  const double shortened = kControlledStopRoomShare * room / (2.0 * v_start);
  EXPECT_DOUBLE_EQ(state.controlled_stop.time_constant, shortened);
  const Vec2<double> rest{q_start + 2.0 * v_start * shortened, state.q[1]};
  int track = 0;
  double at_rest_after = -1.0;
  const int periods = 100;  // 1 s
  for (int k = request; k < request + periods; ++k) {
    const double t = k * period;
    // The reference inputs are ignored while stopping.
    GuardStep(model, &search, t, sample(t), sample(t + period), &state, &statistics);
    track += statistics.mode == GuardMode::kTrack;
    const double speed = std::max(std::abs(state.v[0]), std::abs(state.v[1]));
    if (speed >= 1e-4) at_rest_after = -1.0;
    if (speed < 1e-4 && at_rest_after < 0.0) at_rest_after = (k + 1 - request) * period;
    for (int i = 0; i < 2; ++i) {
      ASSERT_LE(state.q[i], model.check_upper[i]) << "t = " << t;
      ASSERT_GE(state.q[i], model.check_lower[i]) << "t = " << t;
    }
  }
  std::printf(
      "stop from %.6f rad at %.4f rad/s: tau %.4f s, at rest after %.2f s, %d of %d TRACK\n",
      q_start, v_start, shortened, at_rest_after, track, periods);
  EXPECT_EQ(track, periods);
  EXPECT_GE(at_rest_after, 0.0);
  EXPECT_LE(at_rest_after, 0.5);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(state.q[i], rest[i], 1e-6) << "joint " << i + 1;
}

}  // namespace
}  // namespace armguard::safety
