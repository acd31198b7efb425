#pragma once
/// @file
/// The search for the next velocity when the reference's next state is not
/// valid (docs/method.md section 4, paper sections 4.1-4.4): minimise
///
///   J(v) = (1 - lambda) (2/T)^2 |q(t+T) - qd(t+T)|^2 + lambda |v - q'|^2
///
/// (38)/(53), position term in velocity units, over the verified-valid next
/// velocities (39)-(41). With q(t+T) = q + (q' + v) T / 2 the objective is
/// J(v) = |v - v*|^2 + const with the unconstrained optimum
/// v* = (1 - lambda) p + lambda q', p = 2 (qd(t+T) - q) / T - q', so the
/// problem is the projection of v* onto the valid set and the lower bound of
/// J over a box is the squared distance from v* to it.
///
/// Strategy (every candidate returned is verified, so the strategy affects
/// only optimality and time, never safety):
///  1. v* itself (clamped to the one-period box), one point check;
///  2. seeds: the previous sample's acceleration carried forward (warm
///     start), the velocity of the BRAKE stop from the committed state one
///     period ahead, that stop's initial deceleration kept for a period
///     (which turns a joint creeping against its margin-limit around), then
///     (only if none is verified) the current velocity, rest, and the points
///     of a 5 x 5 grid over the one-period box in order of objective; the
///     best verified one is the incumbent;
///  3. bisection on the segment from the incumbent to v*, then along each
///     coordinate towards v*, keeping a verified end: its first point is
///     epsilon from that end (where most bisections end; the middle with a
///     controller-brake condition), then halving (about
///     log2(|segment| / epsilon) point checks more);
///  4. a budgeted best-first branch and bound (algorithm F with answers
///     1 / -1 / 0 and the epsilon threshold) over the one-period box, seeded
///     with the incumbent's objective: boxes whose lower bound is not below
///     the incumbent by more than the tolerance are pruned; valid boxes give
///     their clamped optimum, undecided ones are bisected (and their clamped
///     optimum tried as a point, and while nothing is verified yet their
///     centre too) until narrower than epsilon. While nothing is verified
///     the open box nearest the stop's velocity one period ahead is taken
///     first, not the one nearest v*: v* lies far outside the valid set when
///     the reference runs beyond the limits, and the valid steps lie around
///     the stop (the stop is valid); from the first verified candidate on,
///     the box of least lower bound;
///  5. the objective gap between the returned point and the search's global
///     lower bound (the least lower bound of every box left open or
///     neglected) is reported.
/// Without any verified seed the branch and bound gets the whole box cap.
/// Anytime: every step keeps the best verified candidate so far, so when a
/// hard bound (max_boxes evaluations, or the counters' enclosure_limit)
/// stops the search, that candidate is returned (SearchResult::cut). The
/// search keeps 1 + max_stop_pieces + max_step_pieces enclosures of the
/// bound back for the final point check of a box-verified optimum, and
/// until its first verified candidate it spends at most
/// first_candidate_enclosures (a search that has verified nothing by then
/// rarely verifies anything: the guard BRAKEs, docs/safety.md "Work
/// bound").
/// The workspace is sized once at construction; Run() does not allocate.

#include <vector>

#include "armguard/systems/safety/guard_model.h"
#include "armguard/systems/safety/interval_tools.h"
#include "armguard/systems/safety/transition_check.h"

