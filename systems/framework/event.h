#pragma once
/// @file
/// Events: what a LeafSystem declares (periodic, per-step, initialization and
/// witness-triggered handlers), and the flat lists the Simulator schedules.
///
/// Three kinds of handler, as in Drake:
///   - publish: reads the Context, changes nothing in it except records (logs);
///   - discrete update: computes the next discrete state from the current
///     Context; all updates due at one time see the same pre-update Context
///     and are applied together;
///   - unrestricted update: may change any state of its own system.

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace armguard::systems {

class Context;
class System;

/// Which of the three kinds of handler (see the file comment) an
/// EventHandler holds.
enum class EventKind {
  kPublish,             ///< reads the Context, writes records only
  kDiscreteUpdate,      ///< computes the next discrete state
  kUnrestrictedUpdate,  ///< may change any state of its system
};

/// A publish handler: reads the Context (and may write its records).
using PublishCallback = std::function<void(const Context&)>;
/// `next` holds the system's current discrete state on entry.
using DiscreteUpdateCallback =
    std::function<void(const Context&, Eigen::Ref<Eigen::VectorXd> next)>;
/// An unrestricted update: may change any state of its system's Context.
using UnrestrictedUpdateCallback = std::function<void(Context*)>;

/// One handler of one of the three kinds.
struct EventHandler {
  EventKind kind = EventKind::kPublish;            ///< which callback is set
  PublishCallback publish;                         ///< kPublish
  DiscreteUpdateCallback discrete_update;          ///< kDiscreteUpdate
  UnrestrictedUpdateCallback unrestricted_update;  ///< kUnrestrictedUpdate

  /// A publish handler.
  static EventHandler Publish(PublishCallback callback);
  /// A discrete-update handler.
  static EventHandler DiscreteUpdate(DiscreteUpdateCallback callback);
  /// An unrestricted-update handler (e.g. a witness that resets the state).
  static EventHandler UnrestrictedUpdate(UnrestrictedUpdateCallback callback);
};

/// A handler that fires at t = offset + k * period, k = 0, 1, 2, ...
struct PeriodicEvent {
  double period = 0.0;   ///< s, > 0
  double offset = 0.0;   ///< s, >= 0: the first firing
  EventHandler handler;  ///< what runs
};

/// Which zero crossings of a witness function trigger its event.
enum class WitnessDirection {
  kPositiveToNonPositive,  ///< falling through zero
  kNegativeToNonNegative,  ///< rising through zero
  kCrossesZero             ///< either
};

/// A scalar function of the Context whose zero crossing (in the given
/// direction) is located by the integrator's root finding and triggers its
/// handler at the located time.
struct WitnessFunction {
  std::string name;                                             ///< for messages
  WitnessDirection direction = WitnessDirection::kCrossesZero;  ///< which crossings count
  std::function<double(const Context&)> value;  ///< the function whose zero is located
  EventHandler handler;                         ///< runs at the located time
};

/// An event bound to the Context of the leaf system that declared it.
struct BoundEvent {
  const System* system = nullptr;         ///< the leaf system that declared it
  Context* context = nullptr;             ///< that system's Context in the tree
  const EventHandler* handler = nullptr;  ///< the declared handler
};

/// A periodic event bound to its system's Context.
struct BoundPeriodicEvent {
  BoundEvent event;     ///< the handler and where it runs
  double period = 0.0;  ///< s
  double offset = 0.0;  ///< s
};

/// A witness function bound to its system's Context.
struct BoundWitness {
  const System* system = nullptr;            ///< the leaf system that declared it
  Context* context = nullptr;                ///< that system's Context in the tree
  const WitnessFunction* witness = nullptr;  ///< the declared witness
};

/// Every event of a (diagram) system, flattened, as the Simulator sees it.
struct EventCollection {
  std::vector<BoundEvent> initialization;    ///< run once by Simulator::Initialize()
  std::vector<BoundEvent> per_step_publish;  ///< after every step
  std::vector<BoundPeriodicEvent> periodic;  ///< at offset + k period
  std::vector<BoundWitness> witnesses;       ///< root functions of the integrator
};

}  // namespace armguard::systems
