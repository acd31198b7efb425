// The N-joint guard's controller-brake condition
// (systems/safety/chain_controller_brake.h): its interval solve against
// MPFR solutions of sampled members, its verdicts against the brake program
// run on the emulated controller braking a densely integrated arm, and the
// guard keeping it on every segment it commits.
#include "armguard/systems/safety/chain_controller_brake.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "armguard/diagrams/chain_brake_condition.h"
#include "armguard/drivers/galil/chain_brake_program.h"
#include "armguard/multibody/chain_presets.h"
#include "armguard/systems/safety/chain_controller_brake_condition.h"
#include "armguard/systems/safety/chain_guard_step.h"
#include "armguard/systems/safety/chain_segment.h"
#include "armguard/systems/safety/interval_linear_system.h"
#include "armguard/testing/chain_brake_run.h"
#include "armguard/testing/chain_sinusoid.h"
#include "armguard/testing/random_count.h"
#include "armguard/tests/common/allocation_counter.h"
#include "armguard/tests/multibody/mpfr_oracle.h"

namespace armguard::safety {
namespace {

using multibody::Interval;
using multibody::JointMatrix;
using multibody::JointVector;
using multibody::SerialChain;
using multibody::test::Real;

// The solution of a x = b by Gaussian elimination with partial pivoting in
// 192-bit arithmetic (the oracle: its rounding is far below a double's).
std::vector<Real> SolveExactly(int n, std::vector<std::vector<Real>> a, std::vector<Real> b) {
  for (int column = 0; column < n; ++column) {
    int pivot = column;
    for (int i = column + 1; i < n; ++i) {
      if (std::abs(a[i][column].ToDouble()) > std::abs(a[pivot][column].ToDouble())) pivot = i;
    }
    std::swap(a[pivot], a[column]);
    std::swap(b[pivot], b[column]);
    for (int i = column + 1; i < n; ++i) {
      const Real factor = a[i][column] / a[column][column];
      for (int j = column; j < n; ++j) a[i][j] = a[i][j] - factor * a[column][j];
      b[i] = b[i] - factor * b[column];
    }
  }
  std::vector<Real> x(n);
  for (int i = n - 1; i >= 0; --i) {
    Real sum = b[i];
    for (int j = i + 1; j < n; ++j) sum = sum - a[i][j] * x[j];
    x[i] = sum / a[i][i];
  }
  return x;
}

// A point of [lower, upper], ends included.
double PointOf(const Interval& x, std::mt19937_64& rng) {
  const double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
  if (u < 0.1) return multibody::Lower(x);
  if (u > 0.9) return multibody::Upper(x);
  return multibody::Lower(x) + (u - 0.1) / 0.8 * multibody::Width(x);
}

// Random systems like the delay's: A0 symmetric positive definite (a mass
// matrix, condition numbers up to about 10^3), A1 of rank <= 3 (a point
// payload's J^T J), every entry widened by up to 1e-3 of its row's scale,
// the parameter an interval of up to 0.3 around 1. Every member sampled
// (each entry at its own point, the parameter at one) has its exact
// solution inside the enclosure.
TEST(IntervalLinearSystem, EnclosesTheSolutionOfEveryMemberAgainstMpfr) {
  std::mt19937_64 rng(20261225);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const long systems = test::RandomCount(400);
  long enclosed = 0, members = 0;
  for (long s = 0; s < systems; ++s) {
    const int n = 1 + static_cast<int>(s % 8);
    AffineLinearSystem system;
    double j_rows[3][8];
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < n; ++j) j_rows[k][j] = 2.0 * unit(rng) - 1.0;
    }
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j <= i; ++j) {
        double entry = 0.0;
        for (int k = 0; k < n; ++k) {
          // B B^T with B's columns scaled down: small eigenvalues.
          const double bik = (2.0 * unit(rng) - 1.0) * std::pow(0.3, k);
          const double bjk = (2.0 * unit(rng) - 1.0) * std::pow(0.3, k);
          entry += bik * bjk;
        }
        if (i == j) entry = std::abs(entry) + 1e-3;
        double payload = 0.0;
        for (int k = 0; k < 3; ++k) payload += j_rows[k][i] * j_rows[k][j];
        const double width = 1e-3 * unit(rng) * (std::abs(entry) + 1e-3);
        system.a0[i][j] = system.a0[j][i] = Interval(entry - width, entry + width);
        system.a1[i][j] = system.a1[j][i] = Interval(payload);
      }
      const double b = 2.0 * unit(rng) - 1.0, width = 1e-3 * unit(rng);
      system.b0[i] = Interval(b - width, b + width);
      system.b1[i] = Interval(0.1 * (2.0 * unit(rng) - 1.0));
    }
    const double p = 1.0 + 0.1 * (2.0 * unit(rng) - 1.0), half = 0.15 * unit(rng);
    system.p = Interval(p - half, p + half);
    JointVector<Interval> x{};
    if (!EncloseLinearSolutions(n, system, &x)) continue;
    ++enclosed;
    for (int m = 0; m < 20; ++m) {
      const Real pm = PointOf(system.p, rng);
      std::vector<std::vector<Real>> a(n, std::vector<Real>(n));
      std::vector<Real> b(n);
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          a[i][j] = Real(PointOf(system.a0[i][j], rng)) + pm * Real(PointOf(system.a1[i][j], rng));
        }
        b[i] = Real(PointOf(system.b0[i], rng)) + pm * Real(PointOf(system.b1[i], rng));
      }
      const std::vector<Real> exact = SolveExactly(n, a, b);
      ++members;
      for (int i = 0; i < n; ++i) {
        ASSERT_TRUE(multibody::test::AtOrBelow(multibody::Lower(x[i]), exact[i].get()) &&
                    multibody::test::AtOrAbove(multibody::Upper(x[i]), exact[i].get()))
            << "system " << s << " (" << n << " unknowns), member " << m << ", x" << i << " = "
            << exact[i].ToDouble() << " outside [" << multibody::Lower(x[i]) << ", "
            << multibody::Upper(x[i]) << "]";
      }
    }
  }
  std::printf("%ld of %ld systems enclosed; %ld members inside their enclosures\n", enclosed,
              systems, members);
  EXPECT_GE(enclosed, systems * 8 / 10);  // the solve is not one that always gives up
  // A matrix that holds a singular member cannot be enclosed.
  AffineLinearSystem singular;
  singular.a0[0][0] = singular.a0[1][1] = Interval(1.0);
  singular.a0[0][1] = singular.a0[1][0] = Interval(0.9, 1.1);
  singular.b0[0] = singular.b0[1] = Interval(1.0);
  JointVector<Interval> x{};
  EXPECT_FALSE(EncloseLinearSolutions(2, singular, &x));
}

