// The verified boxes ahead (chain_stop_box.h, chain_motion_box.h,
// chain_boxes_ahead.h) against dense simulation: from points of every box
// the checks verify (its corners, points inside, speeds of 0 and crawling
// speeds where the box holds them, positions where q0 + v0 H meets the
// margin-limit) the stop the plan makes is sampled densely in doubles at
// both ends of the payload interval and must keep the limits; the point
// check must not find it invalid. For planar3, puma560 and random arms of
// 3 to 6 joints.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "armguard/systems/safety/chain_boxes_ahead.h"
#include "armguard/systems/safety/chain_guard_step.h"
#include "armguard/tests/multibody/mpfr_oracle.h"
#include "armguard/tests/safety/chain_guard_cases.h"
#include "armguard/tests/safety/chain_limit_oracle.h"

namespace armguard::safety {
namespace {

// Speeds a box may hold that the plan treats specially: at rest, and
// crawling (the target rounds to the next double, or nearly).
constexpr double kSpecialSpeeds[] = {0.0,    4.9e-324, -4.9e-324, 1e-300, -1e-300, 1e-17,
                                     -1e-17, 1e-12,    -1e-12,    1e-7,   -1e-7};

bool Holds(const Interval& x, double value) { return value >= x.lower() && value <= x.upper(); }

// A random point of `box`: per joint one of its ends, a uniform point, a
// special speed it holds, or the position where the joint's horizon target
// meets the margin-limit it moves towards.
void PointOf(Rng& rng, const ChainGuardModel& model, const ChainStopBox& box,
             JointVector<double>* q, JointVector<double>* v) {
  for (int i = 0; i < model.joints; ++i) {
    const Interval &bq = box.q[i], &bv = box.v[i];
    const int pick = static_cast<int>(rng() % 6);
    (*q)[i] = pick == 0   ? bq.lower()
              : pick == 1 ? bq.upper()
                          : Uniform(rng, bq.lower(), bq.upper());
    (*v)[i] = pick == 0   ? bv.lower()
              : pick == 1 ? bv.upper()
                          : Uniform(rng, bv.lower(), bv.upper());
    if (pick == 4) {
      for (int tries = 0; tries < 4; ++tries) {
        const double special = kSpecialSpeeds[rng() % std::size(kSpecialSpeeds)];
        if (Holds(bv, special)) {
          (*v)[i] = special;
          break;
        }
      }
    } else if (pick == 5 && (*v)[i] != 0.0) {
      const double limit = (*v)[i] > 0.0 ? model.stop_upper[i] : model.stop_lower[i];
      const double meeting = limit - (*v)[i] * box.horizon;
      for (const double candidate :
           {meeting, multibody::NextUp(meeting), multibody::NextDown(meeting)}) {
        if (Holds(bq, candidate)) (*q)[i] = candidate;
      }
    }
  }
}

// How a joint's box stands to its margin-limits (as the box check sees it).
struct JointForms {
  bool straddles_zero = false;  // some speeds each way
  bool mixed = false;           // some horizon targets inside the limit, some beyond
  bool beyond = false;          // every horizon target beyond the limit
};

JointForms FormsOf(const ChainGuardModel& model, const ChainStopBox& box, int i) {
  JointForms forms;
  const Interval &q = box.q[i], &v = box.v[i];
  forms.straddles_zero = v.lower() < 0.0 && v.upper() > 0.0;
  if (forms.straddles_zero) return forms;
  const double near =
      v.lower() > 0.0 ? q.lower() + v.lower() * box.horizon : q.upper() + v.upper() * box.horizon;
  const double far =
      v.lower() > 0.0 ? q.upper() + v.upper() * box.horizon : q.lower() + v.lower() * box.horizon;
  const double limit = v.lower() > 0.0 ? model.stop_upper[i] : model.stop_lower[i];
  const bool near_beyond = v.lower() > 0.0 ? near > limit : near < limit;
  const bool far_beyond = v.lower() > 0.0 ? far > limit : far < limit;
  forms.beyond = near_beyond && far_beyond;
  forms.mixed = near_beyond != far_beyond;
  return forms;
}

// A random box of start states, one of four kinds by k: near rest (speeds
// often each way), anywhere at middling speed, fast with the horizon
// target about at the margin-limit, and fast close to the limit.
ChainStopBox RandomStopBox(Rng& rng, const ChainGuardModel& model,
                           const multibody::SerialChain& chain, long k) {
  const int kind = static_cast<int>(k % 4);
  const double horizon = model.settings.stop_horizon;
  ChainStopBox box;
  box.horizon = horizon;
  JointVector<double> v{};
  JointVector<double> q = RandomState(rng, chain, kind == 0 ? 0.05 : kind == 1 ? 0.5 : 1.0, &v);
  const double scale = std::pow(10.0, Uniform(rng, -3.0, 0.0));
  for (int i = 0; i < model.joints; ++i) {
    if (kind == 2 && v[i] != 0.0) {
      const double limit = v[i] > 0.0 ? model.stop_upper[i] : model.stop_lower[i];
      q[i] = limit - v[i] * horizon * Uniform(rng, 0.6, 1.4);
    } else if (kind == 3) {
      const double room = Uniform(rng, 0.0, 0.3);
      q[i] = v[i] > 0.0 ? model.stop_upper[i] - room : model.stop_lower[i] + room;
    }
    q[i] = std::clamp(q[i], model.stop_lower[i], model.stop_upper[i]);
    const double dq = scale * Uniform(rng, 0.0, 0.02), dv = scale * Uniform(rng, 0.0, 0.05);
    box.q[i] = Interval(std::max(q[i] - dq, model.check_lower[i]),
                        std::min(q[i] + dq, model.check_upper[i]));
    box.v[i] = Interval(v[i] - dv * chain.limits[i].velocity, v[i] + dv * chain.limits[i].velocity);
  }
  return box;
}

TEST(ChainStopBox, EveryStopFromAVerifiedBoxKeepsTheLimitsInDenseSimulation) {
  Rng rng(2501);
  const long count = multibody::test::RandomCount(400);
  long straddling = 0, mixed = 0, beyond = 0;
  for (const Case& c : CasesUnderTest(rng)) {
    const multibody::SerialChain& chain = c.chain;
    const ChainGuardModel model =
        MakeChainGuardModel(chain, Settings(0.01, c.payload_lower, c.payload_upper));
    LimitOracle oracle{model};
    long verified = 0, refused = 0, contradicted = 0;
    for (long k = 0; k < count; ++k) {
      ChainStopBox box = RandomStopBox(rng, model, chain, k);
      CheckCounters counters;
      if (!VerifyChainStopBox(model, 64, &box, &counters)) {
        ++refused;
        continue;
      }
      ++verified;
      for (int i = 0; i < model.joints; ++i) {
        const JointForms forms = FormsOf(model, box, i);
        straddling += forms.straddles_zero;
        mixed += forms.mixed;
        beyond += forms.beyond;
      }
      for (int p = 0; p < 12; ++p) {
        JointVector<double> q{}, v{};
        PointOf(rng, model, box, &q, &v);
        ASSERT_TRUE(StopBoxHolds(box, model.joints, box.horizon, q, v));
        const std::string where =
            chain.name + " box " + std::to_string(k) + " point " + std::to_string(p);
        SampleStop(MakeChainStopPlan(model, q, v, box.horizon), &oracle, where);
        CheckCounters point_counters;
        contradicted +=
            CheckChainStopPoint(model, q, v, box.horizon, model.settings.max_stop_pieces,
                                &point_counters) == Verdict::kInvalid;
      }
    }
    std::printf(
        "%s: %ld boxes verified, %ld refused; %ld dense samples, %ld violations, %ld "
        "points the point check finds invalid\n",
        chain.name.c_str(), verified, refused, oracle.samples, oracle.violations, contradicted);
    EXPECT_EQ(oracle.violations, 0) << chain.name << ": " << oracle.first;
    EXPECT_EQ(contradicted, 0) << chain.name;
    // Not vacuous: boxes of each kind verify, and some do not.
    EXPECT_GT(verified, count / 10) << chain.name;
    EXPECT_GT(refused, 0) << chain.name;
  }
  std::printf(
      "joints of verified boxes: %ld with speeds each way, %ld with targets each side of "
      "the limit, %ld with every target beyond it\n",
      straddling, mixed, beyond);
  // Every form of a joint's stops (chain_stop_box.cc) is among them.
  EXPECT_GT(straddling, 0);
  EXPECT_GT(mixed, 0);
  EXPECT_GT(beyond, 0);
}

// Boxes verified for planar3 with half its torque hold stops that fail
// dense simulation against limits 2 % lower: the points sampled reach
// where the box's torques peak, so the oracle above can fail.
TEST(ChainStopBox, TheDenseOracleSeesATighterLimit) {
  Rng rng(2502);
  multibody::SerialChain chain = multibody::Planar3Chain();
  for (auto& limits : chain.limits) limits.torque *= 0.5;
  const ChainGuardModel model = MakeChainGuardModel(chain, Settings(0.01, 0.0, 0.2));
  ChainGuardModel tighter = model;
  for (int i = 0; i < model.joints; ++i) tighter.torque_limit[i] *= 0.98;
  LimitOracle oracle{tighter};
  long verified = 0, exceeding = 0;
  for (long k = 0; k < 2000; ++k) {
    ChainStopBox box = RandomStopBox(rng, model, chain, 4 * k + 1 + 2 * (k % 2));
    CheckCounters counters;
    if (!VerifyChainStopBox(model, 64, &box, &counters)) continue;
    ++verified;
    const long before = oracle.violations;
    for (int p = 0; p < 12; ++p) {
      JointVector<double> q{}, v{};
      PointOf(rng, model, box, &q, &v);
      SampleStop(MakeChainStopPlan(model, q, v, box.horizon), &oracle, "box");
    }
    exceeding += oracle.violations > before;
  }
  std::printf("%ld of %ld verified boxes hold a stop beyond a 2 %% tighter limit\n", exceeding,
              verified);
  EXPECT_GT(exceeding, 0);
}

// A random point of a motion box: per joint its ends or a uniform point.
double PointIn(Rng& rng, const Interval& x) {
  const int pick = static_cast<int>(rng() % 4);
  return pick == 0 ? x.lower() : pick == 1 ? x.upper() : Uniform(rng, x.lower(), x.upper());
}

Interval Grown(Rng& rng, const Interval& x, double scale) {
  const double grow =
      Uniform(rng, 0.0, 1.0) * (x.upper() - x.lower()) + scale * Uniform(rng, 0.0, 1.0);
  return Interval(x.lower() - grow, x.upper() + grow);
}

// Boxes grown around random steps' enclosures: a verified box holds its
// step, the step keeps the limits densely, and so does every point of the
// box.
TEST(ChainMotionBox, EveryStateOfAVerifiedBoxKeepsTheLimits) {
  Rng rng(2503);
  const long count = multibody::test::RandomCount(1000);
  for (const Case& c : CasesUnderTest(rng)) {
    const multibody::SerialChain& chain = c.chain;
    const double period = 0.01;
    const ChainGuardModel model =
        MakeChainGuardModel(chain, Settings(period, c.payload_lower, c.payload_upper));
    LimitOracle oracle{model};
    long verified = 0, refused = 0;
    for (long k = 0; k < count; ++k) {
      JointVector<double> v0{}, v1{}, q1{};
      // Gentler accelerations than the step check's test (chain_guard_test.cc):
      // a box is verified by one enclosure over the whole period, which the
      // random arms' steps of up to 12 rad/s^2 seldom fit within their
      // torque limits (they take several pieces).
      const JointVector<double> q0 = RandomState(rng, chain, k % 2 == 0 ? 0.7 : 0.1, &v0);
      for (int i = 0; i < chain.size(); ++i) {
        v1[i] = v0[i] + Uniform(rng, -1.0, 1.0) * period;
        q1[i] = q0[i] + 0.5 * (v0[i] + v1[i]) * period + Uniform(rng, -0.2, 0.2) * period * period;
      }
      const ChainMotionEnclosure step = EncloseChainStep(model, q0, v0, q1, v1);
      ChainMotionBox box;
      const double scale = std::pow(10.0, Uniform(rng, -4.0, -1.0));
      for (int i = 0; i < chain.size(); ++i) {
        box.box.q[i] = Grown(rng, step.q[i], scale);
        box.box.v[i] = Grown(rng, step.v[i], 10.0 * scale);
        box.box.a[i] = Grown(rng, step.a[i], 100.0 * scale);
      }
      CheckCounters counters;
      if (!VerifyChainMotionBox(model, &box, &counters)) {
        ++refused;
        continue;
      }
      ++verified;
      ASSERT_TRUE(MotionBoxHolds(box, model.joints, step));
      const std::string where = chain.name + " box " + std::to_string(k);
      const ChainSegment segment = ChainHermiteSegment(chain.size(), q0, v0, q1, v1, 0.0, period);
      JointVector<double> q{}, v{}, a{};
      for (int s = 0; s <= 200; ++s) {
        EvaluateChainSegment(segment, period * s / 200.0, &q, &v, &a);
        oracle.Check(q, v, a, where + " step");
      }
      for (int p = 0; p < 16; ++p) {
        for (int i = 0; i < chain.size(); ++i) {
          q[i] = PointIn(rng, box.box.q[i]);
          v[i] = PointIn(rng, box.box.v[i]);
          a[i] = PointIn(rng, box.box.a[i]);
        }
        oracle.Check(q, v, a, where + " point");
      }
    }
    std::printf("%s: %ld boxes verified, %ld refused; %ld violations in %ld samples\n",
                chain.name.c_str(), verified, refused, oracle.violations, oracle.samples);
    EXPECT_EQ(oracle.violations, 0) << chain.name << ": " << oracle.first;
    // Not vacuous for the presets and the random arms of 3 and 4 joints.
    // The random arms of 5 and 6 joints seldom verify a box: one enclosure
    // of their dynamics over a whole period's ranges is too wide for their
    // limits (their step checks verify in several pieces), so their boxes
    // are refused and the guard runs the point checks.
    if (chain.name.rfind("random", 0) != 0 || model.joints <= 4) {
      EXPECT_GT(verified, count / 10) << chain.name;
    }
    EXPECT_GT(refused, 0) << chain.name;
  }
}

// What a box holds: nothing before it is verified, and only motion wholly
// inside it.
TEST(ChainMotionBox, HoldsOnlyWhatLiesInside) {
  const ChainGuardModel model =
      MakeChainGuardModel(multibody::Planar3Chain(), Settings(0.01, 0.0, 0.5));
  const JointVector<double> q0{0.1, -0.2, 0.3}, v0{0.2, 0.1, -0.1}, q1{0.102, -0.199, 0.299},
      v1{0.21, 0.1, -0.1};
  const ChainMotionEnclosure step = EncloseChainStep(model, q0, v0, q1, v1);
  ChainMotionBox box;
  box.box = step;
  EXPECT_FALSE(MotionBoxHolds(box, model.joints, step));  // not verified
  CheckCounters counters;
  ASSERT_TRUE(VerifyChainMotionBox(model, &box, &counters));
  EXPECT_EQ(counters.torque_enclosures, 1);
  EXPECT_TRUE(MotionBoxHolds(box, model.joints, step));
  ChainMotionEnclosure poking = step;
  poking.a[2] = Interval(step.a[2].lower(), multibody::NextUp(step.a[2].upper()));
  EXPECT_FALSE(MotionBoxHolds(box, model.joints, poking));
  // Out of work: no enclosure, not verified.
  CheckCounters spent;
  spent.enclosure_limit = 0;
  EXPECT_FALSE(VerifyChainMotionBox(model, &box, &spent));
  EXPECT_EQ(spent.torque_enclosures, 0);
}

// A box of the settings' horizon with the same ranges for every joint.
ChainStopBox SameForEveryJoint(const ChainGuardModel& model, const Interval& q, const Interval& v) {
  ChainStopBox box;
  box.horizon = model.settings.stop_horizon;
  for (int i = 0; i < model.joints; ++i) {
    box.q[i] = q;
    box.v[i] = v;
  }
  return box;
}

// A box is for its own horizon, and holds only the states inside it.
TEST(ChainStopBox, HoldsOnlyItsHorizonsStatesInside) {
  const ChainGuardModel model =
      MakeChainGuardModel(multibody::Planar3Chain(), Settings(0.01, 0.0, 0.5));
  ChainStopBox box = SameForEveryJoint(model, Interval(0.0, 0.01), Interval(0.1, 0.11));
  const JointVector<double> q{0.005, 0.005, 0.005}, v{0.105, 0.105, 0.105};
  EXPECT_FALSE(StopBoxHolds(box, model.joints, box.horizon, q, v));  // not verified
  CheckCounters counters;
  ASSERT_TRUE(VerifyChainStopBox(model, 64, &box, &counters));
  EXPECT_TRUE(StopBoxHolds(box, model.joints, box.horizon, q, v));
  EXPECT_FALSE(StopBoxHolds(box, model.joints, 2.0 * box.horizon, q, v));
  JointVector<double> outside = v;
  outside[1] = multibody::NextUp(0.11);
  EXPECT_FALSE(StopBoxHolds(box, model.joints, box.horizon, q, outside));
  JointVector<double> nan = q;
  nan[0] = NAN;
  EXPECT_FALSE(StopBoxHolds(box, model.joints, box.horizon, nan, v));
  // No box for the stop to the margin-limits.
  box.horizon = kStopAtTheLimits;
  EXPECT_FALSE(VerifyChainStopBox(model, 64, &box, &counters));
}

// A box over a state on its margin-limit still moving towards it, or over
// speeds beyond the speed limit, is refused without an enclosure.
TEST(ChainStopBox, RefusesBoxesWithStatesThatCannotStop) {
  const ChainGuardModel model =
      MakeChainGuardModel(multibody::Planar3Chain(), Settings(0.01, 0.0, 0.5));
  ChainStopBox box = SameForEveryJoint(model, Interval(0.0, 0.01), Interval(-0.01, 0.01));
  box.q[0] = Interval(model.stop_upper[0] - 1e-3, model.stop_upper[0]);
  box.v[0] = Interval(0.5, 0.6);  // the distance left reaches 0
  CheckCounters counters;
  EXPECT_FALSE(VerifyChainStopBox(model, 64, &box, &counters));
  box.q[0] = Interval(0.0, 0.01);
  box.v[0] = Interval(0.0, 1.01 * model.velocity_limit[0]);
  EXPECT_FALSE(VerifyChainStopBox(model, 64, &box, &counters));
  EXPECT_EQ(counters.torque_enclosures, 0);
}

}  // namespace
}  // namespace armguard::safety
