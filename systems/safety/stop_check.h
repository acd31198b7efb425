#pragma once
/// @file
/// The stop check of docs/method.md section 3 (paper sections 3.1-3.2): is a
/// state (or every state of a box) "valid", i.e. can the arm stop from it
/// along the critically damped deceleration towards the margin-limit in its
/// direction of motion with |tau_j| <= tau_max_j all the way?
///
/// For joint i moving (q_i' != 0): d_i = sign(q_i'), qo_i the margin-limit in
/// that direction, e_i = d_i (qo_i - q_i) > 0, w_i = |q_i'|, kv_i = 2 w_i / e_i
/// (28). Along the stop, with rho_i falling from 1 to 0,
///   q_i = qo_i - d_i e_i rho_i,  q_i' = q_i' rho_i,  q_i'' = -d_i (w_i^2/e_i) rho_i,
/// and the torque (31) is tau = M(q) q'' + C(q, q') q' + G(q). The two
/// joints decay together: rho_i = u^kv_i with u = exp(-s/2) in (0, 1].
///
/// The answer is valid only if, in addition, every position lies within the
/// margin-limits widened by the position slack and every |q_i'| <= v_max_i
/// (the speed only falls along the stop).

#include "armguard/systems/safety/guard_model.h"
#include "armguard/systems/safety/guard_settings.h"
#include "armguard/systems/safety/interval_tools.h"
#include "armguard/systems/safety/verdict.h"

namespace armguard::safety {

/// A box of states (q, q'); a point state has degenerate intervals.
struct StateBox {
  Vec2<Interval> q;  ///< joint positions, rad
  Vec2<Interval> v;  ///< joint velocities, rad/s
};

/// The stop of one joint, enclosed: what (28) and the stop's formulas need.
struct JointStopEnclosure {
  int direction = 0;      ///< +1 towards the upper limit, -1 the lower, 0 at rest
  double target = 0.0;    ///< qo: the margin-limit in that direction
  Interval position;      ///< q (the joint's position when at rest)
  Interval distance;      ///< e = d (qo - q) > 0
  Interval speed;         ///< w = |q'| >= 0
  Interval gain;          ///< kv = 2 w / e  (28)
  Interval deceleration;  ///< w^2 / e, the stop's initial deceleration
};

/// The stop of a point state in doubles: what a BRAKE segment follows. The
/// point check encloses exactly these values (see CheckStopPoint()).
struct StopPlan {
  Vec2<int> direction{};    ///< as in JointStopEnclosure
  Vec2<double> target{};    ///< qo
  Vec2<double> position{};  ///< q at the start of the stop
  Vec2<double> distance{};  ///< e = fl(d (qo - q))
  Vec2<double> speed{};     ///< w = |q'|
  Vec2<double> gain{};      ///< kv = fl(2 w / e)
};

/// Builds the stop of the point state (q, v). A moving joint whose distance
/// to its limit is not positive gets distance 0 and gain +inf; such a state
/// is never valid (CheckStopPoint() says invalid).
StopPlan MakeStopPlan(const GuardModel& model, const Vec2<double>& q, const Vec2<double>& v);

/// The stop's desired position, velocity and acceleration at time s >= 0
/// after its start: q_i = qo_i - d_i e_i rho_i, q_i' = d_i w_i rho_i,
/// q_i'' = -d_i (w_i^2 / e_i) rho_i with rho_i = exp(-kv_i s / 2). A joint at
/// rest stays at rest. Never NaN for a plan made from finite values.
void EvaluateStop(const StopPlan& plan, double s, Vec2<double>* q, Vec2<double>* v,
                  Vec2<double>* a);

/// The stop check of a point state (q, v) with the given method and piece
/// budget (path method; the paper's uses one evaluation). The enclosures
/// contain the doubles of MakeStopPlan(), so a valid answer covers the
/// BRAKE segment the guard would build from this state.
Verdict CheckStopPoint(const GuardModel& model, const Vec2<double>& q, const Vec2<double>& v,
                       CheckMethod method, int max_pieces, CheckCounters* counters);

/// The stop check of every state of a box: valid when every state in it is
/// valid, invalid when none is. A velocity interval that straddles 0 is
/// split at 0 and each side checked with its own direction. A box whose
/// positions reach the margin-limit in its direction of motion (kv
/// undefined) is pruned with the necessary condition that the stop's
/// initial deceleration w^2/e be reachable with the available torque.
Verdict CheckStopBox(const GuardModel& model, const StateBox& box, CheckMethod method,
                     int max_pieces, CheckCounters* counters);

/// The core: the torque along the stops of the two enclosed joints. The
/// paper's method evaluates rho in [0, 1]^2 once (32). The path method
/// evaluates that same box first (so it accepts whatever the paper's
/// accepts), then the start of the stop as a point (rho = 1, where the
/// deceleration peaks: most invalid states are proven invalid there), then
/// bisects the path depth first, start of the stop first, until every piece
/// is decided, one piece is wholly outside the limits (invalid), or
/// max_pieces enclosures are spent (undecided). The path is parametrised by
/// r = u^c, c the largest gain, so that rho_i = r^(kv_i / c) and the fastest
/// joint's rho is r itself (with u, a joint with kv = 100 would do most of
/// its stop within u in [0.98, 1]). Positions and speeds are not checked
/// here. For a point state a piece the natural enclosure leaves undecided
/// gets the centred forms of docs/method.md section 3 (monotone on the
/// piece: between its ends' values; else the mean-value form), which cost
/// three or four more enclosures; max_pieces counts enclosures. For a point state, `screen` is its
/// stop in doubles: when the box and the start leave it open, the candidate screen
/// (candidate_screen.h) runs before the bisection, and a stop it rules out is undecided at once.
Verdict CheckStopTorque(const GuardModel& model, const Vec2<JointStopEnclosure>& joints,
                        CheckMethod method, int max_pieces, CheckCounters* counters,
                        const StopPlan* screen = nullptr);

}  // namespace armguard::safety
