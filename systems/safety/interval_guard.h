#pragma once
/// @file
/// IntervalGuard: the interval guard of docs/method.md sections 3-5 as a
/// LeafSystem, a thin shell around GuardStep() (guard_step.h).
///
///                               +----------------+
///   reference (6) ------------->|                |--> desired (6)
///   q, q', q'' at t             | interval guard |    q_r, q_r', q_r'' now
///   reference_preview (6) ----->|  period T      |--> mode (1)
///   q, q', q'' at t + T         |                |--> statistics (8)
///   reference_far_preview (6) ->|                |
///   q, q', q'' at t + 2T        +----------------+
///   (planned ahead only)
///
/// State: one discrete vector (guard_state_vector.h): the committed state,
/// the committed segment over [t, t + T], the mode, the TRACK join
/// countdown and the last sample's statistics. A periodic discrete update
/// at t = k T (offset 0) reads both inputs and commits the next segment.
///
/// Outputs, continuous in time:
///  * "desired": the committed segment evaluated at the context's time; it
///    depends on the state and the time only, not on the inputs (no direct
///    feedthrough), so the controller's feedback loop through it is not an
///    algebraic loop;
///  * "mode": 0 TRACK, 1 LIMIT, 2 BRAKE (GuardMode, stable codes) of the
///    period under way;
///  * "statistics": the last sample's [boxes evaluated, undecided boxes,
///    microseconds, fault flags (GuardFault bits), objective gap ((rad/s)^2),
///    torque enclosures (the sample's work), TRACK join periods, budget cut
///    (1 when the work bound cut the sample)] (StatisticsIndex).
///
/// The initial committed state is the constructor's (q0, v0), at rest in a
/// zero-acceleration segment ending at time 0; SetCommittedState() changes
/// it in a Context (e.g. to start on the reference at its initial state, as
/// the diagrams do). It should be a valid state; if it is not, the first
/// sample reports a fault or BRAKEs.
///
/// The search workspace lives in a record of the Context (sized when the
/// Context is made): an update allocates nothing.
///
/// Planned ahead (GuardExecution: kOneAhead in simulation, kPlannerThread
/// on hardware; guard_planner.h), each update commits the sample planned
/// during the period before and plans the next one from the reference at
/// t + T and t + 2T (inputs 1 and 2); on a planner thread the update only
/// hands the job over. The first sample after a new committed state is
/// computed in the update itself. A plan that is not ready at its time is
/// replaced by the verified stop from the committed state (BRAKE;
/// FollowVerifiedStop) and counted (GetPlannerStatistics): the update never
/// waits for planning. Without late plans, kPlannerThread commits the
/// plans of kOneAhead bit for bit; they differ from kAtSample's only by the
/// rounding of the sample times at which the reference is read.

#include "armguard/multibody/arm_parameters.h"
#include "armguard/systems/framework/leaf_system.h"
#include "armguard/systems/safety/guard_model.h"
#include "armguard/systems/safety/guard_planner.h"
#include "armguard/systems/safety/guard_settings.h"
#include "armguard/systems/safety/guard_state_vector.h"
#include "armguard/systems/safety/guard_step.h"

namespace armguard::safety {

/// The interval guard as a discrete LeafSystem with period T (see above).
class IntervalGuard final : public systems::LeafSystem {
 public:
  /// Positions in the "statistics" output.
  enum StatisticsIndex : int {
    kBoxesEvaluated = 0,    ///< F evaluations (boxes and points) in the search
    kUndecidedBoxes = 1,    ///< F answers 0
    kMicroseconds = 2,      ///< wall time of the sample, us
    kFaultFlags = 3,        ///< GuardFault bits, as a double
    kObjectiveGap = 4,      ///< LIMIT: objective minus lower bound, (rad/s)^2
    kTorqueEnclosures = 5,  ///< interval evaluations of the dynamics
    kJoinPeriods = 6,       ///< TRACK: periods of the current join
    kBudgetCut = 7,         ///< 1 when a hard work bound cut the sample, else 0
    kBrakeUnverified = 8,   ///< 1 when a controller-brake condition was not verified kept
    kStatisticsSize = 9,    ///< the output's size
  };