std::vector<double> TorqueLimits(const SerialChain& chain) {
  std::vector<double> limits;
  for (const auto& l : chain.limits) limits.push_back(l.torque);
  return limits;
}

// The check's parameters for `chain`'s brake program on its axes, as the
// hardware diagram makes them (diagrams/chain_brake_condition.h).
struct BrakeSetup {
  std::vector<drivers::GalilAxisScaling> axes;
  drivers::ChainBrakeConstants constants;
  drivers::ChainBrakeProgram program;
  ChainControllerBrakeParameters parameters;
};

BrakeSetup SetupFor(const SerialChain& chain) {
  BrakeSetup s;
  s.axes = drivers::GalilAxesForTorques(TorqueLimits(chain));
  s.constants = drivers::MakeChainBrakeConstants(chain, s.axes);
  s.program = drivers::MakeChainBrakeProgram(chain, s.constants);
  s.parameters = diagrams::ChainControllerBrakeParametersOf(s.constants, s.program, s.axes, 40.0);
  return s;
}

std::string StateText(int n, const testing::BrakeOutcome& o, const JointVector<double>& a) {
  std::string text;
  char field[96];
  for (int j = 0; j < n; ++j) {
    std::snprintf(field, sizeof(field), "\n  joint %d: q %.6f v %.6f a %.4f", j + 1,
                  o.q_last_command[j], o.v_last_command[j], a[j]);
    text += field;
  }
  return text;
}

