#include "armguard/systems/analysis/simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

namespace armguard::systems {

/// The System as the integrator sees it: x' = f(t, x) and the witness
/// functions as root functions, all evaluated in the root Context.
class Simulator::SystemOde final : public OdeSystem {
 public:
  SystemOde(const System& system, Context* context, const EventCollection* events)
      : system_(system), context_(context), events_(events) {}

  int state_size() const override { return system_.num_continuous_states(); }

  void CalcDerivatives(double t, const double* x, double* xdot) override {
    context_->SetTimeAndContinuousState(t, x);
    system_.CalcTimeDerivatives(*context_, Eigen::Map<Eigen::VectorXd>(xdot, state_size()));
  }

  int num_roots() const override { return static_cast<int>(events_->witnesses.size()); }

  void CalcRoots(double t, const double* x, double* g) override {
    context_->SetTimeAndContinuousState(t, x);
    for (std::size_t i = 0; i < events_->witnesses.size(); ++i) {
      const BoundWitness& bound = events_->witnesses[i];
      g[i] = bound.witness->value(*bound.context);
    }
  }

  int root_direction(int i) const override {
    switch (events_->witnesses[i].witness->direction) {
      case WitnessDirection::kPositiveToNonPositive:
        return -1;
      case WitnessDirection::kNegativeToNonNegative:
        return +1;
      case WitnessDirection::kCrossesZero:
        return 0;
    }
    return 0;
  }

 private:
  const System& system_;
  Context* context_;
  const EventCollection* events_;
};

Simulator::Simulator(const System& system, std::unique_ptr<Context> context)
    : system_(system), context_(context ? std::move(context) : system.CreateDefaultContext()) {
  system_.ValidateContext(*context_);
  if (!context_->is_root()) {
    throw std::invalid_argument("Simulator needs a root context (from CreateDefaultContext())");
  }
}

Simulator::~Simulator() = default;

void Simulator::set_integrator(IntegratorKind kind, const IntegratorSettings& settings) {
  if (initialized_) {
    throw std::logic_error("Simulator::set_integrator must be called before Initialize()");
  }
  MakeIntegrator(kind, settings);  // validates the settings now, not at the first step
  // The state size is known here too: a wrong-sized atol_per_state fails now.
  ValidateIntegratorSettings(settings, system_.num_continuous_states());
  integrator_kind_ = kind;
  integrator_settings_ = settings;
}

namespace {

// A setting that must be finite and >= 0; 0 means `zero_means`.
void RequireFiniteNonNegative(const char* what, double value, const char* zero_means) {
  if (std::isfinite(value) && value >= 0.0) return;
  std::ostringstream message;
  message << what << " " << value << " must be finite and >= 0 (0 = " << zero_means << ")";
  throw std::invalid_argument(message.str());
}

}  // namespace

void Simulator::set_target_realtime_rate(double rate) {
  RequireFiniteNonNegative("target realtime rate", rate, "as fast as possible");
  target_realtime_rate_ = rate;
  pace_anchored_ = false;
}

void Simulator::set_check_interval(double interval) {
  RequireFiniteNonNegative("check interval (s)", interval, "check at step ends only");
  check_interval_ = interval;
}

Context& Simulator::get_mutable_context() {
  needs_reinitialization_ = true;
  return *context_;
}

double Simulator::EventTime(std::size_t i) const {
  const BoundPeriodicEvent& event = events_.periodic[i];
  return event.offset + static_cast<double>(periodic_counts_[i]) * event.period;
}

bool Simulator::IsDue(std::size_t i, double time) const {
  // Times are computed as offset + k * period; two events meant to coincide
  // may differ by rounding, so "due" allows a few ulps.
  const double tolerance = 1e-13 * std::max(1.0, std::abs(time));
  return EventTime(i) <= time + tolerance;
}

double Simulator::NextEventTime() const {
  double next = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < events_.periodic.size(); ++i) next = std::min(next, EventTime(i));
  return next;
}

