#include "armguard/systems/framework/diagram.h"

#include <stdexcept>

namespace armguard::systems {

Diagram::~Diagram() = default;

const System& Diagram::GetSubsystemByName(const std::string& name) const {
  std::string names;
  for (const auto& system : systems_) {
    if (system->get_name() == name) return *system;
    names += (names.empty() ? "'" : ", '") + system->get_name() + "'";
  }
  throw std::out_of_range("diagram '" + get_name() + "' has no subsystem '" + name +
                          "'; its subsystems are " + names);
}

int Diagram::SubsystemIndex(const System& subsystem) const {
  for (int i = 0; i < num_subsystems(); ++i) {
    if (systems_[i].get() == &subsystem) return i;
  }
  return -1;
}

bool Diagram::FindPath(const System& subsystem, std::vector<int>* path) const {
  for (int i = 0; i < num_subsystems(); ++i) {
    path->push_back(i);
    if (systems_[i].get() == &subsystem) return true;
    if (const auto* nested = dynamic_cast<const Diagram*>(systems_[i].get())) {
      if (nested->FindPath(subsystem, path)) return true;
    }
    path->pop_back();
  }
  return false;
}

const Context& Diagram::GetSubsystemContext(const System& subsystem, const Context& context) const {
  ValidateContext(context);
  if (&subsystem == this) return context;
  std::vector<int> path;
  if (!FindPath(subsystem, &path)) {
    throw std::logic_error("system '" + subsystem.get_name() + "' is not a subsystem of diagram '" +
                           get_name() + "'");
  }
  const Context* current = &context;
  for (int index : path) current = &current->get_subcontext(index);
  return *current;
}

Context& Diagram::GetMutableSubsystemContext(const System& subsystem, Context* context) const {
  return const_cast<Context&>(GetSubsystemContext(subsystem, *context));
}

void Diagram::DoBuildContext(Context* context) const {
  context->children_.clear();
  for (int i = 0; i < num_subsystems(); ++i) {
    context->children_.push_back(
        MakeSubcontext(*systems_[i], context, continuous_offsets_[i], discrete_offsets_[i]));
  }
  for (const auto& [destination, source] : connections_) {
    Context::InputSource& input =
        upd_input_source(context->children_[destination.first].get(), destination.second);
    input.kind = Context::InputSource::Kind::kOutput;
    input.source_system = systems_[source.first].get();
    input.source_context = context->children_[source.first].get();
    input.index = source.second;
  }
  for (int k = 0; k < static_cast<int>(exported_inputs_.size()); ++k) {
    for (const PortLocator& destination : exported_inputs_[k]) {
      Context::InputSource& input =
          upd_input_source(context->children_[destination.first].get(), destination.second);
      input.kind = Context::InputSource::Kind::kParentInput;
      input.index = k;
    }
  }
}

void Diagram::DoSetDefaultContext(Context* context) const {
  for (int i = 0; i < num_subsystems(); ++i) {
    systems_[i]->SetDefaultContext(&context->get_mutable_subcontext(i));
  }
}

const Eigen::VectorXd& Diagram::DoEvalOutput(const Context& context, int index) const {
  const PortLocator& source = exported_outputs_[index];
  return systems_[source.first]->EvalOutput(context.get_subcontext(source.first), source.second);
}

void Diagram::DoCalcTimeDerivatives(const Context& context,
                                    Eigen::Ref<Eigen::VectorXd> derivatives) const {
  for (int i = 0; i < num_subsystems(); ++i) {
    const int size = systems_[i]->num_continuous_states();
    if (size == 0) continue;
    systems_[i]->CalcTimeDerivatives(context.get_subcontext(i),
                                     derivatives.segment(continuous_offsets_[i], size));
  }
}

bool Diagram::HasDirectFeedthrough(int input, int output) const {
  get_input_port(input);
  get_output_port(output);
  // Depth-first search backwards from the exported output through
  // feedthrough paths, looking for a subsystem input fed by `input`.
  std::vector<PortLocator> stack{exported_outputs_[output]};
  std::vector<PortLocator> visited;
  while (!stack.empty()) {
    const PortLocator out = stack.back();
    stack.pop_back();
    bool seen = false;
    for (const PortLocator& v : visited) seen = seen || v == out;
    if (seen) continue;
    visited.push_back(out);
    const System& system = *systems_[out.first];
    for (int in = 0; in < system.num_input_ports(); ++in) {
      if (!system.HasDirectFeedthrough(in, out.second)) continue;
      const PortLocator destination{out.first, in};
      for (const PortLocator& fed : exported_inputs_[input]) {
        if (fed == destination) return true;
      }
      for (const auto& [to, from] : connections_) {
        if (to == destination) stack.push_back(from);
      }
    }
  }
  return false;
}

void Diagram::CollectEvents(Context* context, EventCollection* events) const {
  ValidateContext(*context);
  for (int i = 0; i < num_subsystems(); ++i) {
    systems_[i]->CollectEvents(&context->get_mutable_subcontext(i), events);
  }
}

std::string Diagram::DescribeConnections() const {
  std::string text;
  for (int k = 0; k < static_cast<int>(exported_inputs_.size()); ++k) {
    for (const PortLocator& destination : exported_inputs_[k]) {
      text += get_input_port(k).GetFullDescription() + " -> " +
              systems_[destination.first]->get_input_port(destination.second).GetFullDescription() +
              "\n";
    }
  }
  for (const auto& [destination, source] : connections_) {
    text += systems_[source.first]->get_output_port(source.second).GetFullDescription() + " -> " +
            systems_[destination.first]->get_input_port(destination.second).GetFullDescription() +
            "\n";
  }
  for (int k = 0; k < num_output_ports(); ++k) {
    const PortLocator& source = exported_outputs_[k];
    text += systems_[source.first]->get_output_port(source.second).GetFullDescription() + " -> " +
            get_output_port(k).GetFullDescription() + "\n";
  }
  return text;
}

}  // namespace armguard::systems
