#pragma once
/// @file
/// Context: everything about a System that changes during a simulation —
/// time, continuous and discrete state, abstract state, parameters, fixed
/// input values and records — so that the System itself stays immutable.
///
/// A Diagram's Context is a tree with one child per subsystem. The root owns
/// the storage of all continuous and discrete state, contiguously, and every
/// subsystem Context views its own segment: the Simulator hands the root's
/// continuous state to the integrator without copying it piece by piece.
///
/// Output values are cached per Context and recomputed when anything in the
/// tree has changed since (every mutable accessor bumps a shared serial).

#include <memory>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <vector>

#include <Eigen/Core>

#include "armguard/systems/framework/abstract_value.h"

namespace armguard::systems {

class System;

/// The mutable part of a System (see the file comment); made by
/// System::CreateDefaultContext(), one per simulation.
class Context {
 public:
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  ~Context();

  /// The system this Context belongs to.
  const System& get_system() const { return *system_; }
  /// True for the Context of the top-level system (the one a Simulator
  /// runs); false for a subsystem's Context inside a diagram's.
  bool is_root() const { return parent_ == nullptr; }

  // ---- time ----------------------------------------------------------------
  /// Simulated time, s (the same in every Context of the tree).
  double get_time() const { return shared_->time; }
  /// Sets the time of the whole tree (root only).
  void SetTime(double time);
  /// Sets time and the whole continuous state (root only; x has
  /// num_continuous_states() elements). Used by the Simulator.
  void SetTimeAndContinuousState(double time, const double* x);

  // ---- continuous state ------------------------------------------------------
  /// Size of this Context's continuous state (a diagram's: all of its
  /// subsystems').
  int num_continuous_states() const { return continuous_size_; }
  /// This Context's continuous state, a view of the root's storage.
  Eigen::Map<const Eigen::VectorXd> get_continuous_state() const {
    return {continuous_, continuous_size_};
  }
  /// The same, writable; marks every cached output of the tree stale.
  Eigen::Map<Eigen::VectorXd> get_mutable_continuous_state() {
    Invalidate();
    return {continuous_, continuous_size_};
  }

  // ---- discrete state --------------------------------------------------------
  /// Size of this Context's discrete state vector.
  int num_discrete_states() const { return discrete_size_; }
  /// This Context's discrete state, a view of the root's storage.
  Eigen::Map<const Eigen::VectorXd> get_discrete_state() const {
    return {discrete_, discrete_size_};
  }
  /// The same, writable; marks every cached output of the tree stale.
  Eigen::Map<Eigen::VectorXd> get_mutable_discrete_state() {
    Invalidate();
    return {discrete_, discrete_size_};
  }
  /// Offset of this Context's discrete state in the root's storage.
  int discrete_offset() const { return discrete_offset_; }

  // ---- abstract state ----------------------------------------------------------
  /// Number of abstract states (LeafSystem::DeclareAbstractState).
  int num_abstract_states() const { return static_cast<int>(abstract_.size()); }
  /// Abstract state `index` as a T; throws std::logic_error naming the
  /// stored and the asked type when it holds another type, and
  /// std::out_of_range for a bad index.
  template <typename T>
  const T& get_abstract_state(int index) const {
    return Cast<T>(abstract_, index, "abstract state").get();
  }
  /// The same, writable; marks every cached output of the tree stale.
  template <typename T>
  T& get_mutable_abstract_state(int index) {
    Invalidate();
    return Cast<T>(abstract_, index, "abstract state").get_mutable();
  }

  // ---- records -----------------------------------------------------------------
  /// Records are side outputs written by publish events (a recorder's log, a
  /// plant's list of collisions). They never feed back into the dynamics, so
  /// they are writable through a const Context and changing them does not
  /// invalidate cached outputs.
  template <typename T>
  T& get_mutable_record(int index) const {
    return Cast<T>(records_, index, "record").get_mutable();
  }
  /// Record `index` as a T (read after a run, e.g. a plant's collisions);
  /// throws like get_abstract_state().
  template <typename T>
  const T& get_record(int index) const {
    return Cast<T>(records_, index, "record").get();
  }

