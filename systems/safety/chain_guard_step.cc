#include "armguard/systems/safety/chain_guard_step.h"

#include <algorithm>
#include <cmath>

#include "armguard/systems/safety/chain_candidate_screen.h"
#include "armguard/systems/safety/chain_controller_brake_condition.h"
#include "armguard/systems/safety/chain_step_check.h"

namespace armguard::safety {
namespace {

// Gentler candidates tried when the controller-brake condition rejected a
// verified one (ChainGuardStep()): halvings of the picked candidate's
// weights, down to 1/16.
constexpr int kGentlerSteps = 4;

bool Usable(int n, const JointVector<double>& q, const JointVector<double>& v) {
  for (int i = 0; i < n; ++i) {
    if (!(std::fabs(q[i]) <= kMaxReferenceMagnitude && std::fabs(v[i]) <= kMaxReferenceMagnitude)) {
      return false;  // NaN fails the comparison too
    }
  }
  return true;
}

bool WithinLimits(const ChainGuardModel& model, const JointVector<double>& q,
                  const JointVector<double>& v) {
  for (int i = 0; i < model.joints; ++i) {
    if (!(q[i] >= model.check_lower[i] && q[i] <= model.check_upper[i] &&
          std::fabs(v[i]) <= model.velocity_limit[i])) {
      return false;
    }
  }
  return true;
}

// The sample's search: its counters, the committed state it starts from and
// the reference it aims at.
class Search {
 public:
  Search(const ChainGuardModel& model, const ChainGuardState& state,
         const JointVector<double>& q_ref, const JointVector<double>& v_ref,
         ChainGuardStatistics* statistics)
      : model_(model), state_(state), q_ref_(q_ref), v_ref_(v_ref), statistics_(statistics) {
    counters_.enclosure_limit = model.settings.max_enclosures;
  }

  // The Hermite step from the committed state to (q1, v1) over the period,
  // and a stop from its end: the stop of the settings' horizon, or the stop
  // to the margin-limits when the shorter one is ruled out (docs/method.md
  // section 8, "The stop horizon"). verified_horizon() is the one verified.
  // With a controller-brake condition the step must keep it too
  // (chain_controller_brake_condition.h), checked last: it costs 40-75
  // enclosures on the PUMA 560, the guard's own checks a few, and most
  // candidates that fail fail those. A step inside the motion box ahead
  // keeps it already (the box was verified with the condition,
  // chain_boxes_ahead.h).
  bool Verifies(const JointVector<double>& q1, const JointVector<double>& v1) {
    if (!GuardChecksVerify(q1, v1)) return false;
    if (!model_.settings.controller_brake || answers_.step) return true;
    const ChainSegment step =
        ChainHermiteSegment(model_.joints, state_.q, state_.v, q1, v1, 0.0, model_.settings.period);
    ++statistics_->brake_checks;
    if (KeepsChainControllerBrake(model_, StatesOf(step), &counters_)) return true;
    brake_rejected_ = true;
    return false;
  }

  // Some candidate the guard's own checks verified did not keep the
  // controller-brake condition.
  bool brake_rejected() const { return brake_rejected_; }

  // The guard's own checks of Verifies(): the step, and the stop from its end.
  bool GuardChecksVerify(const JointVector<double>& q1, const JointVector<double>& v1) {
    ++statistics_->candidates;
    const ChainGuardSettings& s = model_.settings;
    answers_ = ChainBoxAnswers{};
    // A candidate inside the verified boxes needs no check of its own
    // (chain_boxes_ahead.h); its step enclosure is what the step check
    // would enclose first.
    if (s.boxes_ahead && StopBoxHolds(state_.boxes.stop, model_.joints, s.stop_horizon, q1, v1)) {
      answers_.stop = true;
      ++statistics_->box_answers;
      answers_.step = MotionBoxHolds(state_.boxes.motion, model_.joints,
                                     EncloseChainStep(model_, state_.q, state_.v, q1, v1));
      if (answers_.step) {
        ++statistics_->box_answers;
      } else if (!ChainStepPasses(model_, ChainHermiteSegment(model_.joints, state_.q, state_.v, q1,
                                                              v1, 0.0, s.period))) {
        ++statistics_->screened;
        return false;
      } else if (CheckChainStep(model_, state_.q, state_.v, q1, v1, s.max_step_pieces,
                                &counters_) != Verdict::kValid) {
        return false;
      }
      verified_horizon_ = s.stop_horizon;
      return true;
    }
    // The screen first (chain_candidate_screen.h): most candidates of a
    // bisection that fail exceed a limit at a sample, which costs a few
    // double evaluations to see and hundreds of enclosures to prove.
    const ChainSegment step =
        ChainHermiteSegment(model_.joints, state_.q, state_.v, q1, v1, 0.0, model_.settings.period);
    if (!ChainStepPasses(model_, step)) {
      ++statistics_->screened;
      return false;
    }
    bool step_verified = false;
    for (const double horizon : {s.stop_horizon, kStopAtTheLimits}) {
      if (!ChainStopPasses(model_, MakeChainStopPlan(model_, q1, v1, horizon))) {
        if (std::isinf(horizon)) break;
        continue;  // the shorter stop needs more torque than the arm has
      }
      if (!step_verified) {
        if (CheckChainStep(model_, state_.q, state_.v, q1, v1, s.max_step_pieces, &counters_) !=
            Verdict::kValid) {
          return false;
        }
        step_verified = true;
      }
      const Verdict stop =
          CheckChainStopPoint(model_, q1, v1, horizon, s.max_stop_pieces, &counters_);
      if (stop == Verdict::kValid) {
        verified_horizon_ = horizon;
        return true;
      }
      // Undecided: the longer stop sweeps more and would not be decided
      // either. Invalid: the shorter stop's torque is too much; try the longer.
      if (stop == Verdict::kUndecided || std::isinf(horizon)) return false;
    }
    if (!step_verified) ++statistics_->screened;
    return false;
  }

