// The N-joint guard (chain_stop_check.h, chain_step_check.h,
// chain_guard_step.h) against dense simulation of the motion it claims is
// safe: every stop it verifies and every step and segment it commits is
// sampled densely in doubles, at both ends of the payload interval (the
// torque is affine in the payload), and must keep the position, speed and
// torque limits. For planar3, puma560 and random arms of 3 to 6 joints.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "armguard/multibody/chain_presets.h"
#include "armguard/systems/framework/configuration_error.h"
#include "armguard/systems/safety/chain_candidate_screen.h"
#include "armguard/systems/safety/chain_guard_step.h"
#include "armguard/systems/safety/chain_step_check.h"
#include "armguard/testing/chain_sinusoid.h"
#include "armguard/testing/random_chain.h"
#include "armguard/tests/common/malloc_counter.h"
#include "armguard/tests/multibody/mpfr_oracle.h"
#include "armguard/tests/safety/chain_guard_cases.h"
#include "armguard/tests/safety/chain_limit_oracle.h"

namespace armguard::safety {
namespace {

using multibody::SerialChain;

TEST(ChainStopCheck, EveryVerifiedStopKeepsTheLimitsInDenseSimulation) {
  Rng rng(1301);
  const long count = multibody::test::RandomCount(1000);
  for (const Case& c : CasesUnderTest(rng)) {
    const SerialChain& chain = c.chain;
    const ChainGuardModel model =
        MakeChainGuardModel(chain, Settings(0.01, c.payload_lower, c.payload_upper));
    LimitOracle oracle{model};
    long valid = 0, invalid = 0, undecided = 0;
    for (long k = 0; k < count; ++k) {
      JointVector<double> v{};
      // Slow, middling and full speeds; at full speed every joint within
      // 0.3 rad of the limit it moves towards, where many stops need more
      // torque than the arm has.
      const double speed = k % 3 == 0 ? 0.1 : (k % 3 == 1 ? 0.5 : 1.0);
      JointVector<double> q = RandomState(rng, chain, speed, &v);
      if (k % 3 == 2) {
        for (int i = 0; i < chain.size(); ++i) {
          const double room = Uniform(rng, 0.0, 0.3);
          q[i] = v[i] > 0.0 ? model.stop_upper[i] - room : model.stop_lower[i] + room;
        }
      }
      // The stop of the default horizon and the stop to the margin-limits
      // (the guard tries both, docs/method.md section 8).
      for (const double horizon : {model.settings.stop_horizon, kStopAtTheLimits}) {
        CheckCounters counters;
        const Verdict verdict =
            CheckChainStopPoint(model, q, v, horizon, model.settings.max_stop_pieces, &counters);
        if (verdict == Verdict::kValid) {
          ++valid;
          SampleStop(
              MakeChainStopPlan(model, q, v, horizon), &oracle,
              chain.name + " state " + std::to_string(k) + ", horizon " + std::to_string(horizon));
        }
        invalid += verdict == Verdict::kInvalid;
        undecided += verdict == Verdict::kUndecided;
      }
    }
    std::printf("%s: %ld valid (%ld dense samples), %ld invalid, %ld undecided; %ld violations\n",
                chain.name.c_str(), valid, oracle.samples, invalid, undecided, oracle.violations);
    EXPECT_EQ(oracle.violations, 0) << chain.name << ": " << oracle.first;
    // Not vacuous: many stops are verified, and some are not.
    EXPECT_GT(valid, count / 10) << chain.name;
    EXPECT_GT(invalid + undecided, count / 100) << chain.name;
  }
}

// Stops the check verified for planar3 with half its torque fail dense
// simulation against limits 2 % lower: the oracle above can fail.
TEST(ChainStopCheck, TheDenseOracleSeesATighterLimit) {
  Rng rng(1302);
  SerialChain chain = multibody::Planar3Chain();
  for (auto& limits : chain.limits) limits.torque *= 0.5;  // stops that use their torque
  const ChainGuardModel model = MakeChainGuardModel(chain, Settings(0.01, 0.0, 0.2));
  ChainGuardModel tighter = model;
  for (int i = 0; i < model.joints; ++i) tighter.torque_limit[i] *= 0.98;
  LimitOracle oracle{tighter};
  long valid = 0;
  for (int k = 0; k < 2000; ++k) {
    JointVector<double> v{};
    const JointVector<double> q = RandomState(rng, chain, 1.0, &v);
    CheckCounters counters;
    const double horizon = model.settings.stop_horizon;
    if (CheckChainStopPoint(model, q, v, horizon, model.settings.max_stop_pieces, &counters) !=
        Verdict::kValid)
      continue;
    ++valid;
    const long before = oracle.violations;
    SampleStop(MakeChainStopPlan(model, q, v, horizon), &oracle, "state");
    oracle.violations = before + (oracle.violations > before ? 1 : 0);
  }
  std::printf("%ld of %ld verified stops exceed a 2 %% tighter limit\n", oracle.violations, valid);
  EXPECT_GT(oracle.violations, 0);
}

// A joint stopping to a limit close ahead has a gain far above the
// others' (kv = 2 w / e: 200 at 0.1 rad/s and 1 mrad, against 2 / H = 4):
// the path is parametrised by the slowest joint's rho (chain_stop_check.cc),
// so that the fast joint's stop takes a few halvings more near the start
// instead of the slow joints' taking more than the depth allows near the
// end. Each of these stops of the PUMA verifies and keeps the limits in
// dense simulation; parametrised by the fastest joint's rho, all but the
// first were undecided.
TEST(ChainStopCheck, AJointStoppingCloseToItsLimitDoesNotHoldUpTheOthers) {
  const ChainGuardModel model =
      MakeChainGuardModel(multibody::Puma560Chain(), Settings(0.01, 0.5, 1.5));
  LimitOracle oracle{model};
  const JointVector<double> v{-0.1, -1.6, -0.12, -2.2, -2.3, -1.5};
  for (const double room : {1e-2, 1e-3, 5e-4}) {
    JointVector<double> q{0.0, -0.29, -1.64, 2.51, 0.42, 2.90};
    q[0] = model.stop_lower[0] + room;
    for (const double horizon : {model.settings.stop_horizon, kStopAtTheLimits}) {
      CheckCounters counters;
      EXPECT_EQ(
          CheckChainStopPoint(model, q, v, horizon, model.settings.max_stop_pieces, &counters),
          Verdict::kValid)
          << "room " << room << ", horizon " << horizon;
      SampleStop(MakeChainStopPlan(model, q, v, horizon), &oracle,
                 "room " + std::to_string(room) + ", horizon " + std::to_string(horizon));
    }
  }
  EXPECT_EQ(oracle.violations, 0) << oracle.first;
}

TEST(ChainStepCheck, EveryVerifiedStepKeepsTheLimitsInDenseSimulation) {
  Rng rng(1303);
  const long count = multibody::test::RandomCount(1000);
  long invalid_in_all = 0;
  for (const Case& c : CasesUnderTest(rng)) {
    const SerialChain& chain = c.chain;
    for (const double period : {0.01, 0.2}) {
      const ChainGuardModel model =
          MakeChainGuardModel(chain, Settings(period, c.payload_lower, c.payload_upper));
      LimitOracle oracle{model};
      long valid = 0, invalid = 0;
      for (long k = 0; k < count; ++k) {
        JointVector<double> v0{}, v1{};
        const JointVector<double> q0 = RandomState(rng, chain, 0.7, &v0);
        JointVector<double> q1{};
        // Accelerations up to 3 rad/s^2, the cubic's up to 6 rad/s^2 more.
        for (int i = 0; i < chain.size(); ++i) {
          v1[i] = v0[i] + Uniform(rng, -3.0, 3.0) * period;
          q1[i] =
              q0[i] + 0.5 * (v0[i] + v1[i]) * period + Uniform(rng, -1.0, 1.0) * period * period;
        }
        CheckCounters counters;
        const Verdict verdict =
            CheckChainStep(model, q0, v0, q1, v1, model.settings.max_step_pieces, &counters);
        invalid += verdict == Verdict::kInvalid;
        if (verdict != Verdict::kValid) continue;
        ++valid;
        const ChainSegment segment = ChainHermiteSegment(chain.size(), q0, v0, q1, v1, 0.0, period);
        JointVector<double> q{}, v{}, a{};
        for (int s = 0; s <= 200; ++s) {
          EvaluateChainSegment(segment, period * s / 200.0, &q, &v, &a);
          oracle.Check(q, v, a, chain.name + " step " + std::to_string(k));
        }
      }
      std::printf("%s T = %g: %ld valid, %ld invalid; %ld violations in %ld samples\n",
                  chain.name.c_str(), period, valid, invalid, oracle.violations, oracle.samples);
      EXPECT_EQ(oracle.violations, 0) << chain.name << ": " << oracle.first;
      EXPECT_GT(valid, count / 10) << chain.name;
      invalid_in_all += invalid;
    }
  }
  // Not vacuous: the check also rejects steps (mostly the long ones).
  EXPECT_GT(invalid_in_all, 0);
}

// A step that ends at rest on the margin-limits, as a LIMIT step holding a
// joint there does, must fit its last piece within the position slack
// (1e-9 rad): the cubic's enclosure about the piece's end is tight there
// (chain_step_check.cc), where Horner's form in x left the check
// undecided at 64 pieces. Every joint of both presets at once, from two
// speeds; each step verifies and keeps the limits densely.
TEST(ChainStepCheck, AStepToRestOnTheMarginLimitsVerifies) {
  const Case presets[] = {{multibody::Planar3Chain(), 0.0, 0.5},
                          {multibody::Puma560Chain(), 0.5, 1.5}};
  for (const Case& c : presets) {
    const ChainGuardModel model =
        MakeChainGuardModel(c.chain, Settings(0.01, c.payload_lower, c.payload_upper));
    LimitOracle oracle{model};
    for (const double speed : {0.05, 0.2}) {
      for (const int side : {-1, 1}) {
        JointVector<double> q0{}, v0{}, q1{}, v1{};
        for (int i = 0; i < model.joints; ++i) {
          q1[i] = side > 0 ? model.stop_upper[i] : model.stop_lower[i];
          v0[i] = side * speed;
          q0[i] = q1[i] - 0.5 * v0[i] * model.settings.period;  // constant deceleration
        }
        CheckCounters counters;
        EXPECT_EQ(CheckChainStep(model, q0, v0, q1, v1, model.settings.max_step_pieces, &counters),
                  Verdict::kValid)
            << c.chain.name << " speed " << speed << " side " << side;
        const ChainSegment step =
            ChainHermiteSegment(model.joints, q0, v0, q1, v1, 0.0, model.settings.period);
        JointVector<double> q{}, v{}, a{};
        for (int k = 0; k <= 200; ++k) {
          EvaluateChainSegment(step, model.settings.period * k / 200.0, &q, &v, &a);
          oracle.Check(q, v, a, c.chain.name + " step to the limits");
        }
      }
    }
    EXPECT_EQ(oracle.violations, 0) << c.chain.name << ": " << oracle.first;
  }
}

// The screen (chain_candidate_screen.h) is a shortcut that must never cost
// a valid candidate: every candidate the interval checks verify passes it,
// and it does rule out some that the checks leave unverified.
TEST(ChainCandidateScreen, NeverRulesOutAVerifiedCandidate) {
  Rng rng(1305);
  const long count = multibody::test::RandomCount(2000);
  for (const Case& c : CasesUnderTest(rng)) {
    const SerialChain& chain = c.chain;
    const ChainGuardModel model =
        MakeChainGuardModel(chain, Settings(0.01, c.payload_lower, c.payload_upper));
    long verified = 0, ruled_out = 0, wrongly_ruled_out = 0;
    long probes_passed = 0, probed_verified = 0, probed_not_passing = 0, passed_not_probed = 0;
    for (long k = 0; k < count; ++k) {
      JointVector<double> v0{}, v1{}, q1{};
      const JointVector<double> q0 = RandomState(rng, chain, 0.5, &v0);
      for (int i = 0; i < chain.size(); ++i) {
        v1[i] = v0[i] + Uniform(rng, -20.0, 20.0) * 0.01;
        q1[i] = q0[i] + 0.5 * (v0[i] + v1[i]) * 0.01;
      }
      const ChainSegment step = ChainHermiteSegment(chain.size(), q0, v0, q1, v1, 0.0, 0.01);
      const double horizon = model.settings.stop_horizon;
      const bool passes = ChainStepPasses(model, step) &&
                          ChainStopPasses(model, MakeChainStopPlan(model, q1, v1, horizon));
      // The LIMIT search's probe: the same screen with headroom.
      const double headroom = model.settings.search_headroom;
      const bool probed =
          ChainStepPasses(model, step, headroom) &&
          ChainStopPasses(model, MakeChainStopPlan(model, q1, v1, horizon), headroom);
      CheckCounters counters;
      const bool valid =
          CheckChainStep(model, q0, v0, q1, v1, 64, &counters) == Verdict::kValid &&
          CheckChainStopPoint(model, q1, v1, horizon, 256, &counters) == Verdict::kValid;
      verified += valid;
      ruled_out += !passes;
      wrongly_ruled_out += valid && !passes;
      probed_not_passing += probed && !passes;
      passed_not_probed += passes && !probed;
      if (probed) {
        ++probes_passed;
        probed_verified += valid;
      }
    }
    std::printf(
        "%s: %ld verified, %ld ruled out by the screen, %ld of them verified; %ld pass the probe, "
        "%ld of them verified\n",
        chain.name.c_str(), verified, ruled_out, wrongly_ruled_out, probes_passed, probed_verified);
    EXPECT_EQ(wrongly_ruled_out, 0) << chain.name;
    // The probe is the screen with less room: what it passes, the screen
    // passes, and it rules out some the screen passes.
    EXPECT_EQ(probed_not_passing, 0) << chain.name;
    EXPECT_GT(passed_not_probed, 0) << chain.name;
    // And the checks verify what it passes (random5: 98 %; the search
    // falls back to the family's candidate, then BRAKE, when they do not).
    EXPECT_GE(probed_verified, 0.95 * static_cast<double>(probes_passed)) << chain.name;
    // Not vacuous (the random 5-joint arm verifies the fewest, about 3 %).
    EXPECT_GT(verified, count / 50) << chain.name;
    EXPECT_GT(ruled_out, count / 100) << chain.name;
  }
}

// ---------------------------------------------------------------------------
// The guard in closed loop with its own plan (the arm follows the plan
// exactly): a reference far outside the limits, every committed segment
// sampled densely.

struct GuardRun {
  long samples = 0, track = 0, limit = 0, brake = 0, faults = 0;
  long max_enclosures = 0, max_candidates = 0, max_probes = 0;
  long cut = 0;                // samples the work bound cut
  long reference_outside = 0;  // samples where the reference itself left the limits
  bool back_to_track = false;  // TRACK again after a LIMIT or BRAKE phase
  long boxed = 0;              // TRACK samples the verified boxes answered whole
  LimitOracle* oracle;
};

// The reference of testing/chain_sinusoid.h: the first two joints' leave
// both limits.
void RunGuard(const SerialChain& chain, double period, double duration, Rng& rng, GuardRun* run) {
  const ChainGuardModel& model = run->oracle->model;
  const int n = chain.size();
  const testing::ChainSinusoid sinusoid = testing::MakeChainSinusoid(chain, rng);
  const auto reference = [&](double t, JointVector<double>* q, JointVector<double>* v) {
    sinusoid.Evaluate(t, q, v);
  };
  // At rest at the reference's start (pulled inside the limits).
  JointVector<double> q0{}, v0{}, unused{};
  reference(0.0, &q0, &unused);
  for (int i = 0; i < n; ++i)
    q0[i] = std::clamp(q0[i], model.stop_lower[i] + 0.1, model.stop_upper[i] - 0.1);
  ChainGuardState state = MakeInitialChainGuardState(model, q0, v0, 0.0);
  GuardMode previous = GuardMode::kTrack;
  for (double t = 0.0; t < duration; t += period) {
    ChainReferenceState now, next;
    reference(t, &now.q, &now.v);
    reference(t + period, &next.q, &next.v);
    const JointVector<double>& q_ref = next.q;
    for (int i = 0; i < n; ++i) {
      if (q_ref[i] < chain.limits[i].position_lower || q_ref[i] > chain.limits[i].position_upper) {
        ++run->reference_outside;
        break;
      }
    }
    ChainGuardStatistics statistics;
    ChainGuardStep(model, t, now, next, &state, &statistics);
    ++run->samples;
    run->track += statistics.mode == GuardMode::kTrack;
    run->boxed += statistics.mode == GuardMode::kTrack && statistics.box_answers >= 2 &&
                  statistics.torque_enclosures == 0;
    run->limit += statistics.mode == GuardMode::kLimit;
    run->brake += statistics.mode == GuardMode::kBrake;
    run->faults += statistics.fault != kFaultNone;
    run->max_enclosures = std::max(run->max_enclosures, statistics.torque_enclosures);
    run->cut += statistics.budget_cut;
    run->max_candidates = std::max<long>(run->max_candidates, statistics.candidates);
    run->max_probes = std::max<long>(run->max_probes, statistics.probes);
    if (previous != GuardMode::kTrack && statistics.mode == GuardMode::kTrack)
      run->back_to_track = true;
    previous = statistics.mode;
    JointVector<double> q{}, v{}, a{};
    for (int s = 0; s <= 20; ++s) {
      EvaluateChainSegment(state.segment, t + period * s / 20.0, &q, &v, &a);
      run->oracle->Check(q, v, a, chain.name + " t " + std::to_string(t + period * s / 20.0));
    }
  }
}

TEST(ChainGuard, PlansStayInsideTheLimitsWhileTheReferenceLeavesThem) {
  Rng rng(1304);
  for (const Case& c : CasesUnderTest(rng)) {
    const SerialChain& chain = c.chain;
    const bool preset = chain.name.rfind("random", 0) != 0;
    for (const double period : {0.01, 0.05}) {
      if (!preset && period < 0.05) continue;  // the presets at both, random arms at 0.05 s
      const ChainGuardModel model =
          MakeChainGuardModel(chain, Settings(period, c.payload_lower, c.payload_upper));
      LimitOracle oracle{model};
      GuardRun run{.oracle = &oracle};
      // Long enough for each reference to leave its limits and come back.
      RunGuard(chain, period, 8.0, rng, &run);
      std::printf(
          "%s T = %g: %ld samples, TRACK %ld (%ld answered by the boxes) LIMIT %ld BRAKE %ld, "
          "reference outside %ld, worst enclosures %ld, candidates %ld, probes %ld; %ld "
          "violations\n",
          chain.name.c_str(), period, run.samples, run.track, run.boxed, run.limit, run.brake,
          run.reference_outside, run.max_enclosures, run.max_candidates, run.max_probes,
          oracle.violations);
      EXPECT_EQ(oracle.violations, 0) << chain.name << ": " << oracle.first;
      EXPECT_EQ(run.faults, 0) << chain.name;
      // Not vacuous: the reference leaves the limits and the guard acts,
      // then follows the reference again.
      EXPECT_GT(run.reference_outside, run.samples / 10) << chain.name;
      EXPECT_GT(run.limit + run.brake, 0) << chain.name;
      // Returning to TRACK is tracking quality, not safety: asserted for the
      // presets and the random arms of up to 5 joints. The random 6-joint
      // arm of this seed spends its whole work bound on undecided checks
      // and stays in LIMIT and BRAKE (docs/method.md section 8).
      if (model.joints <= 5 || preset) {
        EXPECT_TRUE(run.back_to_track) << chain.name;
      }
      // The verified boxes ahead (chain_boxes_ahead.h) answer for a share
      // of the presets' TRACK samples at T = 0.01 s, whose segments the
      // oracle sampled as well (at 0.05 s a box over the motion of even two
      // periods seldom verifies).
      if (preset && period < 0.05) {
        EXPECT_GT(run.boxed, run.track / 5) << chain.name;
      }
      // The work bound: J + 3 candidates checked (the joins, alpha = 1, the
      // candidate the search picked, the family's), 1 + F + N (1 + J')
      // probes (alpha = 1, the family's bisection, the joints'), enclosures
      // max_enclosures.
      const ChainGuardSettings& s = model.settings;
      EXPECT_LE(run.max_candidates, 1 + std::log2(s.max_join_periods) + 3);
      EXPECT_LE(run.max_probes, 1 + s.family_bisections + model.joints * (1 + s.joint_bisections));
      EXPECT_GT(run.max_probes, 1) << chain.name;  // the search in doubles ran
      EXPECT_LE(run.max_enclosures, s.max_enclosures);
    }
  }
}

// The work bound is hard and costs tracking, never safety: with bounds far
// below what the searches want, every sample stays within the bound (a cut
// sample commits a candidate verified before the cut, or BRAKEs) and every
// committed segment still keeps the limits densely.
TEST(ChainGuard, ASmallWorkBoundCostsTrackingNeverSafety) {
  const Case presets[] = {{multibody::Planar3Chain(), 0.0, 0.5},
                          {multibody::Puma560Chain(), 0.5, 1.5}};
  for (const Case& c : presets) {
    for (const long bound : {6L, 20L}) {
      Rng rng(1304);
      ChainGuardSettings settings = Settings(0.01, c.payload_lower, c.payload_upper);
      settings.max_enclosures = bound;
      const ChainGuardModel model = MakeChainGuardModel(c.chain, settings);
      LimitOracle oracle{model};
      GuardRun run{.oracle = &oracle};
      RunGuard(c.chain, 0.01, 8.0, rng, &run);
      std::printf(
          "%s, max_enclosures %ld: TRACK %ld LIMIT %ld BRAKE %ld, %ld cut; %ld violations\n",
          c.chain.name.c_str(), bound, run.track, run.limit, run.brake, run.cut, oracle.violations);
      EXPECT_EQ(oracle.violations, 0) << c.chain.name << " " << bound << ": " << oracle.first;
      EXPECT_EQ(run.faults, 0) << c.chain.name << " " << bound;
      EXPECT_LE(run.max_enclosures, bound) << c.chain.name;
      // Not vacuous: the bound cut samples, and the reference left the limits.
      EXPECT_GT(run.cut, 0) << c.chain.name << " " << bound;
      EXPECT_GT(run.reference_outside, run.samples / 10) << c.chain.name;
    }
  }
}

// The reference itself, followed without the guard, crosses the limits:
// what the guard prevents is there to prevent.
TEST(ChainGuard, WithoutTheGuardTheReferenceCrossesTheLimits) {
  const SerialChain chain = multibody::Puma560Chain();
  long crossings = 0;
  for (int k = 0; k < 600; ++k) {
    const double t = 0.01 * k;
    for (int i = 0; i < chain.size(); ++i) {
      const auto& l = chain.limits[i];
      const double q = 0.5 * (l.position_lower + l.position_upper) +
                       0.65 * (l.position_upper - l.position_lower) * std::sin(0.5 * t);
      crossings += q > l.position_upper || q < l.position_lower;
    }
  }
  EXPECT_GT(crossings, 100);
}

TEST(ChainGuard, AStepDoesNotAllocate) {
  if (!kMallocCounted) GTEST_SKIP() << "AddressSanitizer owns malloc in this build";
  const ChainGuardModel model =
      MakeChainGuardModel(multibody::Puma560Chain(), Settings(0.01, 0.5, 1.5));
  JointVector<double> q{}, v{};
  ChainGuardState state = MakeInitialChainGuardState(model, q, v, 0.0);
  ChainReferenceState reference;
  reference.q[1] = 3.0;  // far outside joint 2's range: a LIMIT search
  reference.v[1] = 1.5;
  ChainGuardStatistics statistics;
  ChainGuardStep(model, 0.0, reference, reference, &state, &statistics);  // warm
  g_mallocs = 0;
  g_malloc_counting = true;
  for (int k = 1; k < 50; ++k)
    ChainGuardStep(model, 0.01 * k, reference, reference, &state, &statistics);
  g_malloc_counting = false;
  EXPECT_EQ(g_mallocs.load(), 0);
  EXPECT_NE(statistics.mode, GuardMode::kTrack);
}

TEST(ChainGuard, UnusableInputBrakesWithAFault) {
  const ChainGuardModel model =
      MakeChainGuardModel(multibody::Planar3Chain(), Settings(0.01, 0.0, 0.0));
  JointVector<double> q{}, v{};
  v[0] = 0.5;
  ChainGuardState state = MakeInitialChainGuardState(model, q, v, 0.0);
  ChainReferenceState now, next;
  next.q[2] = std::nan("");
  ChainGuardStatistics statistics;
  ChainGuardStep(model, 0.0, now, next, &state, &statistics);
  EXPECT_EQ(statistics.mode, GuardMode::kBrake);
  EXPECT_EQ(statistics.fault, kFaultNonFiniteReference);
  next.q[2] = 1e7;
  ChainGuardStep(model, 0.01, now, next, &state, &statistics);
  EXPECT_EQ(statistics.fault, kFaultReferenceOutOfRange);
  EXPECT_TRUE(std::isfinite(state.q[0]));
}

TEST(ChainGuardSettings, ValidationNamesTheField) {
  ChainGuardSettings s;
  s.lambda = 1.5;
  try {
    Validate(s);
    FAIL() << "accepted lambda = 1.5";
  } catch (const systems::ConfigurationError& e) {
    EXPECT_EQ(e.field(), "lambda");
    EXPECT_EQ(e.value(), "1.5");
    EXPECT_EQ(e.accepted(), "in [0, 1]");
  }
  s = ChainGuardSettings{};
  s.margin = 3.0;
  EXPECT_THROW(MakeChainGuardModel(multibody::Planar3Chain(), s), systems::ConfigurationError);
  // Settings that must be refused, naming `field`: what they accept.
  const auto refusal = [](const ChainGuardSettings& bad, const std::string& field) {
    try {
      Validate(bad);
      ADD_FAILURE() << "accepted " << field;
    } catch (const systems::ConfigurationError& e) {
      EXPECT_EQ(e.field(), field);
      return e.accepted();
    }
    return std::string();
  };
  for (const double horizon : {0.0, -1.0, std::nan("")}) {
    s = ChainGuardSettings{};
    s.stop_horizon = horizon;
    refusal(s, "stop_horizon");
  }
  s = ChainGuardSettings{};
  s.stop_horizon = INFINITY;  // the stop to the margin-limit
  EXPECT_NO_THROW(Validate(s));
  for (const double headroom : {-0.1, 1.0, std::nan("")}) {
    s = ChainGuardSettings{};
    s.search_headroom = headroom;
    EXPECT_EQ(refusal(s, "search_headroom"), "in [0, 1) (a fraction of tau_max)");
  }
}

// The stop horizon (docs/method.md section 8): a joint whose margin-limit
// is farther than w H stops w H on, one nearer stops at the limit, and a
// reach below the spacing of doubles ends at the next double.
TEST(ChainStopPlan, StopsEndWithinTheHorizonOrAtTheLimit) {
  ChainGuardSettings settings;
  settings.stop_horizon = 0.5;
  const ChainGuardModel model = MakeChainGuardModel(multibody::Planar3Chain(), settings);
  JointVector<double> q{}, v{};
  q[0] = 0.0;
  v[0] = 1.0;  // 0.5 rad on, well inside the limit
  q[1] = model.stop_upper[1] - 0.1;
  v[1] = 1.0;  // the limit is nearer than w H
  q[2] = 0.3;
  v[2] = -1e-300;  // a reach of 5e-301 rad rounds to nothing at 0.3 rad
  const ChainStopPlan plan = MakeChainStopPlan(model, q, v, model.settings.stop_horizon);
  EXPECT_EQ(plan.target[0], 0.5);
  EXPECT_EQ(plan.gain[0], 4.0);  // 2 / H
  EXPECT_EQ(plan.target[1], model.stop_upper[1]);
  EXPECT_EQ(plan.target[2], multibody::NextDown(0.3));
  // The two faster joints end at rest on their targets (the third, at
  // 1e-300 rad/s, has not moved), all inside the margin-limits.
  JointVector<double> q_end{}, v_end{}, a_end{};
  EvaluateChainStop(plan, 1e3, &q_end, &v_end, &a_end);
  for (int i = 0; i < 3; ++i) {
    if (i < 2) {
      EXPECT_NEAR(q_end[i], plan.target[i], 1e-9);
      EXPECT_LE(std::fabs(v_end[i]), 1e-9);
    }
    EXPECT_GE(q_end[i], model.stop_lower[i]);
    EXPECT_LE(q_end[i], model.stop_upper[i]);
  }
  settings.stop_horizon = INFINITY;
  const ChainGuardModel paper = MakeChainGuardModel(multibody::Planar3Chain(), settings);
  EXPECT_EQ(MakeChainStopPlan(paper, q, v, paper.settings.stop_horizon).target[0],
            paper.stop_upper[0]);
  EXPECT_EQ(MakeChainStopPlan(model, q, v, kStopAtTheLimits).target[0], model.stop_upper[0]);
}

}  // namespace
}  // namespace armguard::safety