// Moving states (each joint at up to `speed_share` of its speed limit, in
// a random direction, somewhere between its limits) with a held command of
// up to `acceleration` rad/s^2 per joint: the emulated controller's program
// brakes the densely integrated arm after the host falls silent, and the
// check is asked about the state at the host's last command. Every state
// it covers must be braked to rest short of every joint limit. Returns how
// many it covered.
int ExpectCoveredStatesBrakeShortOfTheLimits(const SerialChain& arm, int states, double speed_share,
                                             double acceleration, std::mt19937_64& rng) {
  const int n = arm.size();
  const BrakeSetup setup = SetupFor(arm);
  const multibody::CanonicalChain canonical = multibody::MakeCanonicalChain(arm);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int covered = 0, reached = 0, reached_uncovered = 0;
  double closest = 1e9;
  for (int k = 0; k < states; ++k) {
    JointVector<double> q{}, v{}, a{};
    for (int j = 0; j < n; ++j) {
      const auto& l = arm.limits[j];
      v[j] = speed_share * l.velocity * (2.0 * unit(rng) - 1.0);
      a[j] = acceleration * (2.0 * unit(rng) - 1.0);
      // The run drives the arm to q over testing::kBrakeApproachSeconds
      // first: that approach stays 0.05 rad inside the limits too.
      const double behind = v[j] * testing::kBrakeApproachSeconds;
      const double lower = l.position_lower + 0.05 + std::max(0.0, behind);
      const double upper = l.position_upper - 0.05 + std::min(0.0, behind);
      q[j] = lower + (upper - lower) * unit(rng);
    }
    const testing::BrakeOutcome o =
        testing::Brake(arm, setup.constants, setup.program.text, setup.axes, q, v, true, a);
    HeldChainCommand held;
    held.payload = arm.payload;
    for (int j = 0; j < n; ++j) {
      held.q[j] = Interval(o.q_last_command[j]);
      held.v[j] = Interval(o.v_last_command[j]);
      held.a[j] = Interval(a[j]);
    }
    long evaluations = 0;
    const ControllerBrakeVerdict verdict = CheckChainControllerBrake(
        canonical, Interval(arm.payload), setup.parameters, held, 100000, &evaluations);
    const bool short_of_limits = o.closest > 0.0 && o.at_rest && !o.timed_out;
    if (!short_of_limits) ++reached;
    if (verdict == ControllerBrakeVerdict::kCovered) {
      ++covered;
      closest = std::min(closest, o.closest);
      EXPECT_TRUE(short_of_limits)
          << arm.name << " state " << k << ": covered, but joint " << o.closest_joint + 1
          << " came within " << o.closest << " rad of its limit (at rest: " << o.at_rest << ")"
          << StateText(n, o, a);
    } else if (!short_of_limits) {
      ++reached_uncovered;
    }
  }
  std::printf(
      "%s, speeds up to %.1f of the limits, held accelerations up to %.0f rad/s^2: %d of %d "
      "states covered, all braked short of the limits (closest %.4f rad); %d of the %d others "
      "reached a limit or did not come to rest\n",
      arm.name.c_str(), speed_share, acceleration, covered, states, closest, reached_uncovered,
      states - covered);
  EXPECT_EQ(reached, reached_uncovered);
  return covered;
}