  // The LIMIT search's look at a candidate in doubles, no enclosure: the
  // screens of the step and of a stop from its end (the settings' horizon,
  // else to the margin-limits), every sampled torque within (1 -
  // search_headroom) of its limit. A candidate that passes has that room
  // at the samples, so the checks verify it in few pieces.
  bool Probe(const JointVector<double>& q1, const JointVector<double>& v1) {
    ++statistics_->probes;
    const ChainGuardSettings& s = model_.settings;
    const ChainSegment step =
        ChainHermiteSegment(model_.joints, state_.q, state_.v, q1, v1, 0.0, s.period);
    if (!ChainStepPasses(model_, step, s.search_headroom)) return false;
    for (const double horizon : {s.stop_horizon, kStopAtTheLimits}) {
      if (ChainStopPasses(model_, MakeChainStopPlan(model_, q1, v1, horizon), s.search_headroom)) {
        return true;
      }
    }
    return false;
  }

  // The stop horizon of the candidate Verifies() last verified.
  double verified_horizon() const { return verified_horizon_; }
  // Which of its checks the boxes answered.
  ChainBoxAnswers box_answers() const { return answers_; }

  // The LIMIT objective (docs/method.md section 8): (53) in velocity
  // units with the velocity error to the reference in place of the
  // velocity change, so that LIMIT steps converge on the reference's
  // state and TRACK resumes.
  double Objective(const JointVector<double>& q1, const JointVector<double>& v1) const {
    const double lambda = model_.settings.lambda, scale = 2.0 / model_.settings.period;
    double position = 0.0, velocity = 0.0;
    for (int i = 0; i < model_.joints; ++i) {
      position += (q1[i] - q_ref_[i]) * (q1[i] - q_ref_[i]);
      velocity += (v1[i] - v_ref_[i]) * (v1[i] - v_ref_[i]);
    }
    return (1.0 - lambda) * scale * scale * position + lambda * velocity;
  }

  CheckCounters& counters() { return counters_; }

