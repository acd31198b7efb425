#include "armguard/systems/framework/leaf_system.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace armguard::systems {

LeafSystem::~LeafSystem() = default;

const InputPort& LeafSystem::DeclareVectorInputPort(std::string name, int size) {
  return AddInputPort(std::move(name), size);
}

const OutputPort& LeafSystem::DeclareVectorOutputPort(std::string name, int size,
                                                      OutputCallback calc,
                                                      InputDependence depends_on) {
  if (!calc) {
    throw std::invalid_argument("output port '" + name + "' of system '" + get_name() +
                                "' needs a calculation callback");
  }
  const OutputPort& port = AddOutputPort(std::move(name), size);
  output_declarations_.push_back({std::move(calc), std::move(depends_on)});
  return port;
}

void LeafSystem::DeclareContinuousState(const Eigen::VectorXd& initial) {
  if (num_continuous_states() != 0) {
    throw std::logic_error("system '" + get_name() + "' declares continuous state twice");
  }
  continuous_initial_ = initial;
  set_num_continuous_states(static_cast<int>(initial.size()));
}

void LeafSystem::DeclareDiscreteState(const Eigen::VectorXd& initial) {
  if (has_discrete_state_) {
    throw std::logic_error("system '" + get_name() +
                           "' declares discrete state twice; declare one vector");
  }
  has_discrete_state_ = true;
  discrete_initial_ = initial;
  set_num_discrete_states(static_cast<int>(initial.size()));
}

int LeafSystem::DeclareNumericParameter(const Eigen::VectorXd& default_value) {
  parameter_defaults_.push_back(default_value);
  return static_cast<int>(parameter_defaults_.size()) - 1;
}

void LeafSystem::CheckPeriodAndOffset(const std::string& system, double period, double offset) {
  if (!(std::isfinite(period) && period > 0.0)) {
    std::ostringstream message;
    message << "system '" << system << "': event period " << period << " must be finite and > 0";
    throw std::invalid_argument(message.str());
  }
  if (!(std::isfinite(offset) && offset >= 0.0)) {
    std::ostringstream message;
    message << "system '" << system << "': event offset " << offset << " must be finite and >= 0";
    throw std::invalid_argument(message.str());
  }
}

void LeafSystem::DeclarePeriodicDiscreteUpdateEvent(double period, double offset,
                                                    DiscreteUpdateCallback update) {
  CheckPeriodAndOffset(get_name(), period, offset);
  periodic_.push_back({period, offset, EventHandler::DiscreteUpdate(std::move(update))});
}

void LeafSystem::DeclarePeriodicUnrestrictedUpdateEvent(double period, double offset,
                                                        UnrestrictedUpdateCallback update) {
  CheckPeriodAndOffset(get_name(), period, offset);
  periodic_.push_back({period, offset, EventHandler::UnrestrictedUpdate(std::move(update))});
}

void LeafSystem::DeclarePeriodicPublishEvent(double period, double offset,
                                             PublishCallback publish) {
  CheckPeriodAndOffset(get_name(), period, offset);
  periodic_.push_back({period, offset, EventHandler::Publish(std::move(publish))});
}

void LeafSystem::DeclarePerStepPublishEvent(PublishCallback publish) {
  per_step_publish_.push_back(EventHandler::Publish(std::move(publish)));
}

void LeafSystem::DeclareInitializationEvent(UnrestrictedUpdateCallback update) {
  initialization_.push_back(EventHandler::UnrestrictedUpdate(std::move(update)));
}

void LeafSystem::DeclareWitnessFunction(std::string name, WitnessDirection direction,
                                        std::function<double(const Context&)> value,
                                        EventHandler handler) {
  if (!value) {
    throw std::invalid_argument("witness function '" + name + "' of system '" + get_name() +
                                "' needs a value callback");
  }
  witnesses_.push_back({std::move(name), direction, std::move(value), std::move(handler)});
}

bool LeafSystem::HasDirectFeedthrough(int input, int output) const {
  get_input_port(input);  // validates the index
  const InputDependence& dependence =
      output_declarations_.at(get_output_port(output).get_index()).depends_on;
  if (dependence.all) return true;
  for (int i : dependence.inputs) {
    if (i == input) return true;
  }
  return false;
}

void LeafSystem::CollectEvents(Context* context, EventCollection* events) const {
  ValidateContext(*context);
  for (const EventHandler& handler : initialization_) {
    events->initialization.push_back({this, context, &handler});
  }
  for (const EventHandler& handler : per_step_publish_) {
    events->per_step_publish.push_back({this, context, &handler});
  }
  for (const PeriodicEvent& event : periodic_) {
    events->periodic.push_back({{this, context, &event.handler}, event.period, event.offset});
  }
  for (const WitnessFunction& witness : witnesses_) {
    events->witnesses.push_back({this, context, &witness});
  }
}

void LeafSystem::DoCalcTimeDerivatives(const Context&, Eigen::Ref<Eigen::VectorXd>) const {
  throw std::logic_error("system '" + get_name() +
                         "' declares continuous state but does not override "
                         "DoCalcTimeDerivatives()");
}

void LeafSystem::DoBuildContext(Context* context) const {
  context->abstract_.clear();
  for (const auto& model : abstract_models_) context->abstract_.push_back(model->Clone());
  context->records_.clear();
  for (const auto& model : record_models_) context->records_.push_back(model->Clone());
  context->parameters_ = parameter_defaults_;
}

void LeafSystem::DoSetDefaultContext(Context* context) const {
  if (num_continuous_states() > 0) context->get_mutable_continuous_state() = continuous_initial_;
  if (num_discrete_states() > 0) context->get_mutable_discrete_state() = discrete_initial_;
  context->parameters_ = parameter_defaults_;
  for (std::size_t i = 0; i < abstract_models_.size(); ++i) {
    context->abstract_[i] = abstract_models_[i]->Clone();
  }
  for (std::size_t i = 0; i < record_models_.size(); ++i) {
    context->records_[i] = record_models_[i]->Clone();
  }
}

const Eigen::VectorXd& LeafSystem::DoEvalOutput(const Context& context, int index) const {
  Context::OutputCache& cache = context.output_cache_[index];
  if (cache.serial == context.serial()) return cache.value;
  if (cache.computing) {
    throw std::logic_error("output port '" + get_output_port(index).GetFullDescription() +
                           "' depends on itself (an algebraic loop through a fixed input?)");
  }
  cache.computing = true;
  try {
    output_declarations_[index].calc(context, &cache.value);
  } catch (...) {
    cache.computing = false;
    throw;
  }
  cache.computing = false;
  if (cache.value.size() != get_output_port(index).size()) {
    throw std::logic_error("output port '" + get_output_port(index).GetFullDescription() +
                           "' computed a value of size " + std::to_string(cache.value.size()) +
                           ", the port has size " + std::to_string(get_output_port(index).size()));
  }
  cache.serial = context.serial();
  return cache.value;
}

}  // namespace armguard::systems