void Simulator::Initialize() {
  const double t0 = context_->get_time();
  pace_anchored_ = false;
  events_ = EventCollection{};
  system_.CollectEvents(context_.get(), &events_);
  periodic_counts_.assign(events_.periodic.size(), 0);
  for (std::size_t i = 0; i < events_.periodic.size(); ++i) {
    const BoundPeriodicEvent& event = events_.periodic[i];
    // The first firing at or after t0 (an event due at t0 fires at t0).
    const double tolerance = 1e-13 * std::max(1.0, std::abs(t0));
    long k = static_cast<long>(std::max(0.0, std::ceil((t0 - event.offset) / event.period)));
    while (k > 0 && event.offset + static_cast<double>(k - 1) * event.period >= t0 - tolerance) --k;
    while (event.offset + static_cast<double>(k) * event.period < t0 - tolerance) ++k;
    periodic_counts_[i] = k;
  }
  discrete_scratch_ = Eigen::VectorXd::Zero(system_.num_discrete_states());
  continuous_scratch_ = Eigen::VectorXd::Zero(system_.num_continuous_states());
  root_flags_.assign(events_.witnesses.size(), 0);
  dense_state_ = Eigen::VectorXd::Zero(system_.num_continuous_states());
  witness_checked_.assign(events_.witnesses.size(), 0.0);
  witness_probe_.assign(events_.witnesses.size(), 0.0);

  for (const BoundEvent& event : events_.initialization) {
    event.handler->unrestricted_update(event.context);
    ++statistics_.unrestricted_updates;
  }

  if (integrator_) integrator_base_ = integrator_->statistics();
  integrator_.reset();
  ode_.reset();
  if (system_.num_continuous_states() > 0) {
    ode_ = std::make_unique<SystemOde>(system_, context_.get(), &events_);
    integrator_ = MakeIntegrator(integrator_kind_, integrator_settings_);
    continuous_scratch_ = context_->get_continuous_state();
    integrator_->Initialize(ode_.get(), t0, continuous_scratch_.data());
    context_->SetTimeAndContinuousState(t0, continuous_scratch_.data());
  }
  needs_reinitialization_ = false;
  initialized_ = true;

  HandlePerStepPublishes();
  HandlePublishesAt(t0);
}

void Simulator::ReinitializeIntegrator() {
  if (integrator_) {
    continuous_scratch_ = context_->get_continuous_state();
    integrator_->Reinitialize(context_->get_time(), continuous_scratch_.data());
    ++statistics_.integrator_reinitializations;
    // An update may have moved the state: the next check compares with it.
    if (check_interval_ > 0.0) EvaluateWitnesses(&witness_checked_);
  }
  needs_reinitialization_ = false;
}

void Simulator::HandleUpdatesAt(double time) {
  bool updated = false;
  for (std::size_t i = 0; i < events_.periodic.size(); ++i) {
    const BoundEvent& event = events_.periodic[i].event;
    if (event.handler->kind != EventKind::kUnrestrictedUpdate || !IsDue(i, time)) continue;
    event.handler->unrestricted_update(event.context);
    ++periodic_counts_[i];
    ++statistics_.unrestricted_updates;
    updated = true;
  }
  bool any_discrete = false;
  for (std::size_t i = 0; i < events_.periodic.size(); ++i) {
    const BoundEvent& event = events_.periodic[i].event;
    if (event.handler->kind != EventKind::kDiscreteUpdate || !IsDue(i, time)) continue;
    if (!any_discrete) {
      discrete_scratch_ = context_->get_discrete_state();
      any_discrete = true;
    }
    event.handler->discrete_update(*event.context,
                                   discrete_scratch_.segment(event.context->discrete_offset(),
                                                             event.context->num_discrete_states()));
    ++periodic_counts_[i];
    ++statistics_.discrete_updates;
  }
  if (any_discrete) context_->get_mutable_discrete_state() = discrete_scratch_;
  if (updated || any_discrete) needs_reinitialization_ = true;
}

void Simulator::HandlePublishesAt(double time) {
  for (std::size_t i = 0; i < events_.periodic.size(); ++i) {
    const BoundEvent& event = events_.periodic[i].event;
    if (event.handler->kind != EventKind::kPublish || !IsDue(i, time)) continue;
    event.handler->publish(*event.context);
    ++periodic_counts_[i];
    ++statistics_.publishes;
  }
}

