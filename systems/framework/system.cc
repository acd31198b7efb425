#include "armguard/systems/framework/system.h"

#include <sstream>
#include <stdexcept>

namespace armguard::systems {

std::string PortBase::GetFullDescription() const { return system_->get_name() + "." + name_; }

System::~System() = default;

namespace {

template <class Port>
std::string ListPortNames(const std::vector<std::unique_ptr<Port>>& ports) {
  std::string names;
  for (const auto& port : ports) {
    if (!names.empty()) names += ", ";
    names += "'" + port->get_name() + "' (" + std::to_string(port->size()) + ")";
  }
  return names.empty() ? "none" : names;
}

}  // namespace

const InputPort& System::get_input_port(int index) const {
  if (index < 0 || index >= num_input_ports()) {
    throw std::out_of_range("system '" + name_ + "' has no input port " + std::to_string(index) +
                            "; its input ports are " + ListPortNames(inputs_));
  }
  return *inputs_[index];
}

const OutputPort& System::get_output_port(int index) const {
  if (index < 0 || index >= num_output_ports()) {
    throw std::out_of_range("system '" + name_ + "' has no output port " + std::to_string(index) +
                            "; its output ports are " + ListPortNames(outputs_));
  }
  return *outputs_[index];
}

const InputPort& System::GetInputPort(const std::string& name) const {
  for (const auto& port : inputs_) {
    if (port->get_name() == name) return *port;
  }
  throw std::out_of_range("system '" + name_ + "' has no input port '" + name +
                          "'; its input ports are " + ListPortNames(inputs_));
}

const OutputPort& System::GetOutputPort(const std::string& name) const {
  for (const auto& port : outputs_) {
    if (port->get_name() == name) return *port;
  }
  throw std::out_of_range("system '" + name_ + "' has no output port '" + name +
                          "'; its output ports are " + ListPortNames(outputs_));
}

const InputPort& System::AddInputPort(std::string name, int size) {
  if (size < 0) {
    throw std::invalid_argument("input port '" + name + "' of system '" + name_ + "': size " +
                                std::to_string(size) + " must be >= 0");
  }
  for (const auto& port : inputs_) {
    if (port->get_name() == name) {
      throw std::logic_error("system '" + name_ + "' already has an input port '" + name + "'");
    }
  }
  inputs_.push_back(std::make_unique<InputPort>(this, num_input_ports(), std::move(name), size));
  return *inputs_.back();
}

const OutputPort& System::AddOutputPort(std::string name, int size) {
  if (size < 0) {
    throw std::invalid_argument("output port '" + name + "' of system '" + name_ + "': size " +
                                std::to_string(size) + " must be >= 0");
  }
  for (const auto& port : outputs_) {
    if (port->get_name() == name) {
      throw std::logic_error("system '" + name_ + "' already has an output port '" + name + "'");
    }
  }
  outputs_.push_back(std::make_unique<OutputPort>(this, num_output_ports(), std::move(name), size));
  return *outputs_.back();
}

std::unique_ptr<Context> System::CreateDefaultContext() const {
  std::unique_ptr<Context> context(new Context(this));
  context->shared_ = std::make_shared<Context::Shared>();
  context->shared_->continuous_storage = Eigen::VectorXd::Zero(num_continuous_states_);
  context->shared_->discrete_storage = Eigen::VectorXd::Zero(num_discrete_states_);
  context->continuous_ = context->shared_->continuous_storage.data();
  context->continuous_size_ = num_continuous_states_;
  context->discrete_ = context->shared_->discrete_storage.data();
  context->discrete_size_ = num_discrete_states_;
  InitializeContext(context.get());
  SetDefaultContext(context.get());
  return context;
}

std::unique_ptr<Context> System::MakeSubcontext(const System& system, Context* parent,
                                                int continuous_offset, int discrete_offset) {
  std::unique_ptr<Context> context(new Context(&system));
  context->parent_ = parent;
  context->shared_ = parent->shared_;
  context->continuous_ = parent->continuous_ + continuous_offset;
  context->continuous_size_ = system.num_continuous_states();
  context->discrete_ = parent->discrete_ + discrete_offset;
  context->discrete_size_ = system.num_discrete_states();
  context->discrete_offset_ = parent->discrete_offset_ + discrete_offset;
  system.InitializeContext(context.get());
  return context;
}

void System::InitializeContext(Context* context) const {
  context->inputs_.assign(num_input_ports(), Context::InputSource{});
  context->output_cache_.resize(num_output_ports());
  for (int i = 0; i < num_output_ports(); ++i) {
    context->output_cache_[i].value = Eigen::VectorXd::Zero(outputs_[i]->size());
  }
  DoBuildContext(context);
}

void System::SetDefaultContext(Context* context) const {
  ValidateContext(*context);
  DoSetDefaultContext(context);
  context->Invalidate();
}

void System::ValidateContext(const Context& context) const {
  if (&context.get_system() != this) {
    throw std::logic_error("a context of system '" + context.get_system().get_name() +
                           "' was passed to system '" + name_ +
                           "'; use Diagram::GetSubsystemContext() to get a subsystem's context");
  }
}

const Eigen::VectorXd& System::EvalInput(const Context& context, int index) const {
  ValidateContext(context);
  const InputPort& port = get_input_port(index);
  const Context::InputSource& source = context.inputs_[index];
  switch (source.kind) {
    case Context::InputSource::Kind::kFixed:
      return source.fixed;
    case Context::InputSource::Kind::kOutput:
      return source.source_system->EvalOutput(*source.source_context, source.index);
    case Context::InputSource::Kind::kParentInput: {
      const Context& parent = *context.parent_;
      const Context::InputSource& up = parent.inputs_[source.index];
      if (up.kind == Context::InputSource::Kind::kNone) {
        const InputPort& exported = parent.get_system().get_input_port(source.index);
        throw std::logic_error("input port '" + port.GetFullDescription() + "' (size " +
                               std::to_string(port.size()) + ") is exported as '" +
                               exported.GetFullDescription() +
                               "', which is not connected: connect it in the enclosing "
                               "diagram or fix a value with Context::FixInputPort");
      }
      return parent.get_system().EvalInput(parent, source.index);
    }
    case Context::InputSource::Kind::kNone:
      break;
  }
  throw std::logic_error("input port '" + port.GetFullDescription() + "' (size " +
                         std::to_string(port.size()) +
                         ") is not connected: connect it with DiagramBuilder::Connect, "
                         "export it with DiagramBuilder::ExportInput, or fix a value with "
                         "Context::FixInputPort");
}

const Eigen::VectorXd& System::EvalOutput(const Context& context, int index) const {
  ValidateContext(context);
  if (index < 0 || index >= num_output_ports()) get_output_port(index);  // throws
  return DoEvalOutput(context, index);
}

void System::CalcTimeDerivatives(const Context& context,
                                 Eigen::Ref<Eigen::VectorXd> derivatives) const {
  ValidateContext(context);
  if (derivatives.size() != num_continuous_states_) {
    throw std::invalid_argument("CalcTimeDerivatives on system '" + name_ +
                                "': derivative vector has size " +
                                std::to_string(derivatives.size()) + ", the system has " +
                                std::to_string(num_continuous_states_) + " continuous states");
  }
  if (num_continuous_states_ == 0) return;
  DoCalcTimeDerivatives(context, derivatives);
}

}  // namespace armguard::systems
