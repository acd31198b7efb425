#include "armguard/systems/safety/interval_guard.h"

#include "armguard/systems/framework/context.h"
#include "armguard/systems/safety/velocity_search.h"

namespace armguard::safety {
namespace {

ReferenceSample ToSample(const Eigen::VectorXd& x) {
  ReferenceSample r;
  r.q = {x[0], x[1]};
  r.v = {x[2], x[3]};
  r.a = {x[4], x[5]};
  return r;
}

Eigen::VectorXd InitialVector(const GuardModel& model, const Vec2<double>& q,
                              const Vec2<double>& v) {
  Eigen::VectorXd x(kGuardStateVectorSize);
  PackGuardState(MakeInitialGuardState(model, q, v, 0.0), GuardStatistics{}, x.data());
  return x;
}

}  // namespace

IntervalGuard::IntervalGuard(const multibody::ArmParameters& arm, const GuardSettings& settings,
                             const Vec2<double>& initial_q, const Vec2<double>& initial_v,
                             GuardExecution execution)
    : model_(MakeGuardModel(arm, settings)), execution_(std::move(execution)) {
  set_name("interval_guard");
  DeclareVectorInputPort("reference", 6);
  DeclareVectorInputPort("reference_preview", 6);
  if (plans_ahead()) DeclareVectorInputPort("reference_far_preview", 6);
  DeclareVectorOutputPort("desired", 6, &IntervalGuard::CalcDesired, systems::kNoInputs);
  DeclareVectorOutputPort("mode", 1, &IntervalGuard::CalcMode, systems::kNoInputs);
  DeclareVectorOutputPort("statistics", kStatisticsSize, &IntervalGuard::CalcStatistics,
                          systems::kNoInputs);
  DeclareDiscreteState(InitialVector(model_, initial_q, initial_v));
  // The workspace refers to model_, which lives as long as this system.
  workspace_record_ = DeclareRecord(VelocitySearch(model_));
  if (plans_ahead()) {
    planner_record_ = DeclareRecord(GuardPlannerRecord(model_, execution_));
  }
  DeclarePeriodicDiscreteUpdateEvent(model_.settings.period, 0.0, &IntervalGuard::Update);
}

void IntervalGuard::SetCommittedState(systems::Context* context, const Vec2<double>& q,
                                      const Vec2<double>& v, double time) const {
  ValidateContext(*context);
  PackGuardState(MakeInitialGuardState(model_, q, v, time), GuardStatistics{},
                 context->get_mutable_discrete_state().data());
  // A job in flight planned from the old state; the next sample is
  // computed in the update again.
  if (GuardPlanner* planner = PlannerOf(*context)) planner->Reset();
}

void IntervalGuard::RequestStop(systems::Context* context, double time_constant) const {
  ValidateContext(*context);
  GuardState state;
  GuardStatistics statistics;
  double* x = context->get_mutable_discrete_state().data();
  UnpackGuardState(x, &state, &statistics);
  RequestControlledStop(model_, time_constant, &state);
  PackGuardState(state, statistics, x);
  // The job in flight followed the reference: replan the next sample from
  // the stopping state (its reference inputs are ignored while stopping).
  // If the planner is still busy, that sample follows the verified stop.
  if (GuardPlanner* planner = PlannerOf(*context)) {
    PlannerJob job;
    job.sample_time = state.segment.start_time + state.segment.period;
    job.state = state;
    planner->Replan(job);
  }
}

PlannerStatistics IntervalGuard::GetPlannerStatistics(const systems::Context& context) const {
  const GuardPlanner* planner = PlannerOf(context);
  return planner != nullptr ? planner->statistics() : PlannerStatistics{};
}

GuardPlanner* IntervalGuard::PlannerOf(const systems::Context& context) const {
  if (planner_record_ < 0) return nullptr;
  return context.get_mutable_record<GuardPlannerRecord>(planner_record_).get();
}

void IntervalGuard::GetGuardState(const systems::Context& context, GuardState* state,
                                  GuardStatistics* statistics) const {
  UnpackGuardState(context.get_discrete_state().data(), state, statistics);
}

void IntervalGuard::Update(const systems::Context& context,
                           Eigen::Ref<Eigen::VectorXd> next) const {
  GuardState state;
  GuardStatistics statistics;
  UnpackGuardState(context.get_discrete_state().data(), &state, &statistics);
  const double time = context.get_time();
  const ReferenceSample now = ToSample(EvalInput(context, 0));
  const ReferenceSample preview = ToSample(EvalInput(context, 1));
  GuardPlanner* planner = PlannerOf(context);
  if (planner == nullptr || !planner->has_submitted()) {
    VelocitySearch& search = context.get_mutable_record<VelocitySearch>(workspace_record_);
    GuardStep(model_, &search, time, now, preview, &state, &statistics);
  } else if (!planner->TakePlan(time, model_.settings.period, &state, &statistics)) {
    FollowVerifiedStop(model_, time, &state, &statistics);
  }
  if (planner != nullptr) {
    PlannerJob job;
    job.sample_time = time + model_.settings.period;
    job.state = state;
    job.now = preview;
    job.next = ToSample(EvalInput(context, 2));
    if (!planner->Submit(job)) planner->CountBusy();
  }
  PackGuardState(state, statistics, next.data());
}

void IntervalGuard::CalcDesired(const systems::Context& context, Eigen::VectorXd* desired) const {
  CommittedSegment segment;
  UnpackCommittedSegment(context.get_discrete_state().data(), &segment);
  Vec2<double> q, v, a;
  EvaluateSegment(segment, context.get_time(), &q, &v, &a);
  *desired << q[0], q[1], v[0], v[1], a[0], a[1];
}

void IntervalGuard::CalcMode(const systems::Context& context, Eigen::VectorXd* mode) const {
  const GuardMode committed = UnpackGuardMode(context.get_discrete_state().data());
  (*mode)[0] = static_cast<double>(static_cast<int>(committed));
}

void IntervalGuard::CalcStatistics(const systems::Context& context, Eigen::VectorXd* out) const {
  GuardState state;
  GuardStatistics s;
  UnpackGuardState(context.get_discrete_state().data(), &state, &s);
  (*out)[kBoxesEvaluated] = s.boxes_evaluated;
  (*out)[kUndecidedBoxes] = s.undecided_boxes;
  (*out)[kMicroseconds] = s.microseconds;
  (*out)[kFaultFlags] = s.fault;
  (*out)[kObjectiveGap] = s.objective_gap;
  (*out)[kTorqueEnclosures] = static_cast<double>(s.torque_enclosures);
  (*out)[kJoinPeriods] = s.join_periods;
  (*out)[kBudgetCut] = s.budget_cut ? 1.0 : 0.0;
  (*out)[kBrakeUnverified] = s.brake_unverified ? 1.0 : 0.0;
}

}  // namespace armguard::safety