TEST(ChainControllerBrake, ItsCoveredStatesAreBrakedShortOfTheLimitsByTheProgram) {
  std::mt19937_64 rng(20261225);
  SerialChain puma = multibody::Puma560Chain();
  puma.payload = 1.0;
  SerialChain planar3 = multibody::Planar3Chain();
  planar3.payload = 0.3;
  const int states = static_cast<int>(test::RandomCount(120));
  // Fast states near the limits: some are covered, some reach a limit, so
  // the check answers both ways and the oracle can tell. Slow states:
  // nearly every one is covered.
  for (const SerialChain* arm : {&puma, &planar3}) {
    const int fast = ExpectCoveredStatesBrakeShortOfTheLimits(*arm, states, 1.0, 20.0, rng);
    EXPECT_GT(fast, 0) << arm->name;
    EXPECT_LT(fast, states) << arm->name;
    EXPECT_GE(ExpectCoveredStatesBrakeShortOfTheLimits(*arm, states, 0.2, 2.0, rng), states * 3 / 4)
        << arm->name;
  }
}

// The guard with the condition, on a reference that leaves the limits
// (testing/chain_sinusoid.h, its frequencies times `pace`), started on it:
// at a random instant of every `stride`-th segment it commits (all but
// BRAKE periods it reports as not keeping the condition), the arm off the
// plan by up to the condition's allowances and the controller's command
// there (the segment's acceleration plus its feedback at that error) held
// when the link is lost, the program on the emulated controller brakes
// the dense arm to rest short of every limit. The plant's payload is the
// controller's and the program's (the check's premise). No sample
// allocates.
// Samples over which the guard must have moved the arm.
constexpr int kMovingWindow = 600;