namespace armguard::safety {

/// One sample's problem.
struct SearchProblem {
  /// The committed state and its enclosed dynamics.
  const TransitionStart* start = nullptr;
  /// qd(t + T): the reference's next position (finite).
  Vec2<double> target_position{};
  /// Whether previous_acceleration holds (the warm start is optional).
  bool has_previous_acceleration = false;
  /// The previous sample's acceleration, rad/s^2: v + a T (clamped to the
  /// one-period box) is tried as a seed.
  Vec2<double> previous_acceleration{};
};

/// The answer.
struct SearchResult {
  bool found = false;        ///< a verified next velocity exists
  Vec2<double> velocity{};   ///< v = q'(t + T)
  Vec2<double> position{};   ///< q(t + T) = EndPosition(v)
  double objective = 0.0;    ///< J(v), (rad/s)^2
  double lower_bound = 0.0;  ///< the search's global lower bound of J
  double gap = 0.0;          ///< objective - lower_bound >= 0
  int boxes_evaluated = 0;   ///< F evaluations, boxes and points
  int undecided_boxes = 0;   ///< F answers 0
  bool optimal = false;      ///< stopped by the rule, not by a budget
  /// A hard bound (max_boxes evaluations, or the sample's enclosure bound)
  /// stopped the search while it still had work to do; the refinement
  /// budget (refinement_boxes) is part of the design and does not count.
  bool cut = false;
};

/// Objective (53) of a candidate end state (q1, v1) of a period from the
/// committed velocity v0, for the reference's next position target:
/// (1 - lambda) (2/T)^2 |q1 - target|^2 + lambda |v1 - v0|^2, in (rad/s)^2.
/// For any end state (the guard's stop steps too); on a constant-acceleration
/// step, q1 = q0 + (v0 + v1) T / 2, it equals the search's
/// |v1 - v*|^2 + constant (VelocitySearch::Optimum).
double Objective53(const GuardModel& model, const Vec2<double>& q1, const Vec2<double>& v1,
                   const Vec2<double>& v0, const Vec2<double>& target);

/// The branch-and-bound search of the next velocity (steps above): a
/// workspace reused every sample (IntervalGuard keeps one per Context).
class VelocitySearch {
 public:
  /// Sizes the workspace for model.settings.max_boxes.
  explicit VelocitySearch(const GuardModel& model);

  /// Solves one sample's problem; counts torque enclosures in `counters`.
  SearchResult Run(const SearchProblem& problem, CheckCounters* counters);

  /// The unconstrained optimum v* and the objective's constant for a
  /// problem: J(v) = |v - v*|^2 + constant, Objective53 of the
  /// constant-acceleration step ending at v with the square completed (so
  /// that a box's lower bound is its distance from v*).
  static void Optimum(const GuardModel& model, const TransitionStart& start,
                      const Vec2<double>& target_position, Vec2<double>* optimum, double* constant);

 private:
  struct Node {
    VelocityBox box;
    double lower_bound;
    double priority;  // the heap's key (Priority())
  };

  double LowerBound(const VelocityBox& box) const;
  double Priority(const VelocityBox& box, double lower_bound) const;
  void KeyByLowerBound();
  double Objective(const Vec2<double>& v) const;
  bool TryPoint(const Vec2<double>& v, int stop_pieces);
  void SetIncumbent(const Vec2<double>& v, double objective, bool point_verified);
  void Bisect(const Vec2<double>& from, const Vec2<double>& to);
  void GridSeeds();
  void BranchAndBound(int budget);
  void Push(const VelocityBox& box, double lower_bound);
  Node Pop();

  const GuardModel& model_;
  std::vector<Node> heap_;  // capacity fixed at construction
  int heap_size_ = 0;

  // Per-run state.
  const TransitionStart* start_ = nullptr;
  CheckCounters* counters_ = nullptr;
  long search_enclosure_limit_ = 0;  // the counters' limit once a candidate is verified
  VelocityBox domain_{};
  // The velocity one period along the verified stop from the committed
  // state, clamped to the domain: where the branch and bound looks first
  // while nothing is verified.
  Vec2<double> stop_velocity_{};
  Vec2<double> optimum_{};
  double constant_ = 0.0;
  int evaluations_ = 0;
  int undecided_ = 0;
  bool cut_ = false;
  bool has_incumbent_ = false;
  bool incumbent_point_verified_ = false;
  Vec2<double> incumbent_{};
  double incumbent_objective_ = 0.0;
  bool has_point_verified_ = false;
  Vec2<double> point_verified_{};
  double point_verified_objective_ = 0.0;
  double neglected_lower_bound_ = 0.0;
};

}  // namespace armguard::safety