void Simulator::HandlePerStepPublishes() {
  RunPerStepPublishes();
  if (check_interval_ > 0.0) EvaluateWitnesses(&witness_checked_);
}

void Simulator::RunPerStepPublishes() {
  for (const BoundEvent& event : events_.per_step_publish) {
    event.handler->publish(*event.context);
    ++statistics_.publishes;
  }
  last_check_time_ = context_->get_time();
}

void Simulator::EvaluateWitnesses(std::vector<double>* g) const {
  for (std::size_t i = 0; i < events_.witnesses.size(); ++i) {
    const BoundWitness& bound = events_.witnesses[i];
    (*g)[i] = bound.witness->value(*bound.context);
  }
}

bool Simulator::FlagCrossings(const std::vector<double>& before, const std::vector<double>& after,
                              int* flags) const {
  bool any = false;
  for (std::size_t i = 0; i < events_.witnesses.size(); ++i) {
    // As the integrator's root finding: a value at 0 (a restart at a
    // crossing) must leave 0 before it can cross again.
    const bool falls = before[i] > 0.0 && after[i] <= 0.0;
    const bool rises = before[i] < 0.0 && after[i] >= 0.0;
    bool crosses = false;
    switch (events_.witnesses[i].witness->direction) {
      case WitnessDirection::kPositiveToNonPositive:
        crosses = falls;
        break;
      case WitnessDirection::kNegativeToNonNegative:
        crosses = rises;
        break;
      case WitnessDirection::kCrossesZero:
        crosses = falls || rises;
        break;
    }
    if (flags != nullptr) flags[i] = crosses ? (rises ? +1 : -1) : 0;
    any = any || crosses;
  }
  return any;
}

void Simulator::ProbeAt(double t) {
  integrator_->CalcDenseState(t, dense_state_.data());
  context_->SetTimeAndContinuousState(t, dense_state_.data());
  EvaluateWitnesses(&witness_probe_);
}

bool Simulator::CheckInsideStep(double step_end) {
  if (check_interval_ <= 0.0) return false;
  for (double t = last_check_time_ + check_interval_; t < step_end;
       t = last_check_time_ + check_interval_) {
    ProbeAt(t);
    if (FlagCrossings(witness_checked_, witness_probe_, nullptr)) {
      CutStepAtCrossing(last_check_time_, t);
      return true;
    }
    // Publishes do not change the state: these values are the check's.
    witness_checked_.swap(witness_probe_);
    RunPerStepPublishes();
  }
  return false;
}

void Simulator::CutStepAtCrossing(double t_before, double t_after) {
  // Bisection on the interpolant, keeping a crossing in (t_before, t_after]
  // (witness_checked_ holds the values at t_before); the tolerance is the
  // integrator's root finding's.
  const double tolerance =
      100.0 * std::numeric_limits<double>::epsilon() * (std::abs(t_after) + check_interval_);
  while (t_after - t_before > tolerance) {
    const double middle = 0.5 * (t_before + t_after);
    if (!(middle > t_before && middle < t_after)) break;
    ProbeAt(middle);
    if (FlagCrossings(witness_checked_, witness_probe_, nullptr)) {
      t_after = middle;
    } else {
      t_before = middle;
      witness_checked_.swap(witness_probe_);
    }
  }
  ProbeAt(t_after);
  FlagCrossings(witness_checked_, witness_probe_, root_flags_.data());
  HandleWitnesses();
  // The integrator stands at the step's end, past the crossing.
  needs_reinitialization_ = true;
}