void ExpectTheGuardsSegmentsKeepTheBrake(const SerialChain& arm, int samples, int stride,
                                         double pace, std::mt19937_64& rng) {
  const int n = arm.size();
  const BrakeSetup setup = SetupFor(arm);
  ChainGuardSettings settings;
  settings.period = 0.01;
  settings.margin = 0.05;
  settings.torque_reserve = 0.2;
  settings.payload_lower = settings.payload_upper = arm.payload;
  settings.max_enclosures = 3000;
  ChainControllerBrakeCondition condition;
  condition.brake = setup.parameters;
  condition.position_allowance = 0.001;
  condition.velocity_allowance = 0.02;
  for (int j = 0; j < n; ++j) {
    condition.kv[j] = 20.0;
    condition.kp[j] = 100.0;
  }
  condition.command_payload = arm.payload;
  settings.controller_brake = condition;
  const ChainGuardModel model = MakeChainGuardModel(arm, settings);
  testing::ChainSinusoid reference = testing::MakeChainSinusoid(arm, rng);
  for (int j = 0; j < n; ++j) reference.omega[j] *= pace;
  auto sample = [&](double t) {
    ChainReferenceState r;
    reference.Evaluate(t, &r.q, &r.v);
    return r;
  };
  const ChainReferenceState start = sample(0.0);
  ChainGuardState state = MakeInitialChainGuardState(model, start.q, start.v, 0.0);
  ChainGuardStatistics statistics;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int modes[3] = {0, 0, 0}, unverified = 0, braked = 0, skipped = 0, moving = 0;
  long brake_checks = 0;
  double closest = 1e9;
  for (int k = 0; k < samples; ++k) {
    const double t = k * settings.period;
    const ChainReferenceState now = sample(t), next = sample(t + settings.period);
    // The sample, the condition's checks among its work, allocates nothing.
    g_allocations = 0;
    g_counting = true;
    ChainGuardStep(model, t, now, next, &state, &statistics);
    g_counting = false;
    ASSERT_EQ(g_allocations.load(), 0) << arm.name << " sample " << k;
    brake_checks += statistics.brake_checks;
    ++modes[static_cast<int>(statistics.mode)];
    if (k < kMovingWindow && statistics.mode != GuardMode::kBrake) ++moving;
    ASSERT_EQ(statistics.fault, kFaultNone) << arm.name << " sample " << k;
    if (statistics.brake_unverified) ++unverified;
    if (k % stride != 0 || statistics.brake_unverified) continue;
    JointVector<double> q{}, v{}, a{};
    EvaluateChainSegment(state.segment, t + unit(rng) * settings.period, &q, &v, &a);
    bool inside = true;
    for (int j = 0; j < n; ++j) {
      const double dq = condition.position_allowance * (2.0 * unit(rng) - 1.0);
      const double dv = condition.velocity_allowance * (2.0 * unit(rng) - 1.0);
      // The plant is off the plan by (dq, dv); the controller's feedback
      // pulls it back.
      q[j] += dq;
      v[j] += dv;
      a[j] -= condition.kp[j] * dq + condition.kv[j] * dv;
      const double behind = q[j] - v[j] * testing::kBrakeApproachSeconds;
      inside = inside && behind > arm.limits[j].position_lower + 0.01 &&
               behind < arm.limits[j].position_upper - 0.01;
    }
    if (!inside) {  // the run's constant-speed approach would start beyond a limit
      ++skipped;
      continue;
    }
    const testing::BrakeOutcome o =
        testing::Brake(arm, setup.constants, setup.program.text, setup.axes, q, v, true, a);
    ++braked;
    closest = std::min(closest, o.closest);
    EXPECT_TRUE(o.closest > 0.0 && o.at_rest && !o.timed_out)
        << arm.name << " sample " << k << " (mode " << static_cast<int>(statistics.mode)
        << "): joint " << o.closest_joint + 1 << " came within " << o.closest << " rad of its limit"
        << StateText(n, o, a);
  }
  std::printf(
      "%s: TRACK/LIMIT/BRAKE %d/%d/%d (%d BRAKE periods not keeping the condition); %d "
      "committed states braked after a lost link, all short of the limits (closest %.4f rad), "
      "%d skipped\n",
      arm.name.c_str(), modes[0], modes[1], modes[2], unverified, braked, closest, skipped);
  EXPECT_GE(braked, samples / stride / 2) << arm.name;
  EXPECT_GT(brake_checks, samples) << arm.name;  // the condition was checked
  // The condition costs motion, not all of it: over the first 6 s (past
  // them planar3, its first joints at a sixth to a quarter of the
  // reference's speed, brakes all but throughout: docs/method.md section 8,
  // "Not covered").
  EXPECT_GT(moving, std::min(samples, kMovingWindow) / 4) << arm.name;
}

TEST(ChainControllerBrake, TheAllocationCounterCountsInThisExecutable) {
  g_allocations = 0;
  g_counting = true;
  std::vector<double>* p = new std::vector<double>(3);
  g_counting = false;
  delete p;
  EXPECT_EQ(g_allocations.load(), 2);  // the vector and its elements
}

TEST(ChainControllerBrake, EverySegmentTheGuardCommitsIsOneTheBrakeStopsFrom) {
  const int samples = static_cast<int>(test::RandomCount(600));
  // Each arm its own draws: the other's run does not move its reference.
  std::mt19937_64 puma_rng(20261226);
  SerialChain puma = multibody::Puma560Chain();
  puma.payload = 1.0;
  ExpectTheGuardsSegmentsKeepTheBrake(puma, samples, 4, 1.0, puma_rng);
  // planar3 at a quarter of the pace: on the full-pace reference the
  // condition keeps it braking nearly throughout (TRACK/LIMIT/BRAKE
  // 0/9/591 at this seed; docs/method.md section 8, "Not covered").
  std::mt19937_64 planar3_rng(20261227);
  SerialChain planar3 = multibody::Planar3Chain();
  planar3.payload = 0.3;
  ExpectTheGuardsSegmentsKeepTheBrake(planar3, samples, 4, 0.25, planar3_rng);
}

}  // namespace
}  // namespace armguard::safety