  /// The guard for the arm `arm` (its payload field is ignored: the guard
  /// is safe for every payload in settings' interval) with `settings`,
  /// starting from the committed state (initial_q, initial_v). Validates
  /// everything (std::invalid_argument naming the field).
  /// `execution` chooses synchronous samples (the default) or a planner
  /// thread one period ahead.
  IntervalGuard(const multibody::ArmParameters& arm, const GuardSettings& settings,
                const Vec2<double>& initial_q = {0.0, 0.0},
                const Vec2<double>& initial_v = {0.0, 0.0}, GuardExecution execution = {});

  /// Input 0, "reference" (6): (q, q', q'') of the reference at the sample
  /// time t.
  const systems::InputPort& get_reference_input_port() const { return get_input_port(0); }
  /// Input 1, "reference_preview" (6): (q, q', q'') of the reference at
  /// t + T.
  const systems::InputPort& get_reference_preview_input_port() const { return get_input_port(1); }
  /// Input 2, "reference_far_preview" (6): (q, q', q'') of the reference at
  /// t + 2T; declared only when samples are planned ahead (plans_ahead()).
  const systems::InputPort& get_reference_far_preview_input_port() const {
    return get_input_port(2);
  }
  /// Whether each sample is planned one period ahead (kOneAhead or
  /// kPlannerThread), with the input "reference_far_preview".
  bool plans_ahead() const { return execution_.scheduling != GuardScheduling::kAtSample; }
  /// Output 0, "desired" (6): (q_r, q_r', q_r'') of the committed segment
  /// at the context's time.
  const systems::OutputPort& get_desired_output_port() const { return get_output_port(0); }
  /// Output 1, "mode" (1): the GuardMode code of the period under way.
  const systems::OutputPort& get_mode_output_port() const { return get_output_port(1); }
  /// Output 2, "statistics" (kStatisticsSize): the last sample's
  /// statistics, indexed by StatisticsIndex.
  const systems::OutputPort& get_statistics_output_port() const { return get_output_port(2); }

  /// The immutable model every check uses.
  const GuardModel& model() const { return model_; }
  /// The sample period T, s (settings.period).
  double period() const { return model_.settings.period; }

  /// Makes (q, v) the committed state at `time` in `context`: the state
  /// the next sample plans from (a zero-acceleration segment ending there).
  void SetCommittedState(systems::Context* context, const Vec2<double>& q, const Vec2<double>& v,
                         double time = 0.0) const;

  /// From the next sample on, follow a controlled stop (controlled_stop.h)
  /// with time constant `time_constant` (s) from the committed state
  /// instead of the reference inputs, verified as any reference is: e.g.
  /// before a hardware run turns the motors off. Until then the arm keeps
  /// its plan. Throws std::invalid_argument for a time constant that is not
  /// finite and > 0.
  void RequestStop(systems::Context* context, double time_constant) const;

  /// The guard's state and last statistics in `context`.
  void GetGuardState(const systems::Context& context, GuardState* state,
                     GuardStatistics* statistics) const;

  /// The planner's statistics in `context` (all zero without a planner
  /// thread): late samples, the longest planning time.
  PlannerStatistics GetPlannerStatistics(const systems::Context& context) const;

 private:
  void Update(const systems::Context& context, Eigen::Ref<Eigen::VectorXd> next) const;
  void CalcDesired(const systems::Context& context, Eigen::VectorXd* desired) const;
  void CalcMode(const systems::Context& context, Eigen::VectorXd* mode) const;
  void CalcStatistics(const systems::Context& context, Eigen::VectorXd* statistics) const;
  GuardPlanner* PlannerOf(const systems::Context& context) const;  // null: synchronous

  GuardModel model_;
  GuardExecution execution_;
  int workspace_record_ = -1;
  int planner_record_ = -1;
};

}  // namespace armguard::safety
