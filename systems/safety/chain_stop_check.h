#pragma once
/// @file
/// The stop check for N joints (docs/method.md sections 3 and 8): can the
/// chain stop from a state along the critically damped deceleration in
/// each joint's direction of motion, towards its margin-limit or, when that
/// is farther than w_i H (H the settings' stop_horizon), to w_i H from
/// where it is, with |tau_j| <= tau_max_j all the way? As for two joints
/// (stop_check.h), joint i moving with d_i = sign(q_i') towards its target
/// qo_i at distance e_i > 0 with speed w_i has the gain kv_i = 2 w_i / e_i
/// (28), and along the stop
///   q_i = qo_i - d_i e_i rho_i,  q_i' = q_i' rho_i,  q_i'' = -d_i (w_i^2 / e_i) rho_i,
/// with rho_i = u^kv_i, u = exp(-s/2): one parameter for every joint, so the
/// check bisects one path whatever N is.

#include "armguard/systems/safety/chain_guard_model.h"
#include "armguard/systems/safety/interval_tools.h"
#include "armguard/systems/safety/verdict.h"

namespace armguard::safety {

/// The stop of a point state in doubles (what a BRAKE segment follows).
struct ChainStopPlan {
  int joints = 0;                ///< N
  JointVector<int> direction{};  ///< +1 towards the upper limit, -1 the lower, 0 at rest
  JointVector<double> target{};  ///< qo: the margin-limit, or w H on (the position itself at rest)
  JointVector<double> position{};  ///< q at the start of the stop
  JointVector<double> distance{};  ///< e = fl(d (qo - q)); 0 on or beyond the limit
  JointVector<double> speed{};     ///< w = |q'|
  JointVector<double> gain{};      ///< kv = fl(2 w / e); +inf when e = 0
};

/// The stop of the point state (q, v) with the stop horizon `horizon` (s,
/// > 0; +inf: every joint to its margin-limit).
ChainStopPlan MakeChainStopPlan(const ChainGuardModel& model, const JointVector<double>& q,
                                const JointVector<double>& v, double horizon);

/// The stop's position, velocity and acceleration at time s >= 0 after its
/// start (rho_i = exp(-kv_i s / 2)); a joint whose position has rounded to
/// its target is at rest there. Never NaN for a plan of finite values.
void EvaluateChainStop(const ChainStopPlan& plan, double s, JointVector<double>* q,
                       JointVector<double>* v, JointVector<double>* a);

/// (35)-(37) for N actuators: valid if every enclosure lies in [-limit,
/// limit], invalid if one lies wholly outside, else undecided.
Verdict ChainTorqueVerdict(int joints, const JointVector<Interval>& tau,
                           const JointVector<double>& limit);

/// The stop check of the point state (q, v) for the stop of
/// MakeChainStopPlan(model, q, v, horizon): positions within the check
/// limits and speeds within their limits at the start (the speed only falls
/// and the positions only approach the margin-limits), then the torque over
/// the whole stop: the path r in [0, 1] at once, then its start (r = 1,
/// where the deceleration peaks), then a depth-first bisection of r with
/// rho_i = r^(kv_i / c), c the smallest gain (crawling joints aside:
/// chain_stop_check.cc), until every piece is decided,
/// one is wholly outside the limits (invalid), or `max_pieces` enclosures
/// are spent (undecided); for the stop to the margin-limits (horizon
/// +inf) a piece the natural enclosure leaves undecided gets the
/// mean-value form too. The enclosures contain the doubles of
/// MakeChainStopPlan(), so a valid answer covers the BRAKE segment built
/// from this state. Every enclosure is counted in `counters` and none is
/// made once it is out of work.
Verdict CheckChainStopPoint(const ChainGuardModel& model, const JointVector<double>& q,
                            const JointVector<double>& v, double horizon, int max_pieces,
                            CheckCounters* counters);

}  // namespace armguard::safety
