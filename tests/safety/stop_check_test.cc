// The stop check (docs/method.md section 3) against independent oracles: MPFR
// for the power enclosure, a dense RK4 simulation of the critically damped
// stop with the exact double model for soundness, and the paper's scenario.

#include "armguard/systems/safety/stop_check.h"

#include <gtest/gtest.h>
#include <mpfr.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "armguard/testing/paper_arm.h"
#include "armguard/testing/stop_oracle.h"
#include "armguard/tests/safety/random_stop_case.h"

namespace armguard::safety {
namespace {

using test::V2;

// ---- the power enclosure used by the path method ---------------------------

TEST(PowerOnUnit, EnclosesTheMpfrPower) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  mpfr_t base, exponent, exact;
  mpfr_inits2(256, base, exponent, exact, static_cast<mpfr_ptr>(nullptr));
  const long count = test::RandomCount(200000);
  for (long k = 0; k < count; ++k) {
    double b = unit(rng);
    if (k % 4 == 1) b = 1.0 - std::ldexp(unit(rng), -20 - static_cast<int>(30 * unit(rng)));
    if (k % 4 == 2) b = std::ldexp(unit(rng), -static_cast<int>(60 * unit(rng)));
    double e = 300.0 * unit(rng);
    if (k % 3 == 1) e = std::ldexp(unit(rng), -static_cast<int>(40 * unit(rng)));
    if (!(b > 0.0 && b < 1.0)) continue;
    const Interval enclosure = PowerOnUnit(b, b, Point(e));
    mpfr_set_d(base, b, MPFR_RNDN);
    mpfr_set_d(exponent, e, MPFR_RNDN);
    mpfr_pow(exact, base, exponent, MPFR_RNDN);  // 256 bits: far inside any ulp
    ASSERT_GE(mpfr_cmp_d(exact, enclosure.lower()), 0) << b << "^" << e;
    ASSERT_LE(mpfr_cmp_d(exact, enclosure.upper()), 0) << b << "^" << e;
  }
  mpfr_clears(base, exponent, exact, static_cast<mpfr_ptr>(nullptr));
}

TEST(PowerOnUnit, CoversBoxesOfBasesAndExponents) {
  // b^k falls with k and rises with b on [0, 1].
  const Interval r = PowerOnUnit(0.25, 0.5, Interval(1.0, 2.0));
  EXPECT_LE(r.lower(), 0.0625);
  EXPECT_GE(r.upper(), 0.5);
  EXPECT_EQ(PowerOnUnit(0.0, 1.0, Interval(0.5, 3.0)).lower(), 0.0);
  EXPECT_EQ(PowerOnUnit(0.0, 1.0, Interval(0.5, 3.0)).upper(), 1.0);
  // A lower exponent a few subnormals below 0 (outward rounding of 0).
  EXPECT_EQ(PowerOnUnit(0.5, 0.5, Interval(-4.9e-324, 1.0)).upper(), 1.0);
}

// ---- hand-made cases -------------------------------------------------------

class PaperArmStopCheck : public ::testing::Test {
 protected:
  GuardModel model_ = MakeGuardModel(test::PaperArm(), test::PaperSettings(test::kHighCapacity));
  CheckCounters counters_;

