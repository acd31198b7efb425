// The search for the next velocity (docs/method.md section 4): it returns only
// verified-valid next states (re-checked densely in double and by
// simulating the end state's stop), its lower bound is a true lower bound
// of the objective over the valid velocities (brute-force grid), and the
// one-period box contains every valid velocity.

#include "armguard/systems/safety/velocity_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "armguard/systems/safety/stop_check.h"
#include "armguard/systems/safety/transition_check.h"
#include "armguard/testing/paper_arm.h"
#include "armguard/tests/safety/segment_oracle.h"

namespace armguard::safety {
namespace {

using test::V2;

struct Problem {
  GuardModel model;
  V2 q{}, v{}, target{};
};

// A random arm and a random valid committed state; a target position near
// or beyond the limits (where the search matters).
bool MakeProblem(std::mt19937_64& rng, Problem* problem,
                 int first_candidate_enclosures = kDefaultFirstCandidateEnclosures) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const multibody::ArmParameters arm = test::RandomArm(rng);
  GuardSettings settings;
  settings.first_candidate_enclosures = first_candidate_enclosures;
  settings.period = unit(rng) < 0.5 ? 0.01 : 0.2 * unit(rng) + 0.005;
  settings.payload_lower = unit(rng) < 0.5 ? 0.0 : unit(rng);
  settings.payload_upper = settings.payload_lower + (unit(rng) < 0.5 ? 0.0 : 0.5 * unit(rng));
  settings.limits = test::RandomLimits(rng, arm, settings.payload_upper);
  settings.lambda = unit(rng) < 0.5 ? 0.0 : unit(rng);
  settings.torque_reserve = unit(rng) < 0.7 ? 0.0 : 0.05;
  problem->model = MakeGuardModel(arm, settings);
  const GuardModel& model = problem->model;
  for (int i = 0; i < 2; ++i) {
    const double lo = model.stop_lower[i], hi = model.stop_upper[i];
    problem->q[i] = lo + (hi - lo) * unit(rng);
    problem->v[i] = model.velocity_limit[i] * (2.0 * unit(rng) - 1.0);
    problem->target[i] = lo - 0.5 + (hi - lo + 1.0) * unit(rng);
  }
  CheckCounters counters;
  return CheckStopPoint(model, problem->q, problem->v, CheckMethod::kPath, 32, &counters) ==
         Verdict::kValid;
}

TEST(VelocitySearch, ReturnsOnlyVerifiedValidNextStates) {
  std::mt19937_64 rng(38);
  const long count = test::RandomCount(600);
  long found = 0, tried = 0, optimal = 0;
  for (long k = 0; k < count; ++k) {
    Problem problem;
    if (!MakeProblem(rng, &problem)) continue;
    ++tried;
    const GuardModel& model = problem.model;
    CheckCounters counters;
    const TransitionStart start = MakeTransitionStart(model, problem.q, problem.v, &counters);
    VelocitySearch search(model);
    SearchProblem sp;
    sp.start = &start;
    sp.target_position = problem.target;
    const SearchResult result = search.Run(sp, &counters);
    ASSERT_LE(result.boxes_evaluated, model.settings.max_boxes + 1);
    if (!result.found) continue;
    ++found;
    optimal += result.optimal;
    ASSERT_GE(result.gap, 0.0);
    ASSERT_LE(result.lower_bound, result.objective);
    // The exact committed form, verified again.
    ASSERT_EQ(CheckVelocityPoint(model, start, result.velocity, 64, &counters), Verdict::kValid);
    const V2 q1 = EndPosition(start, result.velocity);
    ASSERT_EQ(q1[0], result.position[0]);
    ASSERT_EQ(q1[1], result.position[1]);
    // Independently: the step densely in double, the end state's stop by
    // simulation, at the payload interval's ends.
    CommittedSegment segment;
    segment.kind = SegmentKind::kHermite;
    segment.period = model.settings.period;
    segment.q0 = problem.q;
    segment.v0 = problem.v;
    segment.q1 = q1;
    segment.v1 = result.velocity;
    const double payloads[2] = {model.settings.payload_lower, model.settings.payload_upper};
    const test::SegmentReport report = test::DenseSegmentCheck(model, segment, payloads, 2);
    ASSERT_TRUE(report.finite);
    ASSERT_LE(report.torque_ratio, 1.0 + 1e-9) << k;
    ASSERT_LE(report.position_excess, 1e-9) << k;
    ASSERT_LE(report.speed_ratio, 1.0 + 1e-12) << k;
    std::string why;
    ASSERT_TRUE(test::StopTrulyValid(model, q1, result.velocity, payloads, 2, 1e-8, &why))
        << k << ": " << why;
  }
  std::printf("search: %ld problems, %ld found, %ld optimal within the tolerance\n", tried, found,
              optimal);
  EXPECT_GT(found, tried / 2);
}

TEST(VelocitySearch, TheLowerBoundHoldsOverAGridOfValidVelocities) {
  std::mt19937_64 rng(1145);
  const long count = test::RandomCount(300);
  long checked = 0;
  for (long k = 0; k < count; ++k) {
    Problem problem;
    if (!MakeProblem(rng, &problem)) continue;
    const GuardModel& model = problem.model;
    CheckCounters counters;
    const TransitionStart start = MakeTransitionStart(model, problem.q, problem.v, &counters);
    VelocitySearch search(model);
    SearchProblem sp;
    sp.start = &start;
    sp.target_position = problem.target;
    const SearchResult result = search.Run(sp, &counters);
    const VelocityBox domain = OnePeriodVelocityBox(model, start);
    V2 optimum;
    double constant;
    VelocitySearch::Optimum(model, start, problem.target, &optimum, &constant);
    // A grid over the reach box widened by 20 %: valid points lie in the
    // one-period box, and none beats the search's lower bound.
    const V2 reach_lo{start.v[0] - 3.0, start.v[1] - 3.0};
    for (int a = 0; a <= 24; ++a) {
      for (int b = 0; b <= 24; ++b) {
        V2 v;
        const V2 lo = domain.IsEmpty() ? reach_lo : domain.lower;
        const V2 hi = domain.IsEmpty() ? V2{start.v[0] + 3.0, start.v[1] + 3.0} : domain.upper;
        v[0] = lo[0] - 0.2 * (hi[0] - lo[0]) + 1.4 * (hi[0] - lo[0]) * a / 24.0;
        v[1] = lo[1] - 0.2 * (hi[1] - lo[1]) + 1.4 * (hi[1] - lo[1]) * b / 24.0;
        if (CheckVelocityPoint(model, start, v, 32, &counters) != Verdict::kValid) continue;
        ++checked;
        ASSERT_FALSE(domain.IsEmpty());
        ASSERT_GE(v[0], domain.lower[0]);
        ASSERT_LE(v[0], domain.upper[0]);
        ASSERT_GE(v[1], domain.lower[1]);
        ASSERT_LE(v[1], domain.upper[1]);
        ASSERT_TRUE(result.found) << "case " << k << ": a valid velocity (" << v[0] << ", " << v[1]
                                  << ") exists but the search found none; q = (" << problem.q[0]
                                  << ", " << problem.q[1] << "), v = (" << problem.v[0] << ", "
                                  << problem.v[1] << "), T = " << model.settings.period
                                  << ", boxes " << result.boxes_evaluated << " undecided "
                                  << result.undecided_boxes << ", domain [" << domain.lower[0]
                                  << ", " << domain.upper[0] << "] x [" << domain.lower[1] << ", "
                                  << domain.upper[1] << "], optimum (" << optimum[0] << ", "
                                  << optimum[1] << ")";
        const double objective = (v[0] - optimum[0]) * (v[0] - optimum[0]) +
                                 (v[1] - optimum[1]) * (v[1] - optimum[1]) + constant;
        ASSERT_GE(objective, result.lower_bound - model.search_tolerance - 1e-12) << "case " << k;
      }
    }
  }
  EXPECT_GT(checked, 100);
}

// A search that has verified nothing after first_candidate_enclosures
// stops there (GuardSettings::first_candidate_enclosures): on random
// problems with a bound of 12, a search that finds nothing spends at most
// 12 enclosures, some find nothing that find a candidate without the bound
// (the bound bites), and what is found is verified.
TEST(VelocitySearch, TheWorkBeforeAFirstCandidateIsBounded) {
  constexpr int kBound = 12;
  std::mt19937_64 rng(2024);
  const long count = test::RandomCount(400);
  long stopped = 0, found = 0;
  for (long k = 0; k < count; ++k) {
    std::mt19937_64 copy = rng;  // the same problem with and without the bound
    Problem bounded, unbounded;
    const bool usable = MakeProblem(rng, &bounded, kBound);
    MakeProblem(copy, &unbounded, 10000000);
    if (!usable) continue;
    CheckCounters counters;
    const TransitionStart start =
        MakeTransitionStart(bounded.model, bounded.q, bounded.v, &counters);
    SearchProblem sp;
    sp.start = &start;
    sp.target_position = bounded.target;
    VelocitySearch search(bounded.model);
    const long before = counters.torque_enclosures;
    const SearchResult result = search.Run(sp, &counters);
    if (result.found) {
      ++found;
      ASSERT_EQ(CheckVelocityPoint(bounded.model, start, result.velocity, 64, &counters),
                Verdict::kValid)
          << k;
      continue;
    }
    ASSERT_LE(counters.torque_enclosures - before, kBound) << k;
    CheckCounters free_counters;
    const TransitionStart free_start =
        MakeTransitionStart(unbounded.model, unbounded.q, unbounded.v, &free_counters);
    sp.start = &free_start;
    VelocitySearch free_search(unbounded.model);
    if (free_search.Run(sp, &free_counters).found) {
      ASSERT_TRUE(result.cut) << k;
      ++stopped;
    }
  }
  std::printf("bound %d: %ld found, %ld stopped that the unbounded search completes\n", kBound,
              found, stopped);
  EXPECT_GT(stopped, 0);
  EXPECT_GT(found, 0);
}

TEST(VelocitySearch, TheUnconstrainedOptimumIsTakenWhenValid) {
  const GuardModel model =
      MakeGuardModel(test::PaperArm(), test::PaperSettings(test::kHighCapacity));
  CheckCounters counters;
  const TransitionStart start = MakeTransitionStart(model, {0.0, 0.0}, {0.5, -0.5}, &counters);
  VelocitySearch search(model);
  SearchProblem sp;
  sp.start = &start;
  sp.target_position = {0.0052, -0.0049};  // a gentle target
  const SearchResult result = search.Run(sp, &counters);
  ASSERT_TRUE(result.found);
  EXPECT_TRUE(result.optimal);
  EXPECT_EQ(result.gap, 0.0);
  EXPECT_EQ(result.boxes_evaluated, 1);
  EXPECT_NEAR(result.position[0], 0.0052, 1e-15);
  EXPECT_NEAR(result.position[1], -0.0049, 1e-15);
}

TEST(VelocitySearch, PenaltyMovesTheOptimumTowardsTheCurrentVelocity) {
  GuardSettings settings = test::PaperSettings(test::kHighCapacity);
  settings.lambda = 0.5;
  const GuardModel model = MakeGuardModel(test::PaperArm(), settings);
  CheckCounters counters;
  const TransitionStart start = MakeTransitionStart(model, {0.0, 0.0}, {1.0, 0.0}, &counters);
  V2 optimum;
  double constant;
  // Landing velocity for qd = 0.02: 2 (0.02 - 0) / 0.01 - 1 = 3.
  VelocitySearch::Optimum(model, start, {0.02, 0.0}, &optimum, &constant);
  EXPECT_NEAR(optimum[0], 0.5 * 3.0 + 0.5 * 1.0, 1e-12);
  EXPECT_NEAR(constant, 0.25 * 4.0, 1e-12);
}

// The search's completed square |v - v*|^2 + constant is objective (53) of
// the constant-acceleration step ending at v, on random problems and
// velocities: one formula, two forms.
TEST(VelocitySearch, TheSearchObjectiveIsObjective53OfTheStep) {
  std::mt19937_64 rng(53);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Problem problem;
    if (!MakeProblem(rng, &problem)) continue;
    const GuardModel& model = problem.model;
    CheckCounters counters;
    const TransitionStart start = MakeTransitionStart(model, problem.q, problem.v, &counters);
    V2 optimum;
    double constant;
    VelocitySearch::Optimum(model, start, problem.target, &optimum, &constant);
    for (int k = 0; k < 5; ++k) {
      V2 v1, q1;
      for (int i = 0; i < 2; ++i) {
        v1[i] = model.velocity_limit[i] * unit(rng);
        q1[i] = problem.q[i] + 0.5 * (problem.v[i] + v1[i]) * model.settings.period;
      }
      const double completed = (v1[0] - optimum[0]) * (v1[0] - optimum[0]) +
                               (v1[1] - optimum[1]) * (v1[1] - optimum[1]) + constant;
      const double direct = Objective53(model, q1, v1, problem.v, problem.target);
      EXPECT_NEAR(completed, direct, 1e-9 * (1.0 + direct)) << "trial " << trial;
      ++compared;
    }
  }
  EXPECT_GT(compared, 200);
}

