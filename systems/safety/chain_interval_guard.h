#pragma once
/// @file
/// ChainIntervalGuard: the N-joint guard (chain_guard_step.h,
/// docs/method.md section 8) as a discrete LeafSystem of period T, the
/// counterpart of IntervalGuard for serial chains.
///
///                                   +----------------------+
///   reference (3N) ---------------->|                      |--> desired (3N)
///   q, q', q'' at t                 | chain interval guard |    q_r, q_r', q_r'' now
///   reference_preview (3N) -------->|  period T            |--> mode (1)
///   q, q', q'' at t + T             |                      |
///   reference_far_preview (3N) ---->|                      |
///   q, q', q'' at t + 2T            +----------------------+
///   (planned ahead only)
///
/// State: one discrete vector (chain_guard_state_vector.h). A periodic
/// update at t = k T reads the inputs and commits the next segment;
/// "desired" is the committed segment at the context's time and does not
/// depend on the inputs (no direct feedthrough).
///
/// Planned ahead (GuardExecution: kOneAhead in simulation, kPlannerThread
/// on hardware; basic_guard_planner.h), as the two-joint IntervalGuard is:
/// each update commits the sample planned during the period before and
/// plans the next one from the reference at t + T and t + 2T (inputs 1 and
/// 2); on a planner thread the update only hands the job over. The first
/// sample after a new committed state is computed in the update itself. A
/// plan that is not ready at its time is replaced by one more period of the
/// committed state's verified stop (BRAKE; FollowVerifiedChainStop) and
/// counted (GetPlannerStatistics): the update never waits for planning.
/// Without late plans, kPlannerThread commits the plans of kOneAhead bit
/// for bit.

#include "armguard/multibody/serial_chain.h"
#include "armguard/systems/framework/leaf_system.h"
#include "armguard/systems/safety/chain_guard_planner.h"
#include "armguard/systems/safety/chain_guard_step.h"

namespace armguard::safety {

/// The N-joint guard as a block (see the file comment).
class ChainIntervalGuard final : public systems::LeafSystem {
 public:
  /// The guard for `chain` (its payload field is ignored: the guard is safe
  /// for every payload in the settings' interval), starting from the
  /// committed state (q0, v0) at time 0 (SetCommittedState changes it).
  /// Validates everything. `execution` chooses synchronous samples (the
  /// default) or samples planned one period ahead.
  ChainIntervalGuard(const multibody::SerialChain& chain, const ChainGuardSettings& settings,
                     const JointVector<double>& q0 = {}, const JointVector<double>& v0 = {},
                     GuardExecution execution = {});

  /// Input 0, "reference" (3N): the reference at the sample time t.
  const systems::InputPort& get_reference_input_port() const { return get_input_port(0); }
  /// Input 1, "reference_preview" (3N): the reference at t + T.
  const systems::InputPort& get_reference_preview_input_port() const { return get_input_port(1); }
  /// Input 2, "reference_far_preview" (3N): the reference at t + 2T;
  /// declared only when samples are planned ahead (plans_ahead()).
  const systems::InputPort& get_reference_far_preview_input_port() const {
    return get_input_port(2);
  }
  /// Whether each sample is planned one period ahead (kOneAhead or
  /// kPlannerThread), with the input "reference_far_preview".
  bool plans_ahead() const { return execution_.scheduling != GuardScheduling::kAtSample; }
  /// Output 0, "desired" (3N): the committed segment at the context's time.
  const systems::OutputPort& get_desired_output_port() const { return get_output_port(0); }
  /// Output 1, "mode" (1): the GuardMode code of the period under way.
  const systems::OutputPort& get_mode_output_port() const { return get_output_port(1); }

  /// The immutable model the checks use.
  const ChainGuardModel& model() const { return model_; }

  /// The sample period T, s.
  double period() const { return model_.settings.period; }

  /// Makes (q, v) the committed state at `time` in `context` (a job in
  /// flight, planned from the old state, is dropped).
  void SetCommittedState(systems::Context* context, const JointVector<double>& q,
                         const JointVector<double>& v, double time = 0.0) const;

  /// From the next sample on, follow a controlled stop with time constant
  /// `time_constant` (s) from the committed state instead of the reference
  /// inputs, verified as any reference is (RequestChainControlledStop):
  /// e.g. before a hardware run turns the motors off. Until then the arm
  /// keeps its plan. Throws std::invalid_argument for a time constant that
  /// is not finite and > 0.
  void RequestStop(systems::Context* context, double time_constant) const;

  /// The guard's state and last statistics in `context`.
  void GetGuardState(const systems::Context& context, ChainGuardState* state,
                     ChainGuardStatistics* statistics) const;

  /// The planner's statistics in `context` (all zero when not planned
  /// ahead): late samples, the longest planning time.
  PlannerStatistics GetPlannerStatistics(const systems::Context& context) const;

 private:
  void Update(const systems::Context& context, Eigen::Ref<Eigen::VectorXd> next) const;
  void CalcDesired(const systems::Context& context, Eigen::VectorXd* desired) const;
  void CalcMode(const systems::Context& context, Eigen::VectorXd* mode) const;
  ChainGuardPlanner* PlannerOf(const systems::Context& context) const;  // null: synchronous

  ChainGuardModel model_;
  GuardExecution execution_;
  int planner_record_ = -1;
};

}  // namespace armguard::safety
