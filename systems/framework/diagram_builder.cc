#include "armguard/systems/framework/diagram_builder.h"

#include <functional>
#include <stdexcept>

namespace armguard::systems {

namespace {

std::string SizeText(const PortBase& port) {
  // Appended piece by piece: GCC 12's -Wrestrict misfires on a chain of "+".
  std::string text = "'";
  text.append(port.GetFullDescription()).append("' (size ");
  text.append(std::to_string(port.size())).append(")");
  return text;
}

}  // namespace

void DiagramBuilder::AddSystemImpl(std::unique_ptr<System> system) {
  if (!system) throw std::invalid_argument("DiagramBuilder::AddSystem: null system");
  if (system->get_name().empty()) {
    system->set_name("system" + std::to_string(systems_.size()));
  }
  for (const auto& existing : systems_) {
    if (existing.get() == system.get()) {
      throw std::logic_error("system '" + system->get_name() + "' was added twice");
    }
    if (existing->get_name() == system->get_name()) {
      throw std::logic_error("a system named '" + system->get_name() +
                             "' is already in this diagram; system names must be unique "
                             "(call set_name() before adding)");
    }
  }
  systems_.push_back(std::move(system));
}

int DiagramBuilder::IndexOf(const System& system, const char* role, const std::string& port) const {
  for (int i = 0; i < static_cast<int>(systems_.size()); ++i) {
    if (systems_[i].get() == &system) return i;
  }
  throw std::logic_error(std::string(role) + " port '" + port + "' belongs to system '" +
                         system.get_name() +
                         "', which was not added to this DiagramBuilder: add it with "
                         "AddSystem() first");
}

void DiagramBuilder::Connect(const OutputPort& source, const InputPort& destination) {
  const int from = IndexOf(source.get_system(), "output", source.GetFullDescription());
  const int to = IndexOf(destination.get_system(), "input", destination.GetFullDescription());
  if (source.size() != destination.size()) {
    throw std::logic_error("cannot connect output " + SizeText(source) + " to input " +
                           SizeText(destination) + ": the sizes differ");
  }
  const Diagram::PortLocator input{to, destination.get_index()};
  for (const auto& [connected, origin] : connections_) {
    if (connected == input) {
      const auto& other = systems_[origin.first]->get_output_port(origin.second);
      throw std::logic_error("input " + SizeText(destination) + " is already connected to '" +
                             other.GetFullDescription() + "'; an input has one source");
    }
  }
  for (std::size_t k = 0; k < exported_inputs_.size(); ++k) {
    for (const auto& exported : exported_inputs_[k]) {
      if (exported == input) {
        throw std::logic_error("input " + SizeText(destination) +
                               " is already exported as diagram input '" +
                               exported_input_names_[k] + "'; an input has one source");
      }
    }
  }
  connections_.push_back({input, {from, source.get_index()}});
}

void DiagramBuilder::Connect(const System& source, const std::string& output,
                             const System& destination, const std::string& input) {
  Connect(source.GetOutputPort(output), destination.GetInputPort(input));
}

int DiagramBuilder::ExportInput(const InputPort& input, std::string name) {
  const int to = IndexOf(input.get_system(), "input", input.GetFullDescription());
  if (name.empty()) name = input.get_name();
  const Diagram::PortLocator locator{to, input.get_index()};
  for (const auto& [connected, origin] : connections_) {
    if (connected == locator) {
      throw std::logic_error("input " + SizeText(input) +
                             " is already connected; it cannot also be exported");
    }
  }
  for (std::size_t k = 0; k < exported_inputs_.size(); ++k) {
    for (const auto& exported : exported_inputs_[k]) {
      if (exported == locator) {
        throw std::logic_error("input " + SizeText(input) + " is already exported as '" +
                               exported_input_names_[k] + "'");
      }
    }
    if (exported_input_names_[k] == name) {
      // Fan-out: one diagram input feeding several subsystem inputs.
      const auto& first = exported_inputs_[k].front();
      const InputPort& other = systems_[first.first]->get_input_port(first.second);
      if (other.size() != input.size()) {
        throw std::logic_error("diagram input '" + name + "' already feeds " + SizeText(other) +
                               "; it cannot also feed " + SizeText(input));
      }
      exported_inputs_[k].push_back(locator);
      return static_cast<int>(k);
    }
  }
  exported_input_names_.push_back(std::move(name));
  exported_inputs_.push_back({locator});
  return static_cast<int>(exported_inputs_.size()) - 1;
}

int DiagramBuilder::ExportOutput(const OutputPort& output, std::string name) {
  const int from = IndexOf(output.get_system(), "output", output.GetFullDescription());
  if (name.empty()) name = output.get_name();
  for (const auto& existing : exported_output_names_) {
    if (existing == name) {
      throw std::logic_error("the diagram already has an output named '" + name +
                             "'; give ExportOutput() another name");
    }
  }
  exported_output_names_.push_back(std::move(name));
  exported_outputs_.push_back({from, output.get_index()});
  return static_cast<int>(exported_outputs_.size()) - 1;
}

void DiagramBuilder::CheckForAlgebraicLoops() const {
  // Nodes are output ports; an edge a -> b means output b depends on output a
  // at the same instant (a feeds an input of b's system with feedthrough to b).
  using Node = Diagram::PortLocator;
  std::vector<std::vector<int>> state(systems_.size());  // 0 new, 1 on stack, 2 done
  for (std::size_t i = 0; i < systems_.size(); ++i)
    state[i].assign(systems_[i]->num_output_ports(), 0);
  std::vector<std::pair<Node, int>> path;  // (output, input of the next system used)

  auto describe_loop = [&](const Node& repeated) {
    std::string text;
    bool in_loop = false;
    for (const auto& [node, input] : path) {
      if (node == repeated) in_loop = true;
      if (!in_loop) continue;
      text += systems_[node.first]->get_output_port(node.second).GetFullDescription() + " -> ";
      (void)input;
    }
    return text + systems_[repeated.first]->get_output_port(repeated.second).GetFullDescription();
  };

  std::function<void(const Node&)> visit = [&](const Node& node) {
    state[node.first][node.second] = 1;
    path.push_back({node, -1});
    for (const auto& [destination, source] : connections_) {
      if (source != node) continue;
      const System& next = *systems_[destination.first];
      for (int out = 0; out < next.num_output_ports(); ++out) {
        if (!next.HasDirectFeedthrough(destination.second, out)) continue;
        const Node successor{destination.first, out};
        const int mark = state[successor.first][successor.second];
        if (mark == 1) {
          throw std::logic_error("algebraic loop: " + describe_loop(successor) +
                                 " (each output depends on the next at the same instant; "
                                 "break the loop with a state, e.g. a zero-order hold, or "
                                 "declare outputs that do not use their inputs as kNoInputs)");
        }
        if (mark == 0) visit(successor);
      }
    }
    path.pop_back();
    state[node.first][node.second] = 2;
  };
  for (std::size_t i = 0; i < systems_.size(); ++i) {
    for (int out = 0; out < systems_[i]->num_output_ports(); ++out) {
      if (state[i][out] == 0) visit({static_cast<int>(i), out});
    }
  }
}

std::unique_ptr<Diagram> DiagramBuilder::Build(std::string name) {
  CheckForAlgebraicLoops();
  std::unique_ptr<Diagram> diagram(new Diagram());
  diagram->set_name(std::move(name));
  int continuous = 0;
  int discrete = 0;
  for (const auto& system : systems_) {
    diagram->continuous_offsets_.push_back(continuous);
    diagram->discrete_offsets_.push_back(discrete);
    continuous += system->num_continuous_states();
    discrete += system->num_discrete_states();
  }
  diagram->set_num_continuous_states(continuous);
  diagram->set_num_discrete_states(discrete);
  for (std::size_t k = 0; k < exported_inputs_.size(); ++k) {
    const auto& first = exported_inputs_[k].front();
    diagram->AddInputPort(exported_input_names_[k],
                          systems_[first.first]->get_input_port(first.second).size());
  }
  for (std::size_t k = 0; k < exported_outputs_.size(); ++k) {
    const auto& source = exported_outputs_[k];
    diagram->AddOutputPort(exported_output_names_[k],
                           systems_[source.first]->get_output_port(source.second).size());
  }
  diagram->systems_ = std::move(systems_);
  diagram->connections_ = std::move(connections_);
  diagram->exported_inputs_ = std::move(exported_inputs_);
  diagram->exported_outputs_ = std::move(exported_outputs_);
  systems_.clear();
  connections_.clear();
  exported_inputs_.clear();
  exported_outputs_.clear();
  exported_input_names_.clear();
  exported_output_names_.clear();
  return diagram;
}

}  // namespace armguard::systems
