#pragma once
/// @file
/// LeafSystem: a block with its own ports, state, parameters and events,
/// declared in the subclass's constructor (Drake style):
///
///   class Damper final : public LeafSystem {
///    public:
///     Damper() {
///       DeclareVectorInputPort("velocity", 1);
///       DeclareVectorOutputPort("force", 1, &Damper::CalcForce);
///     }
///    private:
///     void CalcForce(const Context& context, Eigen::VectorXd* force) const {
///       *force = -0.5 * EvalInput(context, 0);
///     }
///   };

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "armguard/systems/framework/system.h"

namespace armguard::systems {

/// Computes an output's value into a vector already of the port's size.
using OutputCallback = std::function<void(const Context&, Eigen::VectorXd*)>;

/// The inputs an output depends on at the same instant (direct feedthrough).
/// kAllInputs (the default) is the conservative choice; outputs computed from
/// state only should say kNoInputs so that feedback loops through them are
/// not algebraic loops.
struct InputDependence {
  bool all = true;          ///< depends on every input
  std::vector<int> inputs;  ///< else: on these input indices only
};
/// The output may depend on every input at the same instant.
inline const InputDependence kAllInputs{true, {}};
/// The output depends on state, parameters and time only.
inline const InputDependence kNoInputs{false, {}};
/// The output depends on the listed inputs only.
inline InputDependence DependsOn(std::vector<int> inputs) { return {false, std::move(inputs)}; }

/// A block that declares its own ports, state and events (see the file
/// comment); subclass it and declare everything in the constructor.
class LeafSystem : public System {
 public:
  ~LeafSystem() override;

  bool HasDirectFeedthrough(int input, int output) const final;
  void CollectEvents(Context* context, EventCollection* events) const final;

  /// The periodic events declared so far, in declaration order.
  const std::vector<PeriodicEvent>& periodic_events() const { return periodic_; }
  /// The witness functions declared so far, in declaration order.
  const std::vector<WitnessFunction>& witness_functions() const { return witnesses_; }

 protected:
  /// For subclasses: declare everything in the constructor.
  LeafSystem() = default;

  // ---- ports ---------------------------------------------------------------
  /// A vector input of `size` elements called `name` (unique among the
  /// inputs); its index is the number of inputs declared before it.
  const InputPort& DeclareVectorInputPort(std::string name, int size);
  /// A vector output whose value `calc` computes into a vector of `size`;
  /// `depends_on` lists the inputs it reads at the same instant (see
  /// InputDependence).
  const OutputPort& DeclareVectorOutputPort(std::string name, int size, OutputCallback calc,
                                            InputDependence depends_on = kAllInputs);
  /// The same with a member function `void S::Calc(const Context&,
  /// Eigen::VectorXd*) const` of the subclass S.
  template <class S>
  const OutputPort& DeclareVectorOutputPort(std::string name, int size,
                                            void (S::*calc)(const Context&, Eigen::VectorXd*) const,
                                            InputDependence depends_on = kAllInputs) {
    const S* self = static_cast<const S*>(this);
    return DeclareVectorOutputPort(
        std::move(name), size,
        [self, calc](const Context& c, Eigen::VectorXd* y) { (self->*calc)(c, y); },
        std::move(depends_on));
  }

  // ---- state and parameters ------------------------------------------------
  /// Continuous state x with x(0) = initial; DoCalcTimeDerivatives gives x'.
  void DeclareContinuousState(const Eigen::VectorXd& initial);
  /// Continuous state of `size` elements, initially zero.
  void DeclareContinuousState(int size) { DeclareContinuousState(Eigen::VectorXd::Zero(size)); }
  /// One vector of discrete state, initially `initial`.
  void DeclareDiscreteState(const Eigen::VectorXd& initial);
  /// A numeric parameter vector; returns its index in the Context.
  int DeclareNumericParameter(const Eigen::VectorXd& default_value);
  /// Abstract (non-vector) state of any copyable type; returns its index.
  template <typename T>
  int DeclareAbstractState(T model_value) {
    abstract_models_.push_back(std::make_unique<Value<T>>(std::move(model_value)));
    return static_cast<int>(abstract_models_.size()) - 1;
  }
  /// A record (see Context::get_mutable_record); returns its index.
  template <typename T>
  int DeclareRecord(T model_value) {
    record_models_.push_back(std::make_unique<Value<T>>(std::move(model_value)));
    return static_cast<int>(record_models_.size()) - 1;
  }

