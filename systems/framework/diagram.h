#pragma once
/// @file
/// Diagram: a System made of subsystems wired together by a DiagramBuilder.
/// A Diagram is itself a System, so diagrams nest: its exported inputs and
/// outputs are ports of subsystems, and its state is the concatenation of its
/// subsystems' states in the order they were added.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "armguard/systems/framework/system.h"

namespace armguard::systems {

class DiagramBuilder;

/// A System made of subsystems (see the file comment); built only by
/// DiagramBuilder::Build().
class Diagram final : public System {
 public:
  ~Diagram() override;

  /// Number of direct subsystems.
  int num_subsystems() const { return static_cast<int>(systems_.size()); }
  /// Direct subsystem `index`, in the order they were added.
  const System& get_subsystem(int index) const { return *systems_.at(index); }
  /// Throws listing the subsystem names when there is none called `name`.
  const System& GetSubsystemByName(const std::string& name) const;

  /// The Context of `subsystem` (a direct or nested subsystem of this
  /// diagram) inside `context` (a Context of this diagram).
  const Context& GetSubsystemContext(const System& subsystem, const Context& context) const;
  /// The same, writable (e.g. to set a plant's initial state in a
  /// Simulator's Context).
  Context& GetMutableSubsystemContext(const System& subsystem, Context* context) const;

  bool HasDirectFeedthrough(int input, int output) const override;
  void CollectEvents(Context* context, EventCollection* events) const override;

  /// One line per connection, "a.out -> b.in", for inspection and docs.
  std::string DescribeConnections() const;

 private:
  friend class DiagramBuilder;
  using PortLocator = std::pair<int, int>;  // (subsystem index, port index)

  Diagram() = default;
  void DoBuildContext(Context* context) const override;
  void DoSetDefaultContext(Context* context) const override;
  const Eigen::VectorXd& DoEvalOutput(const Context& context, int index) const override;
  void DoCalcTimeDerivatives(const Context& context,
                             Eigen::Ref<Eigen::VectorXd> derivatives) const override;
  /// Path of subsystem indices from this diagram down to `subsystem`;
  /// empty when it is not inside.
  bool FindPath(const System& subsystem, std::vector<int>* path) const;
  int SubsystemIndex(const System& subsystem) const;

  std::vector<std::unique_ptr<System>> systems_;
  std::vector<int> continuous_offsets_;
  std::vector<int> discrete_offsets_;
  /// connections_[i] = (destination input, source output).
  std::vector<std::pair<PortLocator, PortLocator>> connections_;
  /// exported_inputs_[k] = the subsystem inputs fed by diagram input k.
  std::vector<std::vector<PortLocator>> exported_inputs_;
  std::vector<PortLocator> exported_outputs_;
};

}  // namespace armguard::systems
