#pragma once
/// @file
/// System: the common interface of LeafSystem and Diagram. A System declares
/// ports, state, parameters and events; it is immutable once built, and all
/// that changes lives in a Context made by CreateDefaultContext().

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "armguard/systems/framework/context.h"
#include "armguard/systems/framework/event.h"
#include "armguard/systems/framework/port.h"

namespace armguard::systems {

/// The base of every block (see the file comment). Public methods check
/// their arguments and call the protected Do* hooks.
class System {
 public:
  System(const System&) = delete;
  System& operator=(const System&) = delete;
  virtual ~System();

  /// The name that messages and Diagram lookups use.
  const std::string& get_name() const { return name_; }
  /// Renames the system.
  void set_name(std::string name) { name_ = std::move(name); }

  // ---- ports ---------------------------------------------------------------
  /// Number of input ports.
  int num_input_ports() const { return static_cast<int>(inputs_.size()); }
  /// Number of output ports.
  int num_output_ports() const { return static_cast<int>(outputs_.size()); }
  /// Input port `index` (in declaration order); throws for a bad index.
  const InputPort& get_input_port(int index) const;
  /// Output port `index` (in declaration order); throws for a bad index.
  const OutputPort& get_output_port(int index) const;
  /// By name; throws listing the ports the system has.
  const InputPort& GetInputPort(const std::string& name) const;
  /// By name; throws listing the ports the system has.
  const OutputPort& GetOutputPort(const std::string& name) const;

  // ---- sizes ---------------------------------------------------------------
  /// Size of the continuous state (a diagram's: all of its subsystems').
  int num_continuous_states() const { return num_continuous_states_; }
  /// Size of the discrete state vector (a diagram's: all of its subsystems').
  int num_discrete_states() const { return num_discrete_states_; }

  // ---- contexts ------------------------------------------------------------
  /// A root Context with the default state, parameters and no fixed inputs.
  std::unique_ptr<Context> CreateDefaultContext() const;
  /// Resets state and parameters of `context` (of this system) to defaults.
  void SetDefaultContext(Context* context) const;

  // ---- evaluation ----------------------------------------------------------
  /// The value of input port `index` in `context`. Throws when the port is
  /// neither connected nor fixed, naming the system, the port and its size.
  const Eigen::VectorXd& EvalInput(const Context& context, int index) const;
  /// The same, for `port` (of this system).
  const Eigen::VectorXd& EvalInput(const Context& context, const InputPort& port) const {
    return EvalInput(context, port.get_index());
  }
  /// The (cached) value of output port `index` in `context`.
  const Eigen::VectorXd& EvalOutput(const Context& context, int index) const;
  /// The same, for `port` (of this system).
  const Eigen::VectorXd& EvalOutput(const Context& context, const OutputPort& port) const {
    return EvalOutput(context, port.get_index());
  }
  /// Time derivatives of the continuous state (all of them, for a Diagram).
  void CalcTimeDerivatives(const Context& context, Eigen::Ref<Eigen::VectorXd> derivatives) const;

  /// True when output `output` may depend on input `input` at the same time
  /// (used to find algebraic loops when diagrams are built).
  virtual bool HasDirectFeedthrough(int input, int output) const = 0;

  /// Appends every event of this system (and its subsystems) bound to the
  /// matching Context in the tree rooted at `context`.
  virtual void CollectEvents(Context* context, EventCollection* events) const = 0;

  /// Throws std::logic_error unless `context` was made by this system.
  void ValidateContext(const Context& context) const;

 protected:
  System() = default;

  /// For subclasses: add ports, record state sizes.
  const InputPort& AddInputPort(std::string name, int size);
  /// Adds an output port (its value comes from DoEvalOutput).
  const OutputPort& AddOutputPort(std::string name, int size);
  /// Records the size of the continuous state the subclass declares.
  void set_num_continuous_states(int n) { num_continuous_states_ = n; }
  /// Records the size of the discrete state the subclass declares.
  void set_num_discrete_states(int n) { num_discrete_states_ = n; }

  /// Fills in the parts of `context` (already sized) that this system owns
  /// and, for a diagram, creates and wires the subcontexts.
  virtual void DoBuildContext(Context* context) const = 0;
  /// Writes default state and parameters into `context`.
  virtual void DoSetDefaultContext(Context* context) const = 0;
  /// The value of output `index`: a LeafSystem computes and caches it, a
  /// Diagram forwards to the subsystem that produces it.
  virtual const Eigen::VectorXd& DoEvalOutput(const Context& context, int index) const = 0;
  /// x' of the continuous state in `context` (called by
  /// CalcTimeDerivatives, which checks the sizes).
  virtual void DoCalcTimeDerivatives(const Context& context,
                                     Eigen::Ref<Eigen::VectorXd> derivatives) const = 0;

  /// Lets subclasses (Diagram) set up subcontexts that view the parent's
  /// storage.
  static std::unique_ptr<Context> MakeSubcontext(const System& system, Context* parent,
                                                 int continuous_offset, int discrete_offset);
  /// Where input `index` of `context` takes its value from (for Diagram's
  /// wiring).
  static Context::InputSource& upd_input_source(Context* context, int index) {
    return context->inputs_.at(index);
  }

 private:
  void InitializeContext(Context* context) const;

  std::string name_;
  std::vector<std::unique_ptr<InputPort>> inputs_;
  std::vector<std::unique_ptr<OutputPort>> outputs_;
  int num_continuous_states_ = 0;
  int num_discrete_states_ = 0;
};

}  // namespace armguard::systems
