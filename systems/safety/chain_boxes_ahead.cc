#include "armguard/systems/safety/chain_boxes_ahead.h"

#include <algorithm>
#include <cmath>

#include "armguard/systems/safety/chain_controller_brake_condition.h"

namespace armguard::safety {
namespace {

// A box grows by this fraction of its extrapolated reach on both sides, so
// that a reference that bends a little stays inside it; and by at least
// kFloor (relative) so that a joint at rest gets a box of some width.
constexpr double kSlack = 0.25;
constexpr double kFloor = 1e-9;

// `now` moved on over `ahead` s at the rate `rate` with the curvature
// `curvature` (x + rate t + curvature t^2 / 2, t in [0, ahead]), widened.
// Only where the next candidates will fall: the box is verified as it is,
// so this need not be rigorous.
Interval Ahead(const Interval& now, double rate, double curvature, double ahead) {
  const double first = rate * ahead, second = 0.5 * curvature * ahead * ahead;
  const double lower = now.lower() + std::min(0.0, first) + std::min(0.0, second);
  const double upper = now.upper() + std::max(0.0, first) + std::max(0.0, second);
  const double widen = kSlack * (std::fabs(first) + std::fabs(second)) +
                       kFloor * (1.0 + std::max(std::fabs(lower), std::fabs(upper)));
  return Interval(lower - widen, upper + widen);
}

// The rates at the end of a Hermite step: q'' and q''' there.
struct EndRates {
  JointVector<double> acceleration{}, jerk{};
};

EndRates RatesAtEnd(const ChainSegment& step) {
  EndRates rates;
  const double t = step.period;
  for (int i = 0; i < step.joints; ++i) {
    const HermiteCoefficients<double> h =
        MakeHermite(step.q0[i], step.v0[i], step.q1[i], step.v1[i], t);
    rates.acceleration[i] = (2.0 * h.c2 + 6.0 * h.c3) / (t * t);
    rates.jerk[i] = 6.0 * h.c3 / (t * t * t);
  }
  return rates;
}

// Builds and verifies a box of one kind when the last did not answer:
// `verify(periods)` builds one reaching that far and answers whether it
// verified. The reach doubles after a box verified and halves after one
// failed; at the shortest reach a failure rests the kind a while.
template <typename Verify>
void Refresh(bool answered, ChainLookahead* lookahead, Verify&& verify) {
  constexpr int kShortestLookahead = 2;
  if (answered) return;
  if (lookahead->rest > 0) {
    --lookahead->rest;
    return;
  }
  if (verify(lookahead->periods)) {
    lookahead->periods = std::min(2 * lookahead->periods, kLongestLookahead);
  } else if (lookahead->periods > kShortestLookahead) {
    lookahead->periods /= 2;
  } else {
    lookahead->rest = kLookaheadRest;
  }
}

// A box check's own work bound within what the sample has left.
CheckCounters BoxCounters(const CheckCounters& sample) {
  CheckCounters counters;
  counters.enclosure_limit = std::min<long>(
      kMaxBoxPieces, std::max(0L, sample.enclosure_limit - sample.torque_enclosures));
  return counters;
}

}  // namespace

void RefreshChainBoxesAhead(const ChainGuardModel& model, const ChainSegment& step, double horizon,
                            ChainBoxAnswers answers, ChainBoxesAhead* boxes,
                            CheckCounters* counters) {
  const int n = model.joints;
  const double period = model.settings.period;
  const EndRates rates = RatesAtEnd(step);
  const bool finite_horizon = std::isfinite(horizon);
  Refresh(answers.stop || !finite_horizon, &boxes->stop_lookahead, [&](int periods) {
    const double ahead = periods * period;
    ChainStopBox box;
    box.horizon = horizon;
    for (int i = 0; i < n; ++i) {
      box.q[i] = Ahead(Point(step.q1[i]), step.v1[i], rates.acceleration[i], ahead);
      box.v[i] = Ahead(Point(step.v1[i]), rates.acceleration[i], rates.jerk[i], ahead);
    }
    CheckCounters box_counters = BoxCounters(*counters);
    const bool verified = VerifyChainStopBox(model, kMaxBoxPieces, &box, &box_counters);
    counters->torque_enclosures += box_counters.torque_enclosures;
    if (verified) boxes->stop = box;
    return verified;
  });
  Refresh(answers.step, &boxes->motion_lookahead, [&](int periods) {
    const double ahead = periods * period;
    const ChainMotionEnclosure now = EncloseChainStep(model, step.q0, step.v0, step.q1, step.v1);
    ChainMotionBox box;
    for (int i = 0; i < n; ++i) {
      box.box.q[i] = Ahead(now.q[i], step.v1[i], rates.acceleration[i], ahead);
      box.box.v[i] = Ahead(now.v[i], rates.acceleration[i], rates.jerk[i], ahead);
      box.box.a[i] = Ahead(now.a[i], rates.jerk[i], 0.0, ahead);
    }
    CheckCounters box_counters = BoxCounters(*counters);
    // With a controller-brake condition the box must keep it too
    // (chain_controller_brake_condition.h): a step inside it then needs no
    // brake check of its own. That check has its own bound
    // (kMaxBrakeConditionWork) within what the sample has left: it costs
    // more than kMaxBoxPieces, and a box that keeps it spares that cost at
    // every sample it answers for.
    bool verified = VerifyChainMotionBox(model, &box, &box_counters);
    counters->torque_enclosures += box_counters.torque_enclosures;
    if (verified && model.settings.controller_brake) {
      CheckCounters brake_counters;
      brake_counters.enclosure_limit =
          std::max(0L, counters->enclosure_limit - counters->torque_enclosures);
      verified = KeepsChainControllerBrake(model, box.box, &brake_counters);
      counters->torque_enclosures += brake_counters.torque_enclosures;
    }
    if (verified) boxes->motion = box;
    return verified;
  });
}

}  // namespace armguard::safety
