#pragma once
/// @file
/// DiagramBuilder: add systems, connect outputs to inputs, export ports,
/// Build() a Diagram. Every wiring error throws std::logic_error naming the
/// systems, the ports and the sizes involved, and saying what to do.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "armguard/systems/framework/diagram.h"

namespace armguard::systems {

/// Collects systems and connections, then builds one Diagram (see the file
/// comment); Build() hands everything over and leaves the builder empty.
class DiagramBuilder {
 public:
  DiagramBuilder() = default;
  DiagramBuilder(const DiagramBuilder&) = delete;
  DiagramBuilder& operator=(const DiagramBuilder&) = delete;

  /// Takes ownership of `system`; its name must be unique in this builder
  /// (an empty name is replaced by "system<N>"). Returns the system.
  template <class S>
  S* AddSystem(std::unique_ptr<S> system) {
    S* raw = system.get();
    AddSystemImpl(std::unique_ptr<System>(std::move(system)));
    // The builder owns the system now; the pointer stays valid.
    // cppcheck-suppress returnDanglingLifetime
    return raw;
  }
  /// Constructs an S in place and names it.
  template <class S, typename... Args>
  S* AddNamedSystem(std::string name, Args&&... args) {
    auto system = std::make_unique<S>(std::forward<Args>(args)...);
    system->set_name(std::move(name));
    return AddSystem(std::move(system));
  }

  /// Feeds `destination` from `source`. Both systems must have been added;
  /// sizes must match; an input can be connected once.
  void Connect(const OutputPort& source, const InputPort& destination);
  /// Connects output port `index` of `source` to input port `index` of
  /// `destination` by name.
  void Connect(const System& source, const std::string& output, const System& destination,
               const std::string& input);

  /// Makes `input` an input port of the diagram (several subsystem inputs may
  /// share one diagram input by exporting them under the same name).
  /// Returns the diagram's input port index.
  int ExportInput(const InputPort& input, std::string name = "");
  /// Makes `output` an output port of the diagram; returns its index.
  int ExportOutput(const OutputPort& output, std::string name = "");

  /// Checks for algebraic loops (printing the loop) and builds the diagram.
  /// The builder is empty afterwards.
  std::unique_ptr<Diagram> Build(std::string name = "diagram");

 private:
  void AddSystemImpl(std::unique_ptr<System> system);
  int IndexOf(const System& system, const char* role, const std::string& port) const;
  void CheckForAlgebraicLoops() const;

  std::vector<std::unique_ptr<System>> systems_;
  std::vector<std::pair<Diagram::PortLocator, Diagram::PortLocator>> connections_;
  std::vector<std::string> exported_input_names_;
  std::vector<std::vector<Diagram::PortLocator>> exported_inputs_;
  std::vector<std::string> exported_output_names_;
  std::vector<Diagram::PortLocator> exported_outputs_;
};

}  // namespace armguard::systems