 private:
  const ChainGuardModel& model_;
  const ChainGuardState& state_;
  const JointVector<double>& q_ref_;
  const JointVector<double>& v_ref_;
  ChainGuardStatistics* statistics_;
  CheckCounters counters_;
  double verified_horizon_ = kStopAtTheLimits;
  ChainBoxAnswers answers_;
  bool brake_rejected_ = false;
};

// The verified stop the committed state follows on BRAKE: the stop under
// way continues, otherwise the stop from the committed state starts.
struct StopToFollow {
  ChainStopPlan plan;
  double elapsed = 0.0;  ///< s of it already run at the sample
};

StopToFollow StopFrom(const ChainGuardModel& model, const ChainGuardState& state) {
  if (state.segment.kind == ChainSegmentKind::kStop) {
    return {state.segment.stop, state.segment.stop_elapsed + model.settings.period};
  }
  return {MakeChainStopPlan(model, state.q, state.v, state.stop_horizon), 0.0};
}

}  // namespace

ChainGuardState MakeInitialChainGuardState(const ChainGuardModel& model,
                                           const JointVector<double>& q,
                                           const JointVector<double>& v, double time) {
  const double period = model.settings.period;
  ChainGuardState state;
  state.q = q;
  state.v = v;
  JointVector<double> q_before{};
  for (int i = 0; i < model.joints; ++i) q_before[i] = q[i] - v[i] * period;
  state.segment = ChainHermiteSegment(model.joints, q_before, v, q, v, time - period, period);
  return state;
}

ChainReferenceState EvaluateChainControlledStop(int joints, const ChainControlledStop& stop,
                                                double time) {
  ChainReferenceState state;
  for (int i = 0; i < joints; ++i) {
    const ControlledStopJoint joint = EvaluateControlledStopJoint(
        stop.q[i], stop.v[i], stop.time_constant, time - stop.start_time);
    state.q[i] = joint.q;
    state.v[i] = joint.v;
  }
  return state;
}

void RequestChainControlledStop(const ChainGuardModel& model, double time_constant,
                                ChainGuardState* state) {
  StartControlledStop(time_constant, model.joints, model.stop_lower.data(), model.stop_upper.data(),
                      state);
}

void ChainGuardStep(const ChainGuardModel& model, double time,
                    const ChainReferenceState& reference_now,
                    const ChainReferenceState& reference_next, ChainGuardState* state,
                    ChainGuardStatistics* statistics) {
  *statistics = ChainGuardStatistics{};
  // While stopping, the controlled stop is the reference.
  const ChainReferenceState now =
      state->stopping ? EvaluateChainControlledStop(model.joints, state->controlled_stop, time)
                      : reference_now;
  const ChainReferenceState next =
      state->stopping ? EvaluateChainControlledStop(model.joints, state->controlled_stop,
                                                    time + model.settings.period)
                      : reference_next;
  const JointVector<double>& q_ref = next.q;
  const JointVector<double>& v_ref = next.v;
  const int n = model.joints;
  const double period = model.settings.period;
  // LIMIT aims at the reference's next state pulled inside the
  // margin-limits (a joint whose reference is beyond its limit is best
  // held at the limit, at rest): a target no candidate can reach would
  // make every alpha of the family fail for the sake of one joint.
  JointVector<double> target_q{}, target_v{};
  for (int i = 0; i < n; ++i) {
    target_q[i] = std::clamp(q_ref[i], model.stop_lower[i], model.stop_upper[i]);
    target_v[i] = target_q[i] == q_ref[i] ? v_ref[i] : 0.0;
  }
  Search search(model, *state, target_q, target_v, statistics);
  if (!Usable(n, state->q, state->v) || !WithinLimits(model, state->q, state->v)) {
    statistics->fault |= kFaultStateOutOfLimits;
  }
  if (!state->verified && statistics->fault == kFaultNone) {
    for (const double horizon : {model.settings.stop_horizon, kStopAtTheLimits}) {
      const Verdict verdict = CheckChainStopPoint(
          model, state->q, state->v, horizon, model.settings.max_stop_pieces, &search.counters());
      if (verdict == Verdict::kValid) {
        state->verified = true;
        state->stop_horizon = horizon;
      }
      if (verdict != Verdict::kInvalid) break;
    }
  }
  const StopToFollow stop = StopFrom(model, *state);
  // `horizon`: the stop horizon the segment's end state was verified with.
  const auto finish = [&](const ChainSegment& segment, GuardMode mode, double horizon) {
    state->segment = segment;
    state->stop_horizon = horizon;
    state->q = segment.q1;
    state->v = segment.v1;
    state->mode = mode;
    statistics->mode = mode;
    statistics->torque_enclosures = search.counters().torque_enclosures;
    statistics->budget_cut = search.counters().cut;
    statistics->objective = search.Objective(segment.q1, segment.v1);
  };
  const auto brake = [&] {
    // A point of a verified stop is valid, so `verified` carries over.
    if (!state->verified) statistics->fault |= kFaultUnverifiedStop;
    finish(ChainStopSegment(stop.plan, stop.elapsed, time, period), GuardMode::kBrake,
           state->stop_horizon);
    if (model.settings.controller_brake) {
      // BRAKE follows the verified stop whatever the condition says;
      // whether this period of it keeps the condition is reported, with
      // what the sample's work bound leaves (not verified when nothing is
      // left; the report does not count as a cut of the search).
      CheckCounters report;
      report.enclosure_limit =
          std::max(0L, model.settings.max_enclosures - statistics->torque_enclosures);
      statistics->brake_unverified =
          !KeepsChainControllerBrake(model, StatesOf(state->segment), &report);
      statistics->torque_enclosures += report.torque_enclosures;
    }
  };
  if (!Usable(n, q_ref, v_ref) || !Usable(n, now.q, now.v)) {
    bool finite = true;
    for (int i = 0; i < n; ++i) {
      finite = finite && std::isfinite(q_ref[i]) && std::isfinite(v_ref[i]) &&
               std::isfinite(now.q[i]) && std::isfinite(now.v[i]);
    }
    statistics->fault |= finite ? kFaultReferenceOutOfRange : kFaultNonFiniteReference;
    brake();
    return;
  }
  // TRACK: the reference's next state plus the error cubic's value after
  // one period of a join over `periods` periods (1: the reference itself).
  for (int periods = 1; periods <= model.settings.max_join_periods; periods *= 2) {
    JointVector<double> q1{}, v1{};
    const double length = periods * period, x = 1.0 / periods;
    // Hermite basis h00 = 1 - 3x^2 + 2x^3, h10 = x - 2x^2 + x^3 and their
    // derivatives, the error going from (e, e') to (0, 0) over `length`.
    const double h00 = 1.0 - x * x * (3.0 - 2.0 * x), h10 = x * (1.0 - x) * (1.0 - x);
    const double dh00 = 6.0 * x * (x - 1.0), dh10 = (1.0 - x) * (1.0 - 3.0 * x);
    for (int i = 0; i < n; ++i) {
      const double e = state->q[i] - now.q[i], de = state->v[i] - now.v[i];
      q1[i] = q_ref[i] + (periods == 1 ? 0.0 : h00 * e + h10 * length * de);
      v1[i] = v_ref[i] + (periods == 1 ? 0.0 : (dh00 * e + dh10 * length * de) / length);
    }
    if (search.Verifies(q1, v1)) {
      statistics->alpha = 1.0;
      statistics->join_periods = periods;
      state->verified = true;
      const ChainSegment step = ChainHermiteSegment(n, state->q, state->v, q1, v1, time, period);
      if (model.settings.boxes_ahead) {
        RefreshChainBoxesAhead(model, step, search.verified_horizon(), search.box_answers(),
                               &state->boxes, &search.counters());
      }
      finish(step, GuardMode::kTrack, search.verified_horizon());
      return;
    }
    if (search.counters().Spent()) break;
  }
  // The family: constant-acceleration steps from the committed state,
  // a(alpha) = a_stop + alpha (a_ref - a_stop), a_stop the stop's mean
  // acceleration over the period and a_ref the objective's unconstrained
  // minimiser.
  JointVector<double> q_stop{}, v_stop{}, unused{};
  EvaluateChainStop(stop.plan, stop.elapsed + period, &q_stop, &v_stop, &unused);
  const double lambda = model.settings.lambda;
  // a_ref is clamped to twice each joint's reach tau_max_i / M_ii(q) from
  // a_stop: far from the reference (1 rad off at T = 1 ms asks for 10^6
  // rad/s^2) the family would otherwise be all out of reach but for alphas
  // finer than its bisection resolves.
  const multibody::JointMatrix<double> mass =
      multibody::MassMatrix(model.payload_end_arms[1], state->q);
  JointVector<double> a_stop{}, a_ref{};
  for (int i = 0; i < n; ++i) {
    a_stop[i] = (v_stop[i] - state->v[i]) / period;
    const double coasting = state->q[i] + state->v[i] * period;
    const double wanted = (2.0 * (1.0 - lambda) * (target_q[i] - coasting) +
                           lambda * period * (target_v[i] - state->v[i])) /
                          (period * period);
    const double reach = 2.0 * model.torque_limit[i] / mass[i][i];
    a_ref[i] = std::clamp(wanted, a_stop[i] - reach, a_stop[i] + reach);
  }
  const auto step_to = [&](const JointVector<double>& weights, JointVector<double>* q1,
                           JointVector<double>* v1) {
    for (int i = 0; i < n; ++i) {
      const double a = a_stop[i] + weights[i] * (a_ref[i] - a_stop[i]);
      (*q1)[i] = state->q[i] + state->v[i] * period + 0.5 * a * period * period;
      (*v1)[i] = state->v[i] + a * period;
    }
  };
  const auto verifies_at = [&](const JointVector<double>& weights) {
    JointVector<double> q1{}, v1{};
    step_to(weights, &q1, &v1);
    if (!search.Verifies(q1, v1)) return false;
    state->verified = true;
    finish(ChainHermiteSegment(n, state->q, state->v, q1, v1, time, period), GuardMode::kLimit,
           search.verified_horizon());
    return true;
  };
  const auto probe_at = [&](const JointVector<double>& weights) {
    JointVector<double> q1{}, v1{};
    step_to(weights, &q1, &v1);
    return search.Probe(q1, v1);
  };
  JointVector<double> weights{};
  // alpha = 1, a_ref itself, first: it minimises the objective over the
  // family and over every joint's own alpha_i (each joint's term falls all
  // the way from a_stop_i to a_ref_i, the clamp of its minimiser), so when
  // it verifies the search is done. Most LIMIT samples are of this kind:
  // the reference beyond a limit, the target held on it within reach.
  weights.fill(1.0);
  statistics->alpha = 1.0;
  if (probe_at(weights) && verifies_at(weights)) return;
  // The search in doubles (docs/method.md section 8): the bisections are
  // judged by Probe(), which leaves search_headroom of every torque limit
  // unused, and only the candidate they pick is checked. The largest alpha
  // of the family that passes,
  double lower = 0.0, upper = 1.0;
  for (int k = 0; k < model.settings.family_bisections; ++k) {
    const double middle = 0.5 * (lower + upper);
    weights.fill(middle);
    if (probe_at(weights)) {
      lower = middle;
    } else {
      upper = middle;
    }
  }
  // then each joint towards its own target while the objective falls, from
  // the family's alpha (or from alpha = 0 when none passed: a joint the
  // reference drives into its limit then stops while the others still move
  // towards their targets): the whole way first (alpha_i = 1, a joint that
  // does not bind), else by halving.
  weights.fill(lower);
  const JointVector<double> family = weights;  // the family's candidate found
  const bool passed = lower > 0.0;             // lower moves up only on a pass
  double best_objective = INFINITY;
  if (passed) {
    JointVector<double> q1{}, v1{};
    step_to(weights, &q1, &v1);
    best_objective = search.Objective(q1, v1);
  }
  for (int i = 0; i < n; ++i) {
    double joint_lower = weights[i], joint_upper = 1.0;
    for (int k = -1; k < model.settings.joint_bisections; ++k) {
      const double middle = k < 0 ? 1.0 : 0.5 * (joint_lower + joint_upper);
      JointVector<double> trial = weights, q1{}, v1{};
      trial[i] = middle;
      step_to(trial, &q1, &v1);
      const double objective = search.Objective(q1, v1);
      if (objective < best_objective && search.Probe(q1, v1)) {
        joint_lower = middle;
        weights[i] = middle;  // the joint's moves so far, all passed
        best_objective = objective;
        if (k < 0) break;  // the whole way
      } else {
        joint_upper = middle;
      }
    }
  }
  // The checks: the candidate picked, else the family's alone (the joints'
  // moves are what the samples of Probe() are likeliest to misjudge),
  // else BRAKE.
  statistics->alpha = lower;
  const bool refined = weights != family;
  if ((passed || refined) && verifies_at(weights)) return;
  if (passed && refined && verifies_at(family)) return;
  // With a controller-brake condition: a candidate the guard's checks
  // verify but the condition does not is too violent for the controller's
  // brake (its torque, held through the controller's delay, speeds the arm
  // up too much: from rest towards a moving reference, tens of rad/s^2).
  // Steps 1/2, 1/4, ... of the way from the stop to the candidate picked
  // are gentler; the first that verifies and keeps the condition is taken.
  // Without them the arm stays at rest while the reference moves on.
  if (search.brake_rejected()) {
    JointVector<double> gentler = weights;
    for (int k = 1; k <= kGentlerSteps; ++k) {
      for (int i = 0; i < n; ++i) gentler[i] *= 0.5;
      if (verifies_at(gentler)) return;
    }
  }
  statistics->alpha = 0.0;
  brake();
}

void FollowVerifiedChainStop(const ChainGuardModel& model, double time, ChainGuardState* state,
                             ChainGuardStatistics* statistics) {
  *statistics = ChainGuardStatistics{};
  if (!Usable(model.joints, state->q, state->v) || !WithinLimits(model, state->q, state->v)) {
    statistics->fault |= kFaultStateOutOfLimits;
  }
  if (!state->verified) statistics->fault |= kFaultUnverifiedStop;
  // Not checked against the controller-brake condition (no time for it):
  // reported as not verified.
  statistics->brake_unverified = model.settings.controller_brake.has_value();
  const StopToFollow stop = StopFrom(model, *state);
  state->segment = ChainStopSegment(stop.plan, stop.elapsed, time, model.settings.period);
  state->q = state->segment.q1;
  state->v = state->segment.v1;
  state->mode = GuardMode::kBrake;
  statistics->mode = GuardMode::kBrake;
}

}  // namespace armguard::safety