  // ---- parameters --------------------------------------------------------------
  /// Number of numeric parameter vectors (LeafSystem::DeclareNumericParameter).
  int num_numeric_parameters() const { return static_cast<int>(parameters_.size()); }
  /// Numeric parameter vector `index`; throws std::out_of_range for a bad
  /// index.
  const Eigen::VectorXd& get_numeric_parameter(int index) const;
  /// The same, writable (e.g. to run one System with another value); marks
  /// every cached output of the tree stale.
  Eigen::VectorXd& get_mutable_numeric_parameter(int index);

  // ---- inputs ------------------------------------------------------------------
  /// Gives input port `index` of this Context's system a fixed value. Throws
  /// when the size is wrong or the port is connected inside a diagram.
  void FixInputPort(int index, const Eigen::VectorXd& value);

  // ---- subsystems --------------------------------------------------------------
  /// Number of child Contexts: a diagram's subsystems, none for a leaf.
  int num_subcontexts() const { return static_cast<int>(children_.size()); }
  /// The Context of the diagram's subsystem `index` (prefer
  /// Diagram::GetSubsystemContext, which finds it by system).
  const Context& get_subcontext(int index) const { return *children_.at(index); }
  /// The same, writable.
  Context& get_mutable_subcontext(int index) { return *children_.at(index); }

  /// Serial number of the tree's state; changes whenever anything that an
  /// output may depend on changes.
  long serial() const { return shared_->serial; }
  /// Marks every cached output of the tree stale.
  void Invalidate() { ++shared_->serial; }

 private:
  friend class System;
  friend class LeafSystem;
  friend class Diagram;

  struct Shared {
    double time = 0.0;
    long serial = 0;
    Eigen::VectorXd continuous_storage;
    Eigen::VectorXd discrete_storage;
  };

  /// Where an input port's value comes from.
  struct InputSource {
    enum class Kind { kNone, kFixed, kOutput, kParentInput };
    Kind kind = Kind::kNone;
    Eigen::VectorXd fixed;
    const System* source_system = nullptr;  // kOutput
    const Context* source_context = nullptr;
    int index = -1;  // kOutput: the output port; kParentInput: the parent's input port
  };

  /// A cached output value.
  struct OutputCache {
    Eigen::VectorXd value;
    long serial = -1;
    bool computing = false;
  };

  explicit Context(const System* system) : system_(system) {}

  void RequireRoot(const char* what) const;
  template <typename T>
  static Value<T>& Cast(const std::vector<std::unique_ptr<AbstractValue>>& values, int index,
                        const char* what);
  [[noreturn]] static void ThrowBadCast(const char* what, int index, const std::type_info& stored,
                                        const std::type_info& asked);
  [[noreturn]] static void ThrowBadIndex(const char* what, int index, int count);

  const System* system_;
  Context* parent_ = nullptr;
  std::shared_ptr<Shared> shared_;
  double* continuous_ = nullptr;
  int continuous_size_ = 0;
  double* discrete_ = nullptr;
  int discrete_size_ = 0;
  int discrete_offset_ = 0;
  std::vector<std::unique_ptr<AbstractValue>> abstract_;
  std::vector<std::unique_ptr<AbstractValue>> records_;
  std::vector<Eigen::VectorXd> parameters_;
  std::vector<InputSource> inputs_;
  mutable std::vector<OutputCache> output_cache_;
  std::vector<std::unique_ptr<Context>> children_;
};

template <typename T>
Value<T>& Context::Cast(const std::vector<std::unique_ptr<AbstractValue>>& values, int index,
                        const char* what) {
  if (index < 0 || index >= static_cast<int>(values.size())) {
    ThrowBadIndex(what, index, static_cast<int>(values.size()));
  }
  auto* value = dynamic_cast<Value<T>*>(values[index].get());
  if (value == nullptr) ThrowBadCast(what, index, values[index]->type(), typeid(T));
  return *value;
}

}  // namespace armguard::systems