  Verdict Check(const V2& q, const V2& v, CheckMethod method = CheckMethod::kPath) {
    return CheckStopPoint(model_, q, v, method, 64, &counters_);
  }
};

TEST_F(PaperArmStopCheck, AtRestIsValidAnywhereInsideTheMarginLimits) {
  EXPECT_EQ(Check({0.0, 0.0}, {0.0, 0.0}), Verdict::kValid);
  EXPECT_EQ(Check({model_.stop_upper[0], model_.stop_lower[1]}, {0.0, 0.0}), Verdict::kValid);
  // Resting an ulp beyond the margin-limit is within the slack.
  EXPECT_EQ(Check({std::nextafter(model_.stop_upper[0], 10.0), 0.0}, {0.0, 0.0}), Verdict::kValid);
  EXPECT_EQ(Check({model_.stop_upper[0] + 1e-6, 0.0}, {0.0, 0.0}), Verdict::kInvalid);
}

TEST_F(PaperArmStopCheck, MovingOutOfTheMarginLimitIsInvalid) {
  EXPECT_EQ(Check({model_.stop_upper[0], 0.0}, {1e-9, 0.0}), Verdict::kInvalid);
  EXPECT_EQ(Check({model_.stop_upper[0], 0.0}, {-0.5, 0.0}), Verdict::kValid);
}

TEST_F(PaperArmStopCheck, SpeedLimitAndNonFiniteStatesAreInvalid) {
  EXPECT_EQ(Check({0.0, 0.0}, {3.0, 0.0}), Verdict::kValid);
  EXPECT_EQ(Check({0.0, 0.0}, {3.0000001, 0.0}), Verdict::kInvalid);
  EXPECT_EQ(Check({NAN, 0.0}, {0.0, 0.0}), Verdict::kInvalid);
  EXPECT_EQ(Check({0.0, 0.0}, {0.0, INFINITY}), Verdict::kInvalid);
  EXPECT_EQ(Check({0.0, 5.0}, {0.0, 0.0}), Verdict::kInvalid);
}

TEST_F(PaperArmStopCheck, TheStartOfTheReferenceIsValidAndAFastApproachIsNot) {
  EXPECT_EQ(Check({-0.5, 0.4}, {2.0, 1.4}), Verdict::kValid);
  EXPECT_EQ(Check({-0.5, 0.4}, {2.0, 1.4}, CheckMethod::kPaperBox), Verdict::kValid);
  // 3 rad/s with 5 cm to go needs 90 rad/s^2: far beyond 1 Nm on joint 2.
  EXPECT_EQ(Check({0.0, model_.stop_upper[1] - 0.05}, {0.0, 3.0}), Verdict::kInvalid);
}

TEST_F(PaperArmStopCheck, BoxesAgreeWithTheirPoints) {
  // A box of slow states near the middle: valid, like its corners.
  StateBox slow{{Interval(-0.1, 0.1), Interval(-0.2, 0.0)},
                {Interval(-0.3, 0.4), Interval(0.0, 0.2)}};
  EXPECT_EQ(CheckStopBox(model_, slow, CheckMethod::kPath, 64, &counters_), Verdict::kValid);
  // Fast states close to the limit: every one invalid.
  StateBox fast{{Interval(0.0, 0.1), Interval(2.0, 2.05)},
                {Interval(1.0, 2.0), Interval(2.5, 3.0)}};
  EXPECT_EQ(CheckStopBox(model_, fast, CheckMethod::kPath, 64, &counters_), Verdict::kInvalid);
  // A box that reaches the margin-limit while moving out of it is not valid.
  StateBox edge{{Interval(2.0, model_.stop_upper[0]), Interval(0.0)},
                {Interval(0.0, 0.5), Interval(0.0)}};
  EXPECT_NE(CheckStopBox(model_, edge, CheckMethod::kPath, 64, &counters_), Verdict::kValid);
  // ... and with a speed that cannot be stopped in the distance left, the
  // necessary condition w^2/e prunes it.
  StateBox hopeless{{Interval(2.0, model_.stop_upper[0]), Interval(0.0)},
                    {Interval(2.9, 3.0), Interval(0.0)}};
  EXPECT_EQ(CheckStopBox(model_, hopeless, CheckMethod::kPath, 64, &counters_), Verdict::kInvalid);
}

// ---- soundness against the dense simulation --------------------------------

// The truth for one payload: max torque and the positions the stop reaches.
// `torque_tolerance` is relative to the limit, `position_tolerance` in rad;
// negative values demand room.
bool TruthValid(const GuardModel& model, const V2& q, const V2& v, double payload,
                double torque_tolerance, double position_tolerance, double step_fraction,
                test::StopTruth* truth_out) {
  const auto arm = multibody::MakeArmModel<double>(model.parameters, payload);
  V2 target;
  for (int i = 0; i < 2; ++i) target[i] = v[i] > 0 ? model.stop_upper[i] : model.stop_lower[i];
  const test::StopTruth truth = test::SimulateStop(arm, q, v, target, step_fraction);
  if (truth_out != nullptr) *truth_out = truth;
  for (int j = 0; j < 2; ++j) {
    if (!(truth.max_torque[j] <= model.torque_limit[j] * (1.0 + torque_tolerance))) {
      return false;
    }
    if (!(truth.min_position[j] >= model.check_lower[j] - position_tolerance)) return false;
    if (!(truth.max_position[j] <= model.check_upper[j] + position_tolerance)) return false;
    if (!(std::fabs(v[j]) <= model.velocity_limit[j])) return false;
  }
  return true;
}

TEST(StopCheckSoundness, NoStateCalledValidNeedsMoreTorqueOrCrossesALimit) {
  std::mt19937_64 rng(20110801);
  const long count = test::RandomCount(10000);
  // RK4 error: with h = 0.02 / kv the local error per step is about
  // (h kv / 2)^5 / 120 = 1e-12 of the state. The oracle measures its effect
  // on the torque against the closed-form stop (max_torque_error); the
  // torque tolerance is set a decade above the largest error allowed, and
  // the position tolerance likewise (the slack is 1e-9 rad).
  const double tolerance = 1e-8;
  double integration_error = 0.0;
  // The samples are h apart, so the sampled maximum may miss a peak between
  // two of them: that can only hide a failure, never invent one.
  long accepted_path = 0, accepted_paper = 0, truly_valid_point = 0, accepted_of_truly = 0;
  for (long k = 0; k < count; ++k) {
    const RandomCase c = MakeRandomCase(rng);
    const GuardModel model = MakeGuardModel(c.arm, c.settings);
    CheckCounters counters;
    const Verdict path = CheckStopPoint(model, c.q, c.v, CheckMethod::kPath, 32, &counters);
    const Verdict paper = CheckStopPoint(model, c.q, c.v, CheckMethod::kPaperBox, 1, &counters);
    if (paper == Verdict::kValid) {
      ++accepted_paper;
      ASSERT_EQ(path, Verdict::kValid) << "the paper check accepted a state the path check did not";
    }
    const double payloads[3] = {c.settings.payload_lower,
                                0.5 * (c.settings.payload_lower + c.settings.payload_upper),
                                c.settings.payload_upper};
    if (path == Verdict::kValid) {
      ++accepted_path;
      for (double payload : payloads) {
        test::StopTruth truth;
        ASSERT_TRUE(TruthValid(model, c.q, c.v, payload, tolerance, tolerance, 0.02, &truth))
            << "case " << k << ": q = (" << c.q[0] << ", " << c.q[1] << "), v = (" << c.v[0] << ", "
            << c.v[1] << "), payload " << payload << ": max torque (" << truth.max_torque[0] << ", "
            << truth.max_torque[1] << ") limit (" << model.torque_limit[0] << ", "
            << model.torque_limit[1] << "), positions [" << truth.min_position[0] << ", "
            << truth.max_position[0] << "] x [" << truth.min_position[1] << ", "
            << truth.max_position[1] << "] within [" << model.check_lower[0] << ", "
            << model.check_upper[0] << "] x [" << model.check_lower[1] << ", "
            << model.check_upper[1] << "], steps " << truth.steps;
        for (int j = 0; j < 2; ++j) {
          integration_error =
              std::max(integration_error, truth.max_torque_error[j] / model.torque_limit[j]);
        }
      }
    }
    // Tightness, where the truth is cheap to state: a point payload, and a
    // state whose stop needs at most 98 % of the torque.
    if (c.settings.payload_lower == c.settings.payload_upper) {
      bool inside = true;
      for (int i = 0; i < 2; ++i) {
        inside = inside && c.q[i] > model.stop_lower[i] && c.q[i] < model.stop_upper[i];
      }
      if (inside &&
          TruthValid(model, c.q, c.v, c.settings.payload_lower, -0.02, 0.0, 0.02, nullptr)) {
        ++truly_valid_point;
        if (path == Verdict::kValid) ++accepted_of_truly;
      }
    }
  }
  EXPECT_LT(integration_error, tolerance / 10.0);
  std::printf(
      "stop check: %ld states, path accepted %ld, paper accepted %ld; "
      "of %ld with 2%% torque room (point payload) the path accepted %ld; "
      "largest RK4 torque error %.2e of the limit\n",
      count, accepted_path, accepted_paper, truly_valid_point, accepted_of_truly,
      integration_error);
  // A check that accepts nothing is sound too: make sure this one is useful.
  EXPECT_GT(accepted_path, count / 10);
  EXPECT_GE(accepted_of_truly, 0.95 * truly_valid_point);
}

TEST(StopCheckSoundness, BoxVerdictsHoldForTheirPoints) {
  // A valid box must contain only truly valid states; an invalid one only
  // truly invalid states (sampled: corners and random points).
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const long count = test::RandomCount(2000);
  long valid_boxes = 0, invalid_boxes = 0;
  for (long k = 0; k < count; ++k) {
    const RandomCase c = MakeRandomCase(rng);
    const GuardModel model = MakeGuardModel(c.arm, c.settings);
    StateBox box;
    for (int i = 0; i < 2; ++i) {
      const double wq = 0.05 * unit(rng) * (model.stop_upper[i] - model.stop_lower[i]);
      const double wv = 0.1 * unit(rng) * model.velocity_limit[i];
      box.q[i] = Interval(c.q[i] - wq, c.q[i] + wq);
      box.v[i] = Interval(c.v[i] - wv, c.v[i] + wv);
    }
    CheckCounters counters;
    const Verdict verdict = CheckStopBox(model, box, CheckMethod::kPath, 32, &counters);
    if (verdict == Verdict::kUndecided) continue;
    (verdict == Verdict::kValid ? valid_boxes : invalid_boxes) += 1;
    for (int sample = 0; sample < 6; ++sample) {
      V2 q, v;
      for (int i = 0; i < 2; ++i) {
        const double a = sample < 4 ? double((sample >> i) & 1) : unit(rng);
        const double b = sample < 4 ? double((sample >> (1 - i)) & 1) : unit(rng);
        q[i] = box.q[i].lower() + a * (box.q[i].upper() - box.q[i].lower());
        v[i] = box.v[i].lower() + b * (box.v[i].upper() - box.v[i].lower());
      }
      bool inside = true;
      for (int i = 0; i < 2; ++i) {
        const double target = v[i] > 0 ? model.stop_upper[i] : model.stop_lower[i];
        if (v[i] != 0.0 && !((v[i] > 0 ? target - q[i] : q[i] - target) > 0.0)) inside = false;
      }
      const double payload = c.settings.payload_lower +
                             unit(rng) * (c.settings.payload_upper - c.settings.payload_lower);
      if (verdict == Verdict::kValid) {
        ASSERT_TRUE(inside) << "case " << k;
        ASSERT_TRUE(TruthValid(model, q, v, payload, 1e-8, 1e-8, 0.02, nullptr)) << "case " << k;
      } else if (inside) {
        // Invalid means no payload in the interval lets it stop; the
        // sampled payload must fail.
        ASSERT_FALSE(TruthValid(model, q, v, payload, -1e-8, -1e-8, 0.02, nullptr)) << "case " << k;
      }
    }
  }
  std::printf("boxes: %ld valid, %ld invalid of %ld\n", valid_boxes, invalid_boxes, count);
  EXPECT_GT(valid_boxes, count / 20);
  EXPECT_GT(invalid_boxes, count / 20);
}

// ---- the paper's scenario --------------------------------------------------

// Last time at which a check accepts the reference state (51) (scan step
// 1e-4 s), and the truth's last time.
TEST(StopCheckPaperScenario, AcceptanceAlongTheReference) {
  const GuardModel model =
      MakeGuardModel(test::PaperArm(), test::PaperSettings(test::kHighCapacity));
  const double step = 1e-4;
  double last_box = -1.0, last_path = -1.0, last_truth = -1.0;
  CheckCounters counters;
  for (int k = 0; k * step < 1.6; ++k) {
    const double t = k * step;
    const V2 q{-0.5 + 2.0 * t, 0.4 + 1.4 * t}, v{2.0, 1.4};
    if (CheckStopPoint(model, q, v, CheckMethod::kPaperBox, 1, &counters) == Verdict::kValid) {
      if (k > 0) {
        EXPECT_NEAR(t, last_box + step, 1e-9) << "the box check's accepted set has a gap";
      }
      last_box = t;
    }
    if (CheckStopPoint(model, q, v, CheckMethod::kPath, 64, &counters) == Verdict::kValid) {
      last_path = t;
    }
    // The truth (a dense simulation each) on a 0.01 s grid, and on the
    // scan's grid where the boundary is.
    const bool near_boundary = t >= 1.10 && t <= 1.25;
    if ((near_boundary || k % 100 == 0) && q[0] < model.stop_upper[0] &&
        q[1] < model.stop_upper[1] && TruthValid(model, q, v, 0.0, 0.0, 0.0, 0.02, nullptr)) {
      EXPECT_TRUE(near_boundary || t < 1.10) << "truly valid again at " << t;
      if (near_boundary || last_truth < 0.0) last_truth = t;
    } else if (k % 100 == 0) {
      EXPECT_GT(t, 1.10) << "truly invalid at " << t;
    }
  }
  std::printf(
      "along the reference: box check until %.4f s, path check until %.4f s, "
      "truth until %.4f s\n",
      last_box, last_path, last_truth);
  // docs/method.md: path check and truth at 1.167 s. Its three figures (1.132,
  // 1.167, 1.167) are all consistent with the last accepted time on a 1 ms
  // grid, i.e. a last accepted time in [figure, figure + 1 ms) on this
  // finer scan.
  EXPECT_GE(last_truth, 1.167);
  EXPECT_LT(last_truth, 1.168);
  EXPECT_GE(last_path, 1.167);
  EXPECT_LT(last_path, 1.168);
  // Sound and tight: never after the truth, at most one scan step before.
  EXPECT_LE(last_path, last_truth);
  EXPECT_GE(last_path, last_truth - step - 1e-9);
  // The box check stops earlier. docs/method.md reports 1.132 s for an
  // independent prototype's box check; the guard's natural evaluation of
  // the same box (32) is tighter, see the next test.
  EXPECT_LT(last_box, last_path);
  EXPECT_GE(last_box, 1.132);
}

// docs/method.md: over 3000 random states at low capacity an independent
// prototype's box check accepted 1745 of the 2233 truly valid ones, its path
// check all of them, neither any invalid one.
TEST(StopCheckPaperScenario, RandomStatesAtLowCapacity) {
  const GuardModel model =
      MakeGuardModel(test::PaperArm(), test::PaperSettings(test::kLowCapacity));
  std::mt19937_64 rng(3000);
  const double limit = 2.0 * M_PI / 3.0;
  std::uniform_real_distribution<double> position(-limit, limit), speed(-3.0, 3.0);
  long truly_valid = 0, box = 0, path = 0, box_of_truly = 0, path_of_truly = 0;
  CheckCounters counters;
  for (int k = 0; k < 3000; ++k) {
    const V2 q{position(rng), position(rng)}, v{speed(rng), speed(rng)};
    bool inside = true;
    for (int i = 0; i < 2; ++i) {
      inside = inside && q[i] > model.stop_lower[i] && q[i] < model.stop_upper[i];
    }
    const bool truth = inside && TruthValid(model, q, v, 0.0, 0.0, 0.0, 0.02, nullptr);
    const bool by_box =
        CheckStopPoint(model, q, v, CheckMethod::kPaperBox, 1, &counters) == Verdict::kValid;
    const bool by_path =
        CheckStopPoint(model, q, v, CheckMethod::kPath, 32, &counters) == Verdict::kValid;
    truly_valid += truth;
    box += by_box;
    path += by_path;
    box_of_truly += by_box && truth;
    path_of_truly += by_path && truth;
    if (by_box) {
      EXPECT_TRUE(by_path);
    }
  }
  std::printf(
      "3000 random states, low capacity: %ld truly valid; box check accepted %ld, "
      "path check %ld of them\n",
      truly_valid, box_of_truly, path_of_truly);
  EXPECT_EQ(box, box_of_truly) << "the box check accepted a truly invalid state";
  EXPECT_EQ(path, path_of_truly) << "the path check accepted a truly invalid state";
  EXPECT_LT(box_of_truly, path_of_truly);
  // States within a hair of the torque limit may stay undecided within the
  // piece budget; they are rare.
  EXPECT_GE(path_of_truly, truly_valid - 3);
}

// The paper's box check with the mass-matrix product expanded,
// alpha a0 + delta a1 + beta cos q2 (2 a0 + a1) (a0 twice): a wider natural
// evaluation of the same box (32) than the guard's, which forms M(q) first.
Verdict ExpandedBoxCheck(const GuardModel& model, const V2& q, const V2& v) {
  Vec2<Interval> qb, vb, ab;
  for (int i = 0; i < 2; ++i) {
    const int d = v[i] > 0 ? 1 : -1;
    const double target = d > 0 ? model.stop_upper[i] : model.stop_lower[i];
    const Interval e = d > 0 ? target - Point(q[i]) : Point(q[i]) - target;
    if (!(e.lower() > 0.0)) return Verdict::kInvalid;
    const Interval rho(0.0, 1.0);
    qb[i] = d > 0 ? target - e * rho : target + e * rho;
    vb[i] = Point(v[i]) * rho;
    ab[i] = -(double(d) * (Square(Point(v[i])) / e)) * rho;
  }
  const auto& arm = model.arm;
  const Interval bc = arm.beta * cos(qb[1]), h = arm.beta * sin(qb[1]);
  const Vec2<Interval> tau{arm.alpha * ab[0] + arm.delta * ab[1] + bc * (2.0 * ab[0] + ab[1]) -
                               h * (2.0 * vb[0] * vb[1] + Square(vb[1])),
                           arm.delta * (ab[0] + ab[1]) + bc * ab[0] + h * Square(vb[0])};
  return TorqueVerdict(tau, model.torque_limit);
}

// docs/method.md's 1.132 s for the box check is reproduced by that expanded
// evaluation: the prototype's box check evaluated (31) that way. The
// guard's own evaluation is tighter (1.160 s, previous test).
TEST(StopCheckPaperScenario, TheExpandedBoxEvaluationStopsAt1132) {
  const GuardModel model =
      MakeGuardModel(test::PaperArm(), test::PaperSettings(test::kHighCapacity));
  const double step = 1e-4;
  double last = -1.0;
  for (int k = 0; k * step < 1.6; ++k) {
    const double t = k * step;
    const V2 q{-0.5 + 2.0 * t, 0.4 + 1.4 * t}, v{2.0, 1.4};
    if (q[0] >= model.stop_upper[0] || q[1] >= model.stop_upper[1]) break;
    if (ExpandedBoxCheck(model, q, v) == Verdict::kValid) last = t;
  }
  std::printf("expanded box evaluation accepts the reference until %.4f s\n", last);
  // On docs/method.md's 1 ms grid (see the previous test): 1.132 s.
  EXPECT_GE(last, 1.132);
  EXPECT_LT(last, 1.133);
}

}  // namespace
}  // namespace armguard::safety
