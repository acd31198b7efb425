#include "armguard/systems/safety/chain_interval_guard.h"

#include "armguard/systems/framework/context.h"
#include "armguard/systems/safety/chain_guard_state_vector.h"

namespace armguard::safety {
namespace {

ChainReferenceState ToReference(int n, const Eigen::VectorXd& x) {
  ChainReferenceState r;
  for (int i = 0; i < n; ++i) {
    r.q[i] = x[i];
    r.v[i] = x[n + i];
  }
  return r;
}

}  // namespace

ChainIntervalGuard::ChainIntervalGuard(const multibody::SerialChain& chain,
                                       const ChainGuardSettings& settings,
                                       const JointVector<double>& q0, const JointVector<double>& v0,
                                       GuardExecution execution)
    : model_(MakeChainGuardModel(chain, settings)), execution_(std::move(execution)) {
  set_name("chain_interval_guard");
  const int n = model_.joints;
  DeclareVectorInputPort("reference", 3 * n);
  DeclareVectorInputPort("reference_preview", 3 * n);
  if (plans_ahead()) DeclareVectorInputPort("reference_far_preview", 3 * n);
  DeclareVectorOutputPort("desired", 3 * n, &ChainIntervalGuard::CalcDesired, systems::kNoInputs);
  DeclareVectorOutputPort("mode", 1, &ChainIntervalGuard::CalcMode, systems::kNoInputs);
  Eigen::VectorXd x(ChainGuardStateVectorSize(n));
  PackChainGuardState(n, MakeInitialChainGuardState(model_, q0, v0, 0.0), ChainGuardStatistics{},
                      x.data());
  DeclareDiscreteState(x);
  // The planner refers to model_, which lives as long as this system.
  if (plans_ahead()) planner_record_ = DeclareRecord(ChainGuardPlannerRecord(model_, execution_));
  DeclarePeriodicDiscreteUpdateEvent(settings.period, 0.0, &ChainIntervalGuard::Update);
}

void ChainIntervalGuard::SetCommittedState(systems::Context* context, const JointVector<double>& q,
                                           const JointVector<double>& v, double time) const {
  ValidateContext(*context);
  PackChainGuardState(model_.joints, MakeInitialChainGuardState(model_, q, v, time),
                      ChainGuardStatistics{}, context->get_mutable_discrete_state().data());
  if (ChainGuardPlanner* planner = PlannerOf(*context)) planner->Reset();
}

void ChainIntervalGuard::RequestStop(systems::Context* context, double time_constant) const {
  ValidateContext(*context);
  const int n = model_.joints;
  ChainGuardState state;
  ChainGuardStatistics statistics;
  double* x = context->get_mutable_discrete_state().data();
  UnpackChainGuardState(n, x, &state, &statistics);
  RequestChainControlledStop(model_, time_constant, &state);
  PackChainGuardState(n, state, statistics, x);
  // The job in flight followed the reference: replan the next sample from
  // the stopping state (its reference inputs are ignored while stopping).
  // If the planner is still busy, that sample follows the verified stop.
  if (ChainGuardPlanner* planner = PlannerOf(*context)) {
    ChainPlannerJob job;
    job.sample_time = state.segment.start_time + state.segment.period;
    job.state = state;
    planner->Replan(job);
  }
}

PlannerStatistics ChainIntervalGuard::GetPlannerStatistics(const systems::Context& context) const {
  const ChainGuardPlanner* planner = PlannerOf(context);
  return planner != nullptr ? planner->statistics() : PlannerStatistics{};
}

ChainGuardPlanner* ChainIntervalGuard::PlannerOf(const systems::Context& context) const {
  if (planner_record_ < 0) return nullptr;
  return context.get_mutable_record<ChainGuardPlannerRecord>(planner_record_).get();
}

void ChainIntervalGuard::GetGuardState(const systems::Context& context, ChainGuardState* state,
                                       ChainGuardStatistics* statistics) const {
  UnpackChainGuardState(model_.joints, context.get_discrete_state().data(), state, statistics);
}

void ChainIntervalGuard::Update(const systems::Context& context,
                                Eigen::Ref<Eigen::VectorXd> next) const {
  const int n = model_.joints;
  ChainGuardState state;
  ChainGuardStatistics statistics;
  UnpackChainGuardState(n, context.get_discrete_state().data(), &state, &statistics);
  const double time = context.get_time();
  const ChainReferenceState preview = ToReference(n, EvalInput(context, 1));
  ChainGuardPlanner* planner = PlannerOf(context);
  if (planner == nullptr || !planner->has_submitted()) {
    ChainGuardStep(model_, time, ToReference(n, EvalInput(context, 0)), preview, &state,
                   &statistics);
  } else if (!planner->TakePlan(time, model_.settings.period, &state, &statistics)) {
    FollowVerifiedChainStop(model_, time, &state, &statistics);
  }
  if (planner != nullptr) {
    ChainPlannerJob job;
    job.sample_time = time + model_.settings.period;
    job.state = state;
    job.now = preview;
    job.next = ToReference(n, EvalInput(context, 2));
    if (!planner->Submit(job)) planner->CountBusy();
  }
  PackChainGuardState(n, state, statistics, next.data());
}

void ChainIntervalGuard::CalcDesired(const systems::Context& context,
                                     Eigen::VectorXd* desired) const {
  const int n = model_.joints;
  ChainGuardState state;
  ChainGuardStatistics statistics;
  UnpackChainGuardState(n, context.get_discrete_state().data(), &state, &statistics);
  JointVector<double> q{}, v{}, a{};
  EvaluateChainSegment(state.segment, context.get_time(), &q, &v, &a);
  for (int i = 0; i < n; ++i) {
    (*desired)[i] = q[i];
    (*desired)[n + i] = v[i];
    (*desired)[2 * n + i] = a[i];
  }
}

void ChainIntervalGuard::CalcMode(const systems::Context& context, Eigen::VectorXd* mode) const {
  ChainGuardState state;
  ChainGuardStatistics statistics;
  UnpackChainGuardState(model_.joints, context.get_discrete_state().data(), &state, &statistics);
  (*mode)[0] = static_cast<double>(static_cast<int>(state.mode));
}

}  // namespace armguard::safety