void Simulator::HandleWitnesses() {
  bool any_discrete = false;
  for (std::size_t i = 0; i < events_.witnesses.size(); ++i) {
    if (root_flags_[i] == 0) continue;
    const BoundWitness& bound = events_.witnesses[i];
    const EventHandler& handler = bound.witness->handler;
    ++statistics_.witness_events;
    switch (handler.kind) {
      case EventKind::kPublish:
        if (handler.publish) handler.publish(*bound.context);
        ++statistics_.publishes;
        // Restart at the root even though the state did not change: a
        // witness that stays at 0 there (a joint grazing its limit) makes
        // CVODE's next root check fail ("root found at and very near t");
        // a restart makes a root that is zero at t0 inactive until it moves.
        needs_reinitialization_ = true;
        break;
      case EventKind::kUnrestrictedUpdate:
        handler.unrestricted_update(bound.context);
        ++statistics_.unrestricted_updates;
        needs_reinitialization_ = true;
        break;
      case EventKind::kDiscreteUpdate:
        if (!any_discrete) {
          discrete_scratch_ = context_->get_discrete_state();
          any_discrete = true;
        }
        handler.discrete_update(*bound.context,
                                discrete_scratch_.segment(bound.context->discrete_offset(),
                                                          bound.context->num_discrete_states()));
        ++statistics_.discrete_updates;
        break;
    }
  }
  if (any_discrete) {
    context_->get_mutable_discrete_state() = discrete_scratch_;
    needs_reinitialization_ = true;
  }
}

void Simulator::PaceToWallClock() {
  if (target_realtime_rate_ <= 0.0) return;
  const double lead = (context_->get_time() - pace_sim_origin_) / target_realtime_rate_;
  const auto due =
      pace_wall_origin_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(lead));
  const auto now = std::chrono::steady_clock::now();
  if (now < due) {
    std::this_thread::sleep_until(due);
  } else {
    statistics_.max_realtime_lag_seconds = std::max(
        statistics_.max_realtime_lag_seconds, std::chrono::duration<double>(now - due).count());
  }
}

void Simulator::AdvanceTo(double time) {
  if (!initialized_) Initialize();
  const double sim_start = context_->get_time();
  if (!(time >= sim_start)) {
    std::ostringstream message;
    message << "Simulator::AdvanceTo(" << time
            << "): the simulation is already at t = " << sim_start << "; time only moves forward";
    throw std::invalid_argument(message.str());
  }
  stopped_by_monitor_ = false;
  const auto wall_start = std::chrono::steady_clock::now();
  if (!pace_anchored_) {
    pace_anchored_ = true;
    pace_wall_origin_ = wall_start;
    pace_sim_origin_ = sim_start;
  }
  // The statistics count what was done also when a block or the integrator
  // throws mid-way (a driver fault ends a hardware run that way).
  struct CountOnExit {
    Simulator* self;
    double sim_start;
    std::chrono::steady_clock::time_point wall_start;
    ~CountOnExit() { self->CountAdvance(sim_start, wall_start); }
  } count_on_exit{this, sim_start, wall_start};
  while (context_->get_time() < time) {
    const double now = context_->get_time();
    HandleUpdatesAt(now);
    HandlePublishesAt(now);  // normally none left; keeps NextEventTime() > now
    if (needs_reinitialization_) ReinitializeIntegrator();
    const double stop = std::min(NextEventTime(), time);
    if (integrator_) {
      const IntegratorStep step = integrator_->Step(stop, continuous_scratch_.data());
      if (!CheckInsideStep(step.time)) {
        context_->SetTimeAndContinuousState(step.time, continuous_scratch_.data());
        if (step.root_found) {
          integrator_->GetRootFlags(root_flags_.data());
          HandleWitnesses();
        }
      }
      if (needs_reinitialization_) ReinitializeIntegrator();
    } else {
      context_->SetTime(stop);
    }
    ++statistics_.steps;
    HandlePerStepPublishes();
    if (context_->get_time() >= stop) HandlePublishesAt(context_->get_time());
    PaceToWallClock();
    if (monitor_ && !monitor_(*context_)) {
      stopped_by_monitor_ = true;
      break;
    }
  }
}

void Simulator::set_monitor(std::function<bool(const Context&)> keep_going) {
  monitor_ = std::move(keep_going);
}

void Simulator::CountAdvance(double sim_start, std::chrono::steady_clock::time_point wall_start) {
  if (integrator_) {
    const IntegratorStatistics current = integrator_->statistics();
    statistics_.derivative_evaluations =
        integrator_base_.derivative_evaluations + current.derivative_evaluations;
  }
  statistics_.simulated_seconds += context_->get_time() - sim_start;
  statistics_.wall_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
}

}  // namespace armguard::systems
