#include "armguard/systems/safety/guard_step.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "armguard/systems/safety/controller_brake_condition.h"
#include "armguard/systems/safety/segment_enclosure.h"
#include "armguard/systems/safety/stop_check.h"
#include "armguard/systems/safety/transition_check.h"

namespace armguard::safety {
namespace {

// LIMIT steps tried at 1/2, 1/4, ... of the search's velocity change when
// the controller-brake condition rejects the search's own (GuardStep()).
constexpr int kGentlerSteps = 4;

int CheckReference(const ReferenceSample& sample) {
  int fault = kFaultNone;
  for (const Vec2<double>* x : {&sample.q, &sample.v, &sample.a}) {
    for (int i = 0; i < 2; ++i) {
      if (!std::isfinite((*x)[i])) {
        fault |= kFaultNonFiniteReference;
      } else if (std::fabs((*x)[i]) > kMaxReferenceMagnitude) {
        fault |= kFaultReferenceOutOfRange;
      }
    }
  }
  return fault;
}

void CommitHermite(const GuardModel& model, double time, const Vec2<double>& q1,
                   const Vec2<double>& v1, GuardMode mode, GuardState* state) {
  state->segment = HermiteSegment(state->q, state->v, q1, v1, time, model.settings.period);
  state->has_previous_acceleration = true;
  for (int i = 0; i < 2; ++i) {
    state->previous_acceleration[i] = (v1[i] - state->v[i]) / model.settings.period;
  }
  state->q = q1;
  state->v = v1;
  state->mode = mode;
  state->verified = true;  // the end of a verified segment
}

// The stop a BRAKE (or a LIMIT that prefers it) follows this period: the
// continuation of the stop under way (the same verified curve, further
// along), else the stop from the committed state. Fills the segment's stop
// fields and its end (q1, v1) without committing anything.
// `fresh` forces a new stop from the committed state (used when that state
// has just been verified itself while the stop under way was not).
void PlanStopStep(const GuardModel& model, const GuardState& state, bool fresh, StopPlan* plan,
                  double* elapsed, Vec2<double>* q1, Vec2<double>* v1) {
  const CommittedSegment& segment = state.segment;
  // A stop segment always ends in the committed state (CommitStop), so a
  // committed stop is continued whatever mode chose it.
  if (segment.kind == SegmentKind::kStop && !fresh) {
    *plan = segment.stop;
    *elapsed = segment.stop_elapsed + model.settings.period;
  } else {
    *plan = MakeStopPlan(model, state.q, state.v);
    *elapsed = 0.0;
  }
  Vec2<double> a1;
  EvaluateStop(*plan, *elapsed + model.settings.period, q1, v1, &a1);
  for (int i = 0; i < 2; ++i) {
    const int d = plan->direction[i];
    if (d == 0) continue;
    // A fast stop whose end has rounded onto the margin-limit is committed
    // at rest there (docs/method.md section 3).
    const double distance = d > 0 ? plan->target[i] - (*q1)[i] : (*q1)[i] - plan->target[i];
    if (!(distance > 0.0)) {
      (*q1)[i] = plan->target[i];
      (*v1)[i] = 0.0;
    }
  }
}

// Commits the stop step PlanStopStep() returned, in `mode`: BRAKE, or LIMIT
// when the stop's end beats the search's constant-acceleration step on the
// objective (see GuardStep()).
void CommitStop(const GuardModel& model, double time, const StopPlan& plan, double elapsed,
                const Vec2<double>& q1, const Vec2<double>& v1, GuardMode mode, GuardState* state) {
  CommittedSegment& segment = state->segment;
  segment.kind = SegmentKind::kStop;
  segment.stop = plan;
  segment.stop_elapsed = elapsed;
  segment.start_time = time;
  segment.period = model.settings.period;
  segment.q0 = state->q;
  segment.v0 = state->v;
  segment.q1 = q1;
  segment.v1 = v1;
  state->q = q1;
  state->v = v1;
  state->mode = mode;
  state->join_periods = 0;
  state->has_previous_acceleration = false;
}

// BRAKE: the stop from the committed state, or the continuation of the
// stop under way.
void CommitBrake(const GuardModel& model, double time, bool fresh, GuardState* state) {
  StopPlan plan;
  double elapsed;
  Vec2<double> q1, v1;
  PlanStopStep(model, *state, fresh, &plan, &elapsed, &q1, &v1);
  CommitStop(model, time, plan, elapsed, q1, v1, GuardMode::kBrake, state);
}

// The committed state itself is unusable (not finite, or outside the
// limits): nothing can be verified from it. Come to rest at the nearest
// position inside the margin-limits; finite whatever the input.
void CommitRecovery(const GuardModel& model, double time, GuardState* state) {
  Vec2<double> rest{};
  for (int i = 0; i < 2; ++i) {
    const double middle = 0.5 * (model.stop_lower[i] + model.stop_upper[i]);
    if (!std::isfinite(state->q[i])) state->q[i] = middle;
    // A finite but huge position (1e306 rad) would overflow the segment's
    // acceleration 6 (q1 - q0) / T^2: start from within a range's length of
    // the limits (the state is garbage anyway; the segment must be finite).
    const double range = model.stop_upper[i] - model.stop_lower[i];
    state->q[i] = std::clamp(state->q[i], model.stop_lower[i] - range, model.stop_upper[i] + range);
    if (!std::isfinite(state->v[i])) state->v[i] = 0.0;
    state->v[i] = std::clamp(state->v[i], -model.velocity_limit[i], model.velocity_limit[i]);
    rest[i] = std::clamp(state->q[i], model.stop_lower[i], model.stop_upper[i]);
  }
  CommitHermite(model, time, rest, Vec2<double>{0.0, 0.0}, GuardMode::kBrake, state);
  state->has_previous_acceleration = false;
  state->join_periods = 0;
  state->verified = false;  // nothing about this segment is verified
}

// The error cubic of a join over n periods, evaluated one period ahead.
void ErrorOnePeriodAhead(double error_q, double error_v, int n, double period, double* e,
                         double* e_dot) {
  const double span = n * period;
  const double s = 1.0 / n;
  const double s2 = s * s, s3 = s2 * s;
  *e = (2.0 * s3 - 3.0 * s2 + 1.0) * error_q + (s3 - 2.0 * s2 + s) * span * error_v;
  *e_dot = ((6.0 * s2 - 6.0 * s) * error_q + (3.0 * s2 - 4.0 * s + 1.0) * span * error_v) / span;
}

// TRACK's stop check of a state: on the folded model first with its whole
// path only (one enclosure of one set of constants), and only when that
// does not verify, the full check on the model itself (GuardModel::folded).
// Each encloses the torque for every payload of the interval, so either one
// verifying is enough; the TRACK samples far from every limit then cost
// half as much.
Verdict CheckTrackStop(const GuardModel& model, const Vec2<double>& q, const Vec2<double>& v,
                       CheckCounters* counters) {
  const GuardSettings& settings = model.settings;
  if (model.folded &&
      CheckStopPoint(*model.folded, q, v, settings.check_method, 1, counters) == Verdict::kValid) {
    return Verdict::kValid;
  }
  return CheckStopPoint(model, q, v, settings.check_method, settings.max_stop_pieces, counters);
}

// TRACK's check of the Hermite join from (q0, v0) to (q1, v1) over the
// period, in the same two stages: the whole segment on the folded model in
// one enclosure, then the full check with its screen.
Verdict CheckTrackStep(const GuardModel& model, const Vec2<double>& q0, const Vec2<double>& v0,
                       const Vec2<double>& q1, const Vec2<double>& v1, CheckCounters* counters) {
  const GuardSettings& settings = model.settings;
  const SegmentEnclosure join = EncloseHermite(q0, v0, q1, v1, settings.period);
  if (model.folded && !counters->OutOfWork() &&
      CheckSegmentPiece(*model.folded, join, counters) == Verdict::kValid) {
    return Verdict::kValid;
  }
  const CommittedSegment screen = HermiteSegment(q0, v0, q1, v1, 0.0, settings.period);
  return CheckSegment(model, join, settings.max_step_pieces, counters, &screen);
}

bool TryTrack(const GuardModel& model, double time, const ReferenceSample& now,
              const ReferenceSample& next, GuardState* state, CheckCounters* counters) {
  const GuardSettings& settings = model.settings;
  if (CheckTrackStop(model, next.q, next.v, counters) != Verdict::kValid) return false;
  const Vec2<double> error_q{state->q[0] - now.q[0], state->q[1] - now.q[1]};
  const Vec2<double> error_v{state->v[0] - now.v[0], state->v[1] - now.v[1]};
  const bool on_reference =
      error_q[0] == 0.0 && error_q[1] == 0.0 && error_v[0] == 0.0 && error_v[1] == 0.0;
  // Candidates: the countdown continued, then 1, 2, 4, ..., max_join_periods.
  std::array<int, 16> candidates{};
  int count = 0;
  const int continued = state->mode == GuardMode::kTrack ? state->join_periods - 1 : 0;
  if (on_reference) {
    candidates[count++] = 1;  // every join would be the same segment
  } else {
    if (continued >= 1) candidates[count++] = continued;
    for (int n = 1; count < 15; n *= 2) {
      const int periods = std::min(n, settings.max_join_periods);
      if (periods != continued) candidates[count++] = periods;
      if (periods == settings.max_join_periods) break;
    }
  }
  for (int k = 0; k < count; ++k) {
    const int n = candidates[k];
    Vec2<double> q1 = next.q, v1 = next.v;
    Verdict verdict;
    if (n == 1) {
      // The end is the reference's next state, already checked.
      verdict = CheckTrackStep(model, state->q, state->v, q1, v1, counters);
    } else {
      for (int i = 0; i < 2; ++i) {
        double e, e_dot;
        ErrorOnePeriodAhead(error_q[i], error_v[i], n, settings.period, &e, &e_dot);
        q1[i] += e;
        v1[i] += e_dot;
      }
      // CheckJoin(), with TRACK's two checks.
      verdict = CheckTrackStop(model, q1, v1, counters);
      if (verdict == Verdict::kValid) {
        verdict = CheckTrackStep(model, state->q, state->v, q1, v1, counters);
      }
    }
    if (verdict == Verdict::kValid) {
      // The joins differ only by the catch-up error: one that the
      // controller's brake does not cover sends the sample to LIMIT instead
      // of paying a brake check for every join.
      if (model.controller_brake &&
          !KeepsControllerBrake(
              model, StatesOf(EncloseHermite(state->q, state->v, q1, v1, settings.period)),
              counters)) {
        return false;
      }
      CommitHermite(model, time, q1, v1, GuardMode::kTrack, state);
      state->join_periods = n;
      return true;
    }
  }
  return false;
}

}  // namespace

GuardState MakeInitialGuardState(const GuardModel& model, const Vec2<double>& q,
                                 const Vec2<double>& v, double time) {
  GuardState state;
  state.q = q;
  state.v = v;
  state.segment = HoldingSegment(q, v, time, model.settings.period);
  state.mode = GuardMode::kTrack;
  state.join_periods = 1;
  return state;
}

void RequestControlledStop(const GuardModel& model, double time_constant, GuardState* state) {
  StartControlledStop(time_constant, 2, model.stop_lower.data(), model.stop_upper.data(), state);
}

void GuardStep(const GuardModel& model, VelocitySearch* search, double time,
               const ReferenceSample& reference_now, const ReferenceSample& reference_next,
               GuardState* state, GuardStatistics* statistics) {
  const auto clock_start = std::chrono::steady_clock::now();
  *statistics = GuardStatistics{};
  CheckCounters counters;
  counters.enclosure_limit = model.settings.max_enclosures;
  const ReferenceSample now =
      state->stopping ? EvaluateControlledStop(state->controlled_stop, time) : reference_now;
  const ReferenceSample next =
      state->stopping ? EvaluateControlledStop(state->controlled_stop, time + model.settings.period)
                      : reference_next;
  int fault = CheckReference(now) | CheckReference(next);
  const bool usable = WithinCheckLimits(model, state->q, state->v);
  // A committed state verified only now (an initial state, or a point of a
  // stop that was not verified): a stop from it must start afresh, the
  // verified one.
  bool fresh_stop = false;
  if (usable && !state->verified) {
    fresh_stop = state->verified =
        CheckStopPoint(model, state->q, state->v, model.settings.check_method,
                       model.settings.max_stop_pieces, &counters) == Verdict::kValid;
  }
  // A BRAKE from here follows a verified stop only if the state is valid.
  const int brake_fault = state->verified ? kFaultNone : kFaultUnverifiedStop;
  if (!usable) {
    statistics->fault = fault | kFaultStateOutOfLimits;
    CommitRecovery(model, time, state);
  } else if (fault != kFaultNone) {
    statistics->fault = fault | brake_fault;
    CommitBrake(model, time, fresh_stop, state);
  } else if (!TryTrack(model, time, now, next, state, &counters)) {
    SearchResult result;  // not found unless the search runs
    TransitionStart start;
    if (!counters.OutOfWork()) {
      start = MakeTransitionStart(model, state->q, state->v, &counters);
      SearchProblem problem;
      problem.start = &start;
      problem.target_position = next.q;
      problem.has_previous_acceleration = state->has_previous_acceleration;
      problem.previous_acceleration = state->previous_acceleration;
      result = search->Run(problem, &counters);
    }
    statistics->boxes_evaluated = result.boxes_evaluated;
    statistics->undecided_boxes = result.undecided_boxes;
    statistics->budget_cut = result.cut;
    // The verified stop is a candidate too. A constant-acceleration step
    // over a long period cannot shed speed near a limit without reversing
    // (its positions must stay inside the limits over the whole step, so
    // from 1.1 rad/s with 4 cm to go at T = 0.2 s it must end at -2.2 rad/s),
    // and the next step reverses again: the +-2 rad/s chatter and the
    // 0.2 rad swings below the limit. The stop decelerates exponentially and
    // settles on the margin-limit within the period. It needs no check: a
    // point on a verified stop is valid and the stop is torque-feasible
    // inside the limits (docs/method.md section 5), so it competes on the
    // objective (53) at its end state alone.
    bool stop_wins = false;
    StopPlan plan;
    double elapsed = 0.0;
    Vec2<double> q_stop{}, v_stop{};
    double stop_objective = 0.0;
    if (result.found && state->verified) {
      PlanStopStep(model, *state, fresh_stop, &plan, &elapsed, &q_stop, &v_stop);
      stop_objective = Objective53(model, q_stop, v_stop, state->v, next.q);
      stop_wins = stop_objective < result.objective;
    }
    // With a controller-brake condition (controller_brake_condition.h) the
    // segment committed must keep it too: the better candidate if it does,
    // else the other, else BRAKE. Checked only here, on at most the two
    // candidates, so that its cost (tens of dynamics evaluations) is paid
    // once or twice per LIMIT sample and not at every point of the search;
    // the search's lower bound ignores the condition, so it stays a lower
    // bound and the reported gap stays honest.
    bool search_kept = result.found;
    if (model.controller_brake && result.found) {
      const double period = model.settings.period;
      auto search_keeps = [&] {
        return KeepsControllerBrake(
            model,
            StatesOf(EncloseHermite(state->q, state->v, result.position, result.velocity, period)),
            &counters);
      };
      auto stop_keeps = [&] {
        return KeepsControllerBrake(model, StatesOfStop(plan, elapsed, period, q_stop, v_stop),
                                    &counters);
      };
      const bool stop_checked = stop_wins;  // the stop's answer is then known
      if (stop_wins) {
        stop_wins = stop_keeps();
        search_kept = !stop_wins && search_keeps();
      } else {
        search_kept = search_keeps();
      }
      // Not the search's step: it is too violent for the brake (its
      // torque, held through the controller's delay, would carry a coupled
      // joint into its limit). Steps towards the search's velocity by 1/2,
      // 1/4, ... of its change are gentler; the first one verified valid
      // that keeps the condition is taken, else the stop if it keeps it.
      // Without these steps the arm stayed at rest on the margin-limits
      // while the reference passed by (tests/safety/controller_brake_condition_test.cc).
      for (int k = 1; k <= kGentlerSteps && !stop_wins && !search_kept; ++k) {
        const double fraction = std::ldexp(1.0, -k);
        const Vec2<double> v{state->v[0] + fraction * (result.velocity[0] - state->v[0]),
                             state->v[1] + fraction * (result.velocity[1] - state->v[1])};
        if (CheckVelocityPoint(model, start, v, model.settings.max_stop_pieces, &counters) !=
            Verdict::kValid) {
          continue;
        }
        const Vec2<double> q = EndPosition(start, v);
        if (!KeepsControllerBrake(model, StatesOf(EncloseHermite(state->q, state->v, q, v, period)),
                                  &counters)) {
          continue;
        }
        result.velocity = v;
        result.position = q;
        search_kept = true;
        // The gap is the objective's distance from the search's bound.
        result.gap = std::max(0.0, Objective53(model, q, v, state->v, next.q) - result.lower_bound);
      }
      if (!stop_wins && !search_kept && !stop_checked && state->verified) {
        stop_wins = stop_keeps();
      }
    }
    if (stop_wins) {
      CommitStop(model, time, plan, elapsed, q_stop, v_stop, GuardMode::kLimit, state);
      // The stop is one more member of the candidate set: the lower bound
      // over the union is min(search bound, its exact objective).
      statistics->objective_gap =
          std::max(0.0, stop_objective - std::min(result.lower_bound, stop_objective));
    } else if (search_kept) {
      CommitHermite(model, time, result.position, result.velocity, GuardMode::kLimit, state);
      state->join_periods = 0;
      statistics->objective_gap = result.gap;
    } else {
      statistics->fault |= brake_fault;
      CommitBrake(model, time, fresh_stop, state);
    }
  }
  statistics->mode = state->mode;
  if (model.controller_brake && state->mode == GuardMode::kBrake) {
    // BRAKE follows the verified stop whatever the condition says; whether
    // this period of it keeps the condition is reported.
    const CommittedSegment& segment = state->segment;
    const SegmentStates states = segment.kind == SegmentKind::kStop
                                     ? StatesOfStop(segment.stop, segment.stop_elapsed,
                                                    segment.period, segment.q1, segment.v1)
                                     : StatesOf(EncloseHermite(segment.q0, segment.v0, segment.q1,
                                                               segment.v1, segment.period));
    CheckCounters report_counters;  // outside the work bound: a report, not a plan
    statistics->brake_unverified = !KeepsControllerBrake(model, states, &report_counters);
    counters.torque_enclosures += report_counters.torque_enclosures;
  }
  statistics->join_periods = state->mode == GuardMode::kTrack ? state->join_periods : 0;
  statistics->torque_enclosures = counters.torque_enclosures;
  statistics->budget_cut = statistics->budget_cut || counters.cut;
  statistics->microseconds =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - clock_start)
          .count();
}

}  // namespace armguard::safety

namespace armguard::safety {

void FollowVerifiedStop(const GuardModel& model, double time, GuardState* state,
                        GuardStatistics* statistics) {
  const auto clock_start = std::chrono::steady_clock::now();
  *statistics = GuardStatistics{};
  if (!WithinCheckLimits(model, state->q, state->v)) {
    statistics->fault = kFaultStateOutOfLimits;
    CommitRecovery(model, time, state);
  } else {
    if (!state->verified) statistics->fault = kFaultUnverifiedStop;
    CommitBrake(model, time, /*fresh=*/false, state);
  }
  statistics->mode = state->mode;
  // No time for the condition's check here: not verified.
  statistics->brake_unverified = model.controller_brake.has_value();
  statistics->microseconds =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - clock_start)
          .count();
}

}  // namespace armguard::safety