  // ---- events --------------------------------------------------------------
  /// `update` computes the next discrete state at t = offset + k period
  /// (period > 0, offset >= 0); see DiscreteUpdateCallback.
  void DeclarePeriodicDiscreteUpdateEvent(double period, double offset,
                                          DiscreteUpdateCallback update);
  /// `update` may change any state of this system at t = offset + k period.
  void DeclarePeriodicUnrestrictedUpdateEvent(double period, double offset,
                                              UnrestrictedUpdateCallback update);
  /// `publish` reads the Context (and writes records) at t = offset + k
  /// period.
  void DeclarePeriodicPublishEvent(double period, double offset, PublishCallback publish);
  /// Published after every integrator step (and after every discrete-only
  /// time advance), and once at initialization.
  void DeclarePerStepPublishEvent(PublishCallback publish);
  /// Runs once in Simulator::Initialize(), before anything else.
  void DeclareInitializationEvent(UnrestrictedUpdateCallback update);
  /// A witness function; `handler` runs at the located crossing time.
  void DeclareWitnessFunction(std::string name, WitnessDirection direction,
                              std::function<double(const Context&)> value, EventHandler handler);

  /// DeclarePeriodicDiscreteUpdateEvent with a member function of the
  /// subclass S.
  template <class S>
  void DeclarePeriodicDiscreteUpdateEvent(double period, double offset,
                                          void (S::*update)(const Context&,
                                                            Eigen::Ref<Eigen::VectorXd>) const) {
    const S* self = static_cast<const S*>(this);
    DeclarePeriodicDiscreteUpdateEvent(
        period, offset, [self, update](const Context& c, Eigen::Ref<Eigen::VectorXd> next) {
          (self->*update)(c, next);
        });
  }
  /// DeclarePeriodicPublishEvent with a member function of the subclass S.
  template <class S>
  void DeclarePeriodicPublishEvent(double period, double offset,
                                   void (S::*publish)(const Context&) const) {
    const S* self = static_cast<const S*>(this);
    DeclarePeriodicPublishEvent(period, offset,
                                [self, publish](const Context& c) { (self->*publish)(c); });
  }
  /// DeclarePerStepPublishEvent with a member function of the subclass S.
  template <class S>
  void DeclarePerStepPublishEvent(void (S::*publish)(const Context&) const) {
    const S* self = static_cast<const S*>(this);
    DeclarePerStepPublishEvent([self, publish](const Context& c) { (self->*publish)(c); });
  }

  /// x' for the declared continuous state. Must not allocate.
  void DoCalcTimeDerivatives(const Context& context,
                             Eigen::Ref<Eigen::VectorXd> derivatives) const override;

 private:
  void DoBuildContext(Context* context) const final;
  void DoSetDefaultContext(Context* context) const final;
  const Eigen::VectorXd& DoEvalOutput(const Context& context, int index) const final;
  static void CheckPeriodAndOffset(const std::string& system, double period, double offset);

  struct OutputDeclaration {
    OutputCallback calc;
    InputDependence depends_on;
  };
  std::vector<OutputDeclaration> output_declarations_;
  Eigen::VectorXd continuous_initial_;
  Eigen::VectorXd discrete_initial_;
  bool has_discrete_state_ = false;
  std::vector<Eigen::VectorXd> parameter_defaults_;
  std::vector<std::unique_ptr<AbstractValue>> abstract_models_;
  std::vector<std::unique_ptr<AbstractValue>> record_models_;
  std::vector<PeriodicEvent> periodic_;
  std::vector<EventHandler> per_step_publish_;
  std::vector<EventHandler> initialization_;
  std::vector<WitnessFunction> witnesses_;
};

}  // namespace armguard::systems
