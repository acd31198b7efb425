#pragma once
/// @file
/// Settings of the interval guard (docs/method.md sections 3-5) and their
/// validation. Plain data; Validate() throws std::invalid_argument with a
/// message naming the field, its value and what is accepted.

#include <array>
#include <optional>

#include "armguard/multibody/arm_parameters.h"
#include "armguard/systems/safety/controller_brake.h"

namespace armguard::safety {

/// Which enclosure of the critically damped stop the stop check uses.
enum class CheckMethod {
  /// One-parameter path rho_i = u^kv_i, u in (0, 1], bisected in u until the
  /// answer is decided or the piece budget is spent (docs/method.md section 3).
  kPath,
  /// The paper's box rho in [0, 1]^2 (32) and one natural interval
  /// evaluation of (31); undecided counts as invalid (35)-(37).
  kPaperBox,
};

/// Default of GuardSettings::feedback_reserve (docs/method.md).
inline constexpr double kDefaultFeedbackReserve = 1e-4;

/// Default of GuardSettings::max_enclosures (docs/safety.md, "Work bound").
inline constexpr int kDefaultMaxEnclosures = 800;

/// Default of GuardSettings::first_candidate_enclosures (docs/safety.md,
/// "Work bound").
inline constexpr int kDefaultFirstCandidateEnclosures = 150;

/// The controller's own brake for a lost link (drivers/galil/watchdog.dmc),
/// which the guard keeps able to stop the arm: docs/method.md section 7,
/// "The condition the guard keeps".
struct ControllerBrakeCondition {
  /// The brake as the controller runs it, in joint units, reaction_delay
  /// the controller's (WDT + 2 program loops). held_torque is not read: the
  /// guard takes each segment's own torque (controller_brake_condition.h).
  ControllerBrakeParameters brake;
  /// How far the arm may be from the committed state, rad: the check covers
  /// the box of states this far from it (the tracking error the plant and
  /// the servo loop leave).
  double position_allowance = 0.0;
  /// The same for the velocities, rad/s.
  double velocity_allowance = 0.0;
  /// The most the controller's feedback adds to a segment's torque, Nm per
  /// joint (for computed torque, |M| (Kp e + Kv e') at the allowances): the
  /// command the controller may be holding when the link is lost is the
  /// segment's torque widened by this, or by feedback_reserve x tau_max if
  /// that is more.
  std::array<double, 2> feedback_torque{0.0, 0.0};
  /// The payload (kg) of the model the controller computes its torque
  /// with (the computed-torque controller's): the command held is the
  /// segment's torque on that model. Unset: any payload of the guard's
  /// interval (wider).
  std::optional<double> command_payload;
};

/// Everything the guard needs besides the arm's physical parameters.
struct GuardSettings {
  /// Sample period T, s. The guard commits one segment of this length per
  /// sample.
  double period = 0.01;
  /// Distance by which every stop ends short of the joint limits, rad.
  double margin = 1e-3;
  /// Positions are checked against the margin-limits widened by this slack,
  /// rad (docs/method.md section 3: a state resting on the margin-limit must stay
  /// verifiable despite outward rounding). Must be much smaller than margin.
  double position_slack = 1e-9;
  /// Weight of the velocity-change penalty of (53), in [0, 1]; 0 is (38).
  double lambda = 0.0;
  /// Boxes of candidate velocities narrower than this (rad/s) are not
  /// bisected further (the paper's epsilon, section 4.3).
  double epsilon = 1e-3;
  /// Cap on candidate evaluations F(Q) (boxes and points) per sample: the
  /// bounded worst case. At the cap the best verified candidate is taken,
  /// else BRAKE.
  int max_boxes = 400;
  /// Budget of box evaluations for the branch-and-bound refinement that
  /// follows the fast path, per sample (part of max_boxes). 0 by default:
  /// on the paper's runs, the campaign sample and the hard scenario of
  /// benchmarks/guard_sets_benchmark.cc, 4 refinement boxes per sample
  /// verified no box valid (0 of about 30000) and left every plan and the
  /// RMS tracking unchanged, at half of a LIMIT sample's median work. A
  /// box of next velocities a few epsilon wide is too wide for its end
  /// states' stop to be verified at once; the search's point checks decide.
  int refinement_boxes = 0;
  /// Hard bound on the work of one sample, in torque enclosures (interval
  /// evaluations of the dynamics, the unit of nearly all of a sample's
  /// time): TRACK's checks, the search and its final check together never
  /// evaluate more. A check the bound stops answers undecided (not
  /// verified); the search then returns the best verified candidate it has
  /// (anytime), else the guard BRAKEs. Counted, not timed, so the plans do
  /// not depend on the machine. The default and the time it stands for are
  /// in docs/safety.md (measured by benchmarks/guard_sets_benchmark.cc).
  int max_enclosures = kDefaultMaxEnclosures;
  /// Bound on the search's work before its first verified candidate, in
  /// torque enclosures (part of max_enclosures). A search that has verified
  /// nothing by then stops and the guard BRAKEs, as it would at the end of
  /// max_enclosures: a BRAKE sample then costs this much, not the whole
  /// bound. Searches that verify their first candidate later than this are
  /// rare (docs/safety.md, "Work bound": the trade measured).
  int first_candidate_enclosures = kDefaultFirstCandidateEnclosures;
  /// Stop check used everywhere (TRACK targets and search candidates).
  CheckMethod check_method = CheckMethod::kPath;
  /// Budget of torque enclosures of one stop check of a point state (path
  /// method; the paper method always uses exactly one). At 32 a fast stop
  /// that the centred forms verify with 36 ended undecided, and the search
  /// spent its points on such stops.
  int max_stop_pieces = 64;
  /// Budget of torque enclosures of each of the two checks (the end
  /// states' stop, the step) of a box of candidate velocities in the search:
  /// smaller, because an undecided box is bisected instead.
  int max_pieces_box = 6;
  /// Budget of torque enclosures of one transition (segment) check.
  int max_step_pieces = 16;
  /// Stop-check budget of the search's bisection points (velocity_search.h,
  /// step 3): a point near the boundary of the valid set that needs more is
  /// read as not valid and the bisection moves on, epsilon further from the
  /// boundary at most. Smaller than max_stop_pieces because a bisection
  /// point that needs that much lies within a few epsilon of the boundary,
  /// and the search then keeps its work for the rest of the sample
  /// (docs/safety.md, "Work bound").
  int bisection_stop_pieces = 24;
  /// The payload interval [payload_lower, payload_upper] (kg) the guard is
  /// safe for: every check holds for every payload in it. Lower end, kg.
  double payload_lower = 0.0;
  /// Upper end of the payload interval, kg (>= payload_lower).
  double payload_upper = 0.0;
  /// Enclose the torque with the payload split, tau = tau_base + P
  /// tau_per_kg, when the payload interval has a nonzero width (far tighter
  /// than the payload folded into every constant, interval_tools.h). Off,
  /// the folded form alone: as the guard does with a controller-brake
  /// condition whatever this says (guard_model.h), and what a comparison of
  /// runs with and without the condition needs on both sides.
  bool split_payload = true;
  /// The search's bisections try a point epsilon from their verified end
  /// first (velocity_search.h, step 3; docs/method.md section 4,
  /// "Bisection"). Off, they start at the middle: as the guard does with a
  /// controller-brake condition whatever this says, and what a comparison
  /// of runs with and without the condition needs on both sides.
  bool bisection_probe = true;
  /// Fraction of each torque limit kept free for feedback, in [0, 1): the
  /// guard plans with (1 - torque_reserve) * tau_max.
  double torque_reserve = 0.0;
  /// The least reserve, a fraction of each torque limit in [0, 1): the
  /// guard plans with (1 - max(torque_reserve, feedback_reserve)) tau_max.
  /// Even with an exact model the plant leaves the plan by the error of
  /// the integrator and the sampled loop, and the controller's feedback on
  /// that error (Kv e' + Kp e through M) adds to a plan that sits on the
  /// limit: at T = 1 ms the paper's high-capacity run commanded
  /// 1.00000006 (analytic plant) to 1.00000009 (Simbody) tau_max with no
  /// reserve. 1e-4 covers a feedback torque a thousand times that one
  /// (docs/method.md, "The feedback reserve").
  double feedback_reserve = kDefaultFeedbackReserve;
  /// Search stopping rule: stop when no remaining box's lower bound of the
  /// objective is below the best verified candidate by more than this, in
  /// rad^2 on the unscaled position term (docs/method.md section 4).
  double objective_tolerance = 1e-12;
  /// Longest catch-up join, in periods, when TRACK resumes away from the
  /// reference (see guard_step.h).
  int max_join_periods = 32;
  /// Joint limits: positions, speeds and torques.
  multibody::ArmLimits limits;
  /// When set, every segment the guard commits by TRACK or LIMIT is one
  /// from which the controller's brake stops the arm short of the limits if
  /// the link is lost at any instant of it (guard_step.h). Off by default
  /// (simulation has no link to lose); the hardware diagram sets it from the
  /// scenario's hardware section.
  std::optional<ControllerBrakeCondition> controller_brake;
};

/// Throws std::invalid_argument unless every field is finite and in range:
/// period > 0; margin >= 0 and 2 margin < each joint's range; 0 <=
/// position_slack <= margin / 10 (or <= 1e-9 when margin is 0); lambda in
/// [0, 1]; epsilon > 0; 1 <= max_boxes <= 10^6; 0 <= refinement_boxes <=
/// max_boxes (0 skips the refinement); 1 <= max_enclosures <= 10^7; 1 <=
/// first_candidate_enclosures <= 10^7 (above max_enclosures it bounds
/// nothing); piece
/// budgets (bisection_stop_pieces too)
/// budgets in [1, 4096]; 0 <= payload_lower <= payload_upper; torque_reserve
/// and feedback_reserve in [0, 1); objective_tolerance >= 0; max_join_periods in [1, 4096]; the
/// limits valid (multibody::Validate); a controller_brake with valid
/// parameters (Validate(ControllerBrakeParameters)) and finite allowances
/// >= 0.
void Validate(const GuardSettings& settings);

/// Stable name of a check method ("path", "paper_box").
const char* ToString(CheckMethod method);

}  // namespace armguard::safety
