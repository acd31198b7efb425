#include "armguard/systems/framework/context.h"

#include <sstream>

#include "armguard/systems/framework/system.h"

namespace armguard::systems {

Context::~Context() = default;

void Context::RequireRoot(const char* what) const {
  if (!is_root()) {
    throw std::logic_error(std::string("Context::") + what + " on the context of subsystem '" +
                           system_->get_name() +
                           "': only the root context (the one the Simulator or "
                           "CreateDefaultContext() owns) sets time and the whole state");
  }
}

void Context::SetTime(double time) {
  RequireRoot("SetTime");
  shared_->time = time;
  Invalidate();
}

void Context::SetTimeAndContinuousState(double time, const double* x) {
  RequireRoot("SetTimeAndContinuousState");
  shared_->time = time;
  for (int i = 0; i < continuous_size_; ++i) continuous_[i] = x[i];
  Invalidate();
}

const Eigen::VectorXd& Context::get_numeric_parameter(int index) const {
  if (index < 0 || index >= num_numeric_parameters()) {
    ThrowBadIndex("numeric parameter", index, num_numeric_parameters());
  }
  return parameters_[index];
}

Eigen::VectorXd& Context::get_mutable_numeric_parameter(int index) {
  if (index < 0 || index >= num_numeric_parameters()) {
    ThrowBadIndex("numeric parameter", index, num_numeric_parameters());
  }
  Invalidate();
  return parameters_[index];
}

void Context::FixInputPort(int index, const Eigen::VectorXd& value) {
  const int count = static_cast<int>(inputs_.size());
  if (index < 0 || index >= count) {
    std::ostringstream message;
    message << "FixInputPort: system '" << system_->get_name() << "' has no input port " << index
            << " (it has " << count << ")";
    throw std::out_of_range(message.str());
  }
  const InputPort& port = system_->get_input_port(index);
  if (value.size() != port.size()) {
    std::ostringstream message;
    message << "FixInputPort: input port '" << port.GetFullDescription() << "' has size "
            << port.size() << " but the value has size " << value.size();
    throw std::invalid_argument(message.str());
  }
  InputSource& source = inputs_[index];
  if (source.kind == InputSource::Kind::kOutput || source.kind == InputSource::Kind::kParentInput) {
    throw std::logic_error(
        "FixInputPort: input port '" + port.GetFullDescription() +
        "' is connected inside its diagram; fix the diagram's own input instead");
  }
  source.kind = InputSource::Kind::kFixed;
  source.fixed = value;
  Invalidate();
}

void Context::ThrowBadCast(const char* what, int index, const std::type_info& stored,
                           const std::type_info& asked) {
  std::ostringstream message;
  message << what << " " << index << " holds a " << stored.name() << ", not a " << asked.name();
  throw std::logic_error(message.str());
}

void Context::ThrowBadIndex(const char* what, int index, int count) {
  std::ostringstream message;
  message << "no " << what << " " << index << " (there are " << count << ")";
  throw std::out_of_range(message.str());
}

}  // namespace armguard::systems
