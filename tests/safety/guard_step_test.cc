// The guard step (docs/method.md section 5) over whole runs, the guard alone:
// the "plant" follows the guard's own committed segments, which is what the
// guard plans from anyway. Every committed segment is re-checked densely in
// double and every committed state's stop simulated (the invariant), and the
// paper scenario's behaviour is checked.

#include "armguard/systems/safety/guard_step.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "armguard/testing/paper_arm.h"
#include "armguard/tests/safety/segment_oracle.h"

namespace armguard::safety {
namespace {

using test::V2;

using test::PaperReference;

struct Sample {
  double time;
  GuardState state;  // after the step
  GuardStatistics statistics;
};

// Checks the invariant for one committed segment and its end state.
void ExpectVerified(const GuardModel& model, const GuardState& state, const std::string& where) {
  const double payloads[2] = {model.settings.payload_lower, model.settings.payload_upper};
  const test::SegmentReport report = test::DenseSegmentCheck(model, state.segment, payloads, 2);
  ASSERT_TRUE(report.finite) << where;
  // Tolerances: the dense check evaluates the verified segment in double
  // (round-off ~1e-15 relative); sampling can only miss a peak.
  ASSERT_LE(report.torque_ratio, 1.0 + 1e-9) << where;
  ASSERT_LE(report.position_excess, 1e-9) << where;
  ASSERT_LE(report.speed_ratio, 1.0 + 1e-12) << where;
  ASSERT_LE(report.evaluation_mismatch, 1e-9) << where;
  std::string why;
  ASSERT_TRUE(test::StopTrulyValid(model, state.q, state.v, payloads, 2, 1e-8, &why))
      << where << ": committed state's stop: " << why;
}

template <typename Reference>
std::vector<Sample> RunGuard(const GuardModel& model, const Reference& reference, double duration,
                             const V2& q0, const V2& v0, bool check = true) {
  VelocitySearch search(model);
  GuardState state = MakeInitialGuardState(model, q0, v0, 0.0);
  std::vector<Sample> samples;
  const double period = model.settings.period;
  const int count = static_cast<int>(std::lround(duration / period));
  for (int k = 0; k < count; ++k) {
    const double t = k * period;
    GuardStatistics statistics;
    GuardStep(model, &search, t, reference(t), reference(t + period), &state, &statistics);
    samples.push_back({t, state, statistics});
    if (check) {
      ExpectVerified(model, state, "t = " + std::to_string(t) + " " + ToString(statistics.mode));
      if (::testing::Test::HasFatalFailure()) return samples;
    }
  }
  return samples;
}

struct PaperRun {
  double period;
  test::Capacity capacity;
  double lambda;
};

class PaperScenario : public ::testing::TestWithParam<PaperRun> {};

TEST_P(PaperScenario, EverySegmentVerifiedAndTheArmReturnsToTheReference) {
  const PaperRun run = GetParam();
  GuardSettings settings = test::PaperSettings(run.capacity, run.period);
  settings.lambda = run.lambda;
  const GuardModel model = MakeGuardModel(test::PaperArm(), settings);
  const std::vector<Sample> samples =
      RunGuard(model, PaperReference, 4.0, PaperReference(0.0).q, PaperReference(0.0).v);
  if (HasFatalFailure()) return;
  int counts[3] = {0, 0, 0};
  double first_limit = -1.0;
  // Back on the reference: from when on each joint's committed position is
  // within 1 mrad of the reference, to the end; and from when on the
  // committed state equals the reference exactly (both joints, TRACK with a
  // one-period join).
  double back[2] = {-1.0, -1.0};
  double exact = -1.0;
  for (const Sample& s : samples) {
    ++counts[static_cast<int>(s.statistics.mode)];
    EXPECT_EQ(s.statistics.fault, kFaultNone);
    if (first_limit < 0.0 && s.statistics.mode != GuardMode::kTrack) first_limit = s.time;
    const ReferenceSample next = PaperReference(s.time + run.period);
    bool all_exact = true;
    for (int i = 0; i < 2; ++i) {
      if (!(std::fabs(s.state.q[i] - next.q[i]) < 1e-3)) {
        back[i] = -1.0;
      } else if (back[i] < 0.0) {
        back[i] = s.time + run.period;
      }
      all_exact = all_exact && s.state.q[i] == next.q[i] && s.state.v[i] == next.v[i];
    }
    if (!all_exact) {
      exact = -1.0;
    } else if (exact < 0.0) {
      exact = s.time + run.period;
    }
  }
  std::printf(
      "T = %.2f %s lambda %.1f: TRACK %d LIMIT %d BRAKE %d, first non-TRACK at %.2f s, "
      "joints back within 1 mrad at %.2f s and %.2f s, exactly on the reference "
      "from %.2f s\n",
      run.period, run.capacity == test::kHighCapacity ? "high" : "low", run.lambda, counts[0],
      counts[1], counts[2], first_limit, back[0], back[1], exact);
  EXPECT_GT(first_limit, 0.5);
  EXPECT_LT(first_limit, 1.2);  // the reference leaves the valid region by ~1.17 s
  // The reference re-enters the allowed region at ~2.81 s (joint 1) and
  // ~3.24 s (joint 2); both joints back, joint 1 first.
  EXPECT_GT(back[0], 2.8);
  EXPECT_GT(back[1], 3.2);
  EXPECT_LT(back[1], 4.0);
  EXPECT_LE(back[0], back[1]);
  EXPECT_GE(exact, back[1]);
  EXPECT_GT(exact, 0.0);
  EXPECT_LT(exact, 4.0);
  EXPECT_EQ(samples.back().statistics.mode, GuardMode::kTrack);
}

// The work bound (GuardSettings::max_enclosures) is hard and costs
// optimality only: with bounds far below what the paper's LIMIT samples
// use, no sample evaluates more, the bound cuts samples and says so, and
// every committed segment still passes the dense oracle (ExpectVerified).
TEST(GuardWorkBound, NoSampleExceedsItAndEverySegmentStaysVerified) {
  for (int bound : {40, 150}) {
    for (double period : {0.01, 0.2}) {
      GuardSettings settings = test::PaperSettings(test::kHighCapacity, period);
      settings.max_enclosures = bound;
      const GuardModel model = MakeGuardModel(test::PaperArm(), settings);
      const std::vector<Sample> samples =
          RunGuard(model, PaperReference, 4.0, PaperReference(0.0).q, PaperReference(0.0).v);
      if (HasFatalFailure()) return;
      int cut = 0, cut_limit = 0, modes[3] = {0, 0, 0};
      for (const Sample& s : samples) {
        ASSERT_LE(s.statistics.torque_enclosures, bound) << "t = " << s.time;
        ++modes[static_cast<int>(s.statistics.mode)];
        if (s.statistics.budget_cut) {
          ++cut;
          // Cut, yet a verified LIMIT step (anytime: the best candidate so far).
          if (s.statistics.mode == GuardMode::kLimit) ++cut_limit;
        }
      }
      std::printf("bound %d, T = %.2f: TRACK %d LIMIT %d BRAKE %d, cut %d (%d of them LIMIT)\n",
                  bound, period, modes[0], modes[1], modes[2], cut, cut_limit);
      EXPECT_GT(cut, 0) << "bound " << bound << " T " << period;
      EXPECT_GT(modes[0], 0);
      if (bound == 150) {
        EXPECT_GT(cut_limit, 0) << "T " << period;
      }
    }
  }
}

// A search that verifies nothing within first_candidate_enclosures BRAKEs
// (GuardSettings::first_candidate_enclosures): with a bound of 4 the
// paper's runs BRAKE where the default finds a step, and every segment,
// those stops included, is verified by the dense oracle (RunGuard).
TEST(GuardWorkBound, ASearchThatVerifiesNothingSoonBrakesOnTheVerifiedStop) {
  int brakes = 0;
  for (double period : {0.01, 0.2}) {
    GuardSettings settings = test::PaperSettings(test::kHighCapacity, period);
    settings.first_candidate_enclosures = 4;
    const GuardModel model = MakeGuardModel(test::PaperArm(), settings);
    const std::vector<Sample> samples =
        RunGuard(model, PaperReference, 4.0, PaperReference(0.0).q, PaperReference(0.0).v);
    if (HasFatalFailure()) return;
    for (const Sample& s : samples) {
      if (s.statistics.mode != GuardMode::kBrake) continue;
      ++brakes;
      EXPECT_TRUE(s.statistics.budget_cut) << "T " << period << " t = " << s.time;
      EXPECT_EQ(s.statistics.fault, kFaultNone) << "T " << period << " t = " << s.time;
    }
  }
  EXPECT_GT(brakes, 0);
}

// The default bound does not cut the paper's runs: their plans are those of
// the unbounded search.
TEST(GuardWorkBound, TheDefaultDoesNotCutThePaperRuns) {
  for (double period : {0.01, 0.2}) {
    for (test::Capacity capacity : {test::kHighCapacity, test::kLowCapacity}) {
      for (double lambda : {0.0, 0.5}) {
        GuardSettings settings = test::PaperSettings(capacity, period);
        settings.lambda = lambda;
        const GuardModel model = MakeGuardModel(test::PaperArm(), settings);
        const std::vector<Sample> samples = RunGuard(
            model, PaperReference, 4.0, PaperReference(0.0).q, PaperReference(0.0).v, false);
        for (const Sample& s : samples) {
          ASSERT_FALSE(s.statistics.budget_cut)
              << "T " << period << " t = " << s.time << " work " << s.statistics.torque_enclosures;
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Runs, PaperScenario,
                         ::testing::Values(PaperRun{0.01, test::kHighCapacity, 0.0},
                                           PaperRun{0.01, test::kLowCapacity, 0.0},
                                           PaperRun{0.01, test::kHighCapacity, 0.5},
                                           PaperRun{0.2, test::kHighCapacity, 0.0},
                                           PaperRun{0.2, test::kLowCapacity, 0.0},
                                           PaperRun{0.2, test::kHighCapacity, 0.5}));

TEST(PaperScenarioComparison, LowCapacitySlowsEarlierAndThePenaltySmoothsTheVelocity) {
  const auto first_limit = [](const std::vector<Sample>& samples) {
    for (const Sample& s : samples) {
      if (s.statistics.mode != GuardMode::kTrack) return s.time;
    }
    return -1.0;
  };
  const auto variation = [](const std::vector<Sample>& samples) {
    double total = 0.0;
    for (std::size_t k = 1; k < samples.size(); ++k) {
      for (int i = 0; i < 2; ++i)
        total += std::fabs(samples[k].state.v[i] - samples[k - 1].state.v[i]);
    }
    return total;
  };
  for (double period : {0.01, 0.2}) {
    const V2 q0 = PaperReference(0.0).q, v0 = PaperReference(0.0).v;
    const GuardModel high =
        MakeGuardModel(test::PaperArm(), test::PaperSettings(test::kHighCapacity, period));
    const GuardModel low =
        MakeGuardModel(test::PaperArm(), test::PaperSettings(test::kLowCapacity, period));
    GuardSettings smooth_settings = test::PaperSettings(test::kHighCapacity, period);
    smooth_settings.lambda = 0.5;
    const GuardModel smooth = MakeGuardModel(test::PaperArm(), smooth_settings);
    const auto high_run = RunGuard(high, PaperReference, 4.0, q0, v0, false);
    const auto low_run = RunGuard(low, PaperReference, 4.0, q0, v0, false);
    const auto smooth_run = RunGuard(smooth, PaperReference, 4.0, q0, v0, false);
    EXPECT_LT(first_limit(low_run), first_limit(high_run)) << "T = " << period;
    std::printf("T = %.2f: total velocity variation %.3f rad/s (lambda 0) vs %.3f (lambda 0.5)\n",
                period, variation(high_run), variation(smooth_run));
    EXPECT_LT(variation(smooth_run), variation(high_run)) << "T = " << period;
  }
}

// With the penalty (53), a joint resting on its margin-limit while the
// reference lies beyond it is at the constrained optimum: any other next
// velocity moves it away from the target and changes its velocity. So
// between 2.0 s and 2.7 s (both references at least 0.05 rad beyond the
// limits) the guard must hold both joints still at their margin-limits, at
// T = 0.2 s as at 0.01 s, and never brake. (A constant-acceleration step
// alone cannot shed the speed near a limit at T = 0.2 s without reversing:
// it chattered by +-2 rad/s there, and by +-0.09 rad/s at T = 0.01 s.)
TEST(PaperScenarioComparison, WithThePenaltyTheArmRestsAtTheLimitWithoutChatter) {
  for (double period : {0.2, 0.01}) {
    for (test::Capacity capacity : {test::kHighCapacity, test::kLowCapacity}) {
      GuardSettings settings = test::PaperSettings(capacity, period);
      settings.lambda = 0.5;
      const GuardModel model = MakeGuardModel(test::PaperArm(), settings);
      const auto samples =
          RunGuard(model, PaperReference, 4.0, PaperReference(0.0).q, PaperReference(0.0).v);
      if (HasFatalFailure()) return;
      const std::string name =
          "T = " + std::to_string(period) + (capacity == test::kHighCapacity ? " high" : " low");
      double variation = 0.0, farthest = 0.0;
      const Sample* previous = nullptr;
      for (const Sample& s : samples) {
        EXPECT_NE(s.statistics.mode, GuardMode::kBrake) << name << " t = " << s.time;
        const double end = s.time + period;
        if (end < 2.0 - 1e-9 || end > 2.7 + 1e-9) continue;
        for (int i = 0; i < 2; ++i) {
          ASSERT_GT(PaperReference(end).q[i], model.stop_upper[i] + 0.05);
          farthest = std::max(farthest, model.stop_upper[i] - s.state.q[i]);
          if (previous != nullptr) variation += std::fabs(s.state.v[i] - previous->state.v[i]);
        }
        previous = &s;
      }
      std::printf(
          "%s lambda 0.5, 2.0-2.7 s: velocity variation %.4f rad/s, farthest %.2e rad "
          "from the margin-limit\n",
          name.c_str(), variation, farthest);
      EXPECT_LT(variation, 0.5) << name;
      EXPECT_LT(farthest, 0.01) << name;
    }
  }
}

// At T = 0.2 s, 1.14 rad/s towards the limit with 4 cm to go: every
// constant-acceleration step that keeps the whole step inside the limits
// ends at about -2.2 rad/s (its turning point must stay inside), while the
// verified stop settles on the margin-limit within the period. With the
// reference beyond the limit the stop is the better next state for (53).
TEST(GuardStepEdges, NearALimitAtALongPeriodTheStopBeatsAReversingStep) {
  for (double lambda : {0.0, 0.5}) {
    GuardSettings settings = test::PaperSettings(test::kHighCapacity, 0.2);
    settings.lambda = lambda;
    const GuardModel model = MakeGuardModel(test::PaperArm(), settings);
    VelocitySearch search(model);
    const V2 q0{0.0, model.stop_upper[1] - 0.04}, v0{0.0, 1.14};
    GuardState state = MakeInitialGuardState(model, q0, v0, 0.0);
    ReferenceSample now, next;
    now.q = {0.0, 2.5};
    next.q = {0.0, 2.5};
    GuardStatistics statistics;
    GuardStep(model, &search, 0.0, now, next, &state, &statistics);
    EXPECT_EQ(statistics.mode, GuardMode::kLimit) << "lambda " << lambda;
    EXPECT_EQ(statistics.fault, kFaultNone);
    EXPECT_GE(state.v[1], 0.0) << "lambda " << lambda;  // no reversal
    EXPECT_LT(model.stop_upper[1] - state.q[1], 1e-3) << "lambda " << lambda;
    ExpectVerified(model, state, "stop step");
    // The next sample continues from the limit without reversing either.
    GuardStep(model, &search, 0.2, next, next, &state, &statistics);
    EXPECT_NE(statistics.mode, GuardMode::kBrake);
    EXPECT_GE(state.v[1], -1e-3) << "lambda " << lambda;
    EXPECT_LT(model.stop_upper[1] - state.q[1], 1e-3) << "lambda " << lambda;
    ExpectVerified(model, state, "after the stop step");
  }
}

// ---- random long sequences -------------------------------------------------

struct RandomReference {
  int kind = 0;  // 0 sinusoid, 1 random knots (piecewise linear), 2 steps
  V2 centre{}, amplitude{}, omega{}, phase{};
  std::vector<double> knot_times;
  std::vector<V2> knot_values;

  ReferenceSample operator()(double t) const {
    ReferenceSample r;
    if (kind == 0) {
      for (int i = 0; i < 2; ++i) {
        const double x = omega[i] * t + phase[i];
        r.q[i] = centre[i] + amplitude[i] * std::sin(x);
        r.v[i] = amplitude[i] * omega[i] * std::cos(x);
        r.a[i] = -amplitude[i] * omega[i] * omega[i] * std::sin(x);
      }
      return r;
    }
    std::size_t k = 0;
    while (k + 2 < knot_times.size() && t >= knot_times[k + 1]) ++k;
    const double span = knot_times[k + 1] - knot_times[k];
    for (int i = 0; i < 2; ++i) {
      if (kind == 1) {
        const double slope = (knot_values[k + 1][i] - knot_values[k][i]) / span;
        r.q[i] = knot_values[k][i] + slope * (t - knot_times[k]);
        r.v[i] = slope;
      } else {
        r.q[i] = knot_values[k][i];  // a step at each knot
      }
    }
    return r;
  }
};

RandomReference MakeRandomReference(std::mt19937_64& rng, const GuardModel& model,
                                    double duration) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  RandomReference ref;
  ref.kind = static_cast<int>(3.0 * unit(rng)) % 3;
  for (int i = 0; i < 2; ++i) {
    const double lo = model.settings.limits.position_lower[i];
    const double hi = model.settings.limits.position_upper[i];
    ref.centre[i] = 0.5 * (lo + hi) + 0.3 * (hi - lo) * (unit(rng) - 0.5);
    ref.amplitude[i] = (0.3 + 0.6 * unit(rng)) * (hi - lo);  // leaves the region
    ref.omega[i] = 0.5 + 4.0 * unit(rng);
    ref.phase[i] = 6.28 * unit(rng);
  }
  double t = 0.0;
  while (t <= duration + 1.0) {
    ref.knot_times.push_back(t);
    V2 value;
    for (int i = 0; i < 2; ++i) {
      const double lo = model.settings.limits.position_lower[i];
      const double hi = model.settings.limits.position_upper[i];
      value[i] = lo - 0.3 * (hi - lo) + 1.6 * (hi - lo) * unit(rng);
    }
    ref.knot_values.push_back(value);
    t += 0.2 + 1.5 * unit(rng);
  }
  return ref;
}

TEST(GuardStepInvariant, LongRandomSequences) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const long runs = test::RandomCount(12);
  long counts[3] = {0, 0, 0};
  for (long run = 0; run < runs; ++run) {
    const multibody::ArmParameters arm = test::RandomArm(rng);
    GuardSettings settings;
    settings.period = unit(rng) < 0.5 ? 0.01 : 0.05 + 0.15 * unit(rng);
    settings.payload_lower = unit(rng) < 0.5 ? 0.0 : unit(rng);
    settings.payload_upper = settings.payload_lower + (unit(rng) < 0.5 ? 0.0 : 0.3 * unit(rng));
    settings.limits = test::RandomLimits(rng, arm, settings.payload_upper);
    settings.lambda = unit(rng) < 0.5 ? 0.0 : 0.5;
    settings.torque_reserve = unit(rng) < 0.5 ? 0.0 : 0.05;
    settings.check_method = unit(rng) < 0.8 ? CheckMethod::kPath : CheckMethod::kPaperBox;
    const GuardModel model = MakeGuardModel(arm, settings);
    const double duration = std::min(8.0, 1000 * settings.period);
    const RandomReference reference = MakeRandomReference(rng, model, duration);
    // Start at rest in the middle: valid whenever the arm can hold itself.
    V2 q0;
    for (int i = 0; i < 2; ++i) q0[i] = 0.5 * (model.stop_lower[i] + model.stop_upper[i]);
    const auto samples = RunGuard(model, reference, duration, q0, V2{0.0, 0.0});
    if (HasFatalFailure()) {
      ADD_FAILURE() << "run " << run << " (reference kind " << reference.kind << ", T "
                    << settings.period << ")";
      return;
    }
    for (const Sample& s : samples) {
      ++counts[static_cast<int>(s.statistics.mode)];
      ASSERT_EQ(s.statistics.fault, kFaultNone);
    }
  }
  std::printf("random runs: %ld TRACK, %ld LIMIT, %ld BRAKE samples\n", counts[0], counts[1],
              counts[2]);
  EXPECT_GT(counts[1], 0);
}

// ---- faults, the distance-rounded case, the return to TRACK -----------------

class PaperGuard : public ::testing::Test {
 protected:
  GuardModel model_ = MakeGuardModel(test::PaperArm(), test::PaperSettings(test::kHighCapacity));
  VelocitySearch search_{model_};
  GuardStatistics statistics_;

  static void ExpectFinite(const GuardState& state) {
    for (double time : {state.segment.start_time, state.segment.start_time + 0.005,
                        state.segment.start_time + 0.01}) {
      V2 q, v, a;
      EvaluateSegment(state.segment, time, &q, &v, &a);
      for (int i = 0; i < 2; ++i) {
        EXPECT_TRUE(std::isfinite(q[i]) && std::isfinite(v[i]) && std::isfinite(a[i]));
      }
    }
  }
};

TEST_F(PaperGuard, NonFiniteReferenceBrakesAndReportsAFault) {
  GuardState state = MakeInitialGuardState(model_, {0.0, 0.0}, {1.0, -0.5}, 0.0);
  ReferenceSample bad = PaperReference(0.0);
  bad.q[1] = NAN;
  for (int k = 0; k < 5; ++k) {
    GuardStep(model_, &search_, k * 0.01, PaperReference(0.0), bad, &state, &statistics_);
    EXPECT_EQ(statistics_.mode, GuardMode::kBrake);
    EXPECT_EQ(statistics_.fault, kFaultNonFiniteReference);
    ExpectFinite(state);
    ExpectVerified(model_, state, "braking");
  }
  // The stop continues along the same curve.
  EXPECT_EQ(state.segment.kind, SegmentKind::kStop);
  EXPECT_NEAR(state.segment.stop_elapsed, 0.04, 1e-15);
  // Usable input again: the guard leaves BRAKE.
  ReferenceSample good;
  good.q = state.q;
  good.v = {0.0, 0.0};
  GuardStep(model_, &search_, 0.05, good, good, &state, &statistics_);
  EXPECT_NE(statistics_.mode, GuardMode::kBrake);
  EXPECT_EQ(statistics_.fault, kFaultNone);
}

TEST_F(PaperGuard, OutOfRangeAndInfiniteInputsBrake) {
  GuardState state = MakeInitialGuardState(model_, {0.0, 0.0}, {0.0, 0.0}, 0.0);
  ReferenceSample huge = PaperReference(0.0);
  huge.v[0] = 1e7;
  GuardStep(model_, &search_, 0.0, huge, PaperReference(0.01), &state, &statistics_);
  EXPECT_EQ(statistics_.mode, GuardMode::kBrake);
  EXPECT_EQ(statistics_.fault, kFaultReferenceOutOfRange);
  ReferenceSample infinite = PaperReference(0.0);
  infinite.a[1] = -INFINITY;
  GuardStep(model_, &search_, 0.01, PaperReference(0.0), infinite, &state, &statistics_);
  EXPECT_EQ(statistics_.mode, GuardMode::kBrake);
  EXPECT_EQ(statistics_.fault, kFaultNonFiniteReference);
  ExpectFinite(state);
}

TEST_F(PaperGuard, AStateBeyondTheLimitsIsReportedAndBroughtToRestInside) {
  GuardState state = MakeInitialGuardState(model_, {2.5, 0.0}, {1.0, 0.0}, 0.0);
  GuardStep(model_, &search_, 0.0, PaperReference(0.0), PaperReference(0.01), &state, &statistics_);
  EXPECT_EQ(statistics_.mode, GuardMode::kBrake);
  EXPECT_TRUE(statistics_.fault & kFaultStateOutOfLimits);
  ExpectFinite(state);
  EXPECT_LE(state.q[0], model_.stop_upper[0]);
  EXPECT_EQ(state.v[0], 0.0);
  GuardState nan_state = MakeInitialGuardState(model_, {NAN, 0.0}, {0.0, INFINITY}, 0.0);
  GuardStep(model_, &search_, 0.0, PaperReference(0.0), PaperReference(0.01), &nan_state,
            &statistics_);
  EXPECT_TRUE(statistics_.fault & kFaultStateOutOfLimits);
  ExpectFinite(nan_state);
  // Finite but huge: the recovery segment's acceleration must not overflow
  // (found by replaying random inputs through the guard_step fuzz target).
  GuardState huge_state = MakeInitialGuardState(model_, {1.9, -1.2e306}, {1.6, 0.06}, 0.0);
  GuardStep(model_, &search_, 0.0, PaperReference(0.0), PaperReference(0.01), &huge_state,
            &statistics_);
  EXPECT_TRUE(statistics_.fault & kFaultStateOutOfLimits);
  ExpectFinite(huge_state);
}

TEST_F(PaperGuard, AnInvalidInitialStateIsReportedWhenItMustBrake) {
  // 3 rad/s with 5 cm to go: no verified stop exists from here.
  const V2 q0{0.0, model_.stop_upper[1] - 0.05}, v0{0.0, 3.0};
  GuardState state = MakeInitialGuardState(model_, q0, v0, 0.0);
  ReferenceSample bad;
  bad.q = {NAN, 0.0};
  GuardStep(model_, &search_, 0.0, bad, bad, &state, &statistics_);
  EXPECT_EQ(statistics_.mode, GuardMode::kBrake);
  EXPECT_EQ(statistics_.fault, kFaultNonFiniteReference | kFaultUnverifiedStop);
  ExpectFinite(state);
  EXPECT_FALSE(state.verified);
  // A valid initial state is verified by the first sample, silently.
  GuardState good = MakeInitialGuardState(model_, {0.0, 0.0}, {0.5, 0.5}, 0.0);
  EXPECT_FALSE(good.verified);
  GuardStep(model_, &search_, 0.0, bad, bad, &good, &statistics_);
  EXPECT_EQ(statistics_.fault, kFaultNonFiniteReference);
  EXPECT_TRUE(good.verified);
}

// Runs the guard on the paper's reference to `stop_time`, requests a
// controlled stop, and steps `periods` more, checking every segment.
std::vector<Sample> RunThenStop(const GuardModel& model, double stop_time, double time_constant,
                                int periods) {
  VelocitySearch search(model);
  const double period = model.settings.period;
  GuardState state =
      MakeInitialGuardState(model, PaperReference(0.0).q, PaperReference(0.0).v, 0.0);
  GuardStatistics statistics;
  std::vector<Sample> samples;
  const int before = static_cast<int>(std::lround(stop_time / period));
  for (int k = 0; k < before + periods; ++k) {
    if (k == before) RequestControlledStop(model, time_constant, &state);
    const double t = k * period;
    GuardStep(model, &search, t, PaperReference(t), PaperReference(t + period), &state,
              &statistics);
    ExpectVerified(model, state, "t = " + std::to_string(t));
    if (::testing::Test::HasFatalFailure()) break;
    if (k >= before) samples.push_back({t, state, statistics});
  }
  return samples;
}

TEST(GuardStepControlledStop, FromCruiseItComesToRestWhereTheRampEnds) {
  const GuardModel model =
      MakeGuardModel(test::PaperArm(), test::PaperSettings(test::kHighCapacity));
  // At 0.5 s the paper's reference cruises at (2, 1.4) rad/s from (0.5, 1.1),
  // on the reference: the ramp comes to rest at q + 2 v tau.
  const double tau = 0.05;
  const std::vector<Sample> samples = RunThenStop(model, 0.5, tau, 100);
  ASSERT_EQ(samples.size(), 100u);
  const GuardState& end = samples.back().state;
  const ReferenceSample at_request = PaperReference(0.5);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(std::abs(end.v[i]), 1e-6) << "joint " << i + 1;
    EXPECT_NEAR(end.q[i], at_request.q[i] + 2.0 * at_request.v[i] * tau, 1e-6) << "joint " << i + 1;
  }
  // The reference inputs (still moving on) were ignored, and the stop's
  // start was kept though requested again.
  GuardState again = end;
  RequestControlledStop(model, 1.0, &again);
  EXPECT_EQ(again.controlled_stop.time_constant, tau);
  for (const Sample& sample : samples) EXPECT_EQ(sample.statistics.fault, kFaultNone);
}

TEST(GuardStepControlledStop, TowardsANearLimitItEndsInsideTheLimits) {
  const GuardModel model =
      MakeGuardModel(test::PaperArm(), test::PaperSettings(test::kHighCapacity));
  // At 1.1 s joint 1 is at 1.7 rad moving at 2 rad/s towards its limit
  // 2.094: a slow ramp (tau = 0.5 s) would end 2 rad farther, beyond it.
  // The time constant is shortened so that it ends inside
  // (ControlledStopTimeConstant()), and every state stays inside.
  const std::vector<Sample> samples = RunThenStop(model, 1.1, 0.5, 300);
  ASSERT_EQ(samples.size(), 300u);
  EXPECT_LT(samples.front().state.controlled_stop.time_constant, 0.5);
  for (const Sample& sample : samples) {
    for (int i = 0; i < 2; ++i) {
      EXPECT_LE(sample.state.q[i], model.stop_upper[i] + model.settings.position_slack);
      EXPECT_GE(sample.state.q[i], model.stop_lower[i] - model.settings.position_slack);
    }
  }
  for (int i = 0; i < 2; ++i) EXPECT_LT(std::abs(samples.back().state.v[i]), 1e-3);
}

// The shortened time constant: each moving joint comes to rest within
// kControlledStopRoomShare of its room; joints at rest, and joints with
// no room, leave the requested one.
TEST(GuardStepControlledStop, TheTimeConstantKeepsTheRestInsideTheMarginLimits) {
  const double lower[2] = {-1.0, -1.0}, upper[2] = {1.0, 1.0};
  {
    const double q[2] = {0.5, 0.0}, v[2] = {2.0, 0.0};  // rest at 0.5 + 4 tau
    const double tau = ControlledStopTimeConstant(0.5, 2, q, v, lower, upper);
    EXPECT_DOUBLE_EQ(tau, kControlledStopRoomShare * 0.5 / 4.0);
    EXPECT_LE(q[0] + 2.0 * v[0] * tau, upper[0]);
  }
  {
    const double q[2] = {0.0, -0.8}, v[2] = {0.1, -1.0};  // joint 2 towards -1
    EXPECT_DOUBLE_EQ(ControlledStopTimeConstant(0.5, 2, q, v, lower, upper),
                     kControlledStopRoomShare * 0.2 / 2.0);
  }
  {
    const double q[2] = {0.0, 0.0}, v[2] = {0.1, -0.1};  // both end inside
    EXPECT_EQ(ControlledStopTimeConstant(0.5, 2, q, v, lower, upper), 0.5);
  }
  {
    const double q[2] = {1.0, 0.0}, v[2] = {0.5, 0.0};  // on the limit, moving out
    EXPECT_EQ(ControlledStopTimeConstant(0.5, 2, q, v, lower, upper), 0.5);
  }
}

TEST(GuardStepControlledStop, RejectsABadTimeConstant) {
  const GuardModel model =
      MakeGuardModel(test::PaperArm(), test::PaperSettings(test::kHighCapacity));
  GuardState state;
  for (double bad : {0.0, -0.1, double{NAN}, double{INFINITY}}) {
    EXPECT_THROW(RequestControlledStop(model, bad, &state), std::invalid_argument) << bad;
    EXPECT_FALSE(state.stopping);
  }
}

TEST(GuardStepEdges, AStopWhoseEndRoundsOntoTheMarginLimitEndsAtRest) {
  // kv T / 2 = 32 at T = 0.2: e rho(T) = 1e-4 * 1.3e-14, below half an ulp of
  // the margin-limit.
  const GuardModel model =
      MakeGuardModel(test::PaperArm(), test::PaperSettings(test::kHighCapacity, 0.2));
  VelocitySearch search(model);
  const double target = model.stop_upper[1];
  GuardState state = MakeInitialGuardState(model, {0.0, target - 1e-4}, {0.0, 0.016}, 0.0);
  ReferenceSample bad;
  bad.q = {NAN, NAN};
  GuardStatistics statistics;
  GuardStep(model, &search, 0.0, bad, bad, &state, &statistics);
  ASSERT_EQ(statistics.mode, GuardMode::kBrake);
  EXPECT_EQ(state.q[1], target);
  EXPECT_EQ(state.v[1], 0.0);
  ExpectVerified(model, state, "rounded stop");
}

TEST(GuardStepEdges, TrackResumesAfterAJumpAndReachesTheReferenceInBoundedTime) {
  const GuardModel model =
      MakeGuardModel(test::PaperArm(), test::PaperSettings(test::kHighCapacity));
  VelocitySearch search(model);
  GuardState state = MakeInitialGuardState(model, {0.0, 0.0}, {0.0, 0.0}, 0.0);
  ReferenceSample reference;
  reference.q = {0.1, -0.08};  // a step: far more than one period's reach
  GuardStatistics statistics;
  int first_track = -1, on_reference = -1;
  for (int k = 0; k < 200; ++k) {
    GuardStep(model, &search, k * 0.01, reference, reference, &state, &statistics);
    ExpectVerified(model, state, "k = " + std::to_string(k));
    if (statistics.mode == GuardMode::kTrack && first_track < 0) first_track = k;
    if (state.q[0] == reference.q[0] && state.q[1] == reference.q[1] && state.v[0] == 0.0 &&
        state.v[1] == 0.0 && on_reference < 0) {
      on_reference = k;
    }
  }
  std::printf("step of 0.1 rad: TRACK from sample %d, exactly on the reference from sample %d\n",
              first_track, on_reference);
  ASSERT_GE(first_track, 0);
  ASSERT_GE(on_reference, 0);
  EXPECT_LE(on_reference - first_track, model.settings.max_join_periods);
  EXPECT_EQ(statistics.mode, GuardMode::kTrack);
  EXPECT_EQ(statistics.join_periods, 1);
}

}  // namespace
}  // namespace armguard::safety