TEST(VelocitySearch, OnePeriodBoxIsEmptyOnlyWhenNothingIsReachable) {
  const GuardModel model =
      MakeGuardModel(test::PaperArm(), test::PaperSettings(test::kHighCapacity));
  CheckCounters counters;
  const TransitionStart start = MakeTransitionStart(model, {0.0, 0.0}, {0.0, 0.0}, &counters);
  const VelocityBox box = OnePeriodVelocityBox(model, start);
  ASSERT_FALSE(box.IsEmpty());
  EXPECT_LT(box.lower[0], 0.0);
  EXPECT_GT(box.upper[0], 0.0);
  // The coupled range: joint 2's box is wider than tau2_max T / M22 alone
  // would suggest? No: at rest it is exactly the hull of the parallelogram,
  // whose half-width per joint is T (|Minv_i0| tau0 + |Minv_i1| tau1).
  const auto arm = multibody::MakeArmModel<double>(model.parameters, 0.0);
  const auto inverse = multibody::InverseMassMatrix(arm, V2{0.0, 0.0});
  for (int i = 0; i < 2; ++i) {
    const double half = 0.01 * (std::fabs(inverse(i, 0)) * 2.5 + std::fabs(inverse(i, 1)) * 1.0);
    EXPECT_NEAR(box.upper[i], half, 1e-9 * half);
    EXPECT_NEAR(box.lower[i], -half, 1e-9 * half);
  }
}

}  // namespace
}  // namespace armguard::safety
