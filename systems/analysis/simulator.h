#pragma once
/// @file
/// Simulator: advances a System's Context through time. It owns event
/// scheduling; the integrator only integrates "no further than" the next
/// event.
///
/// One step from time t:
///   1. unrestricted, then discrete updates due at t (all discrete updates see
///      the same pre-update Context, then are applied together); after any
///      update the integrator is re-initialized;
///   2. integrate to the next event time (or the end time) — one integrator
///      step at a time; per-step publish events run after each, and witness
///      crossings located by the integrator's root finding run their handlers
///      at the located time;
///   3. publish events due at the time reached.
/// Periodic events fire at exactly offset + k * period (computed, never
/// accumulated, so there is no drift). Updates due exactly at the end time of
/// AdvanceTo() run at the start of the next AdvanceTo(); publishes run before
/// it returns. A system without continuous state runs without an integrator.
///
/// Witness crossings are located by SUNDIALS' root finding to within about
/// 100 * machine epsilon * (|t| + |h|) in time, and the state there is the
/// integrator's interpolant (accurate to the integration tolerance).
///
/// Checks between steps (set_check_interval()): the integrator's root
/// finding compares the witness functions' signs at step ends only, so a
/// witness that crosses and crosses back within one step is missed, and
/// per-step publishes see only step ends. With a check interval h, the
/// Simulator also evaluates both on the integrator's interpolant inside
/// each step, at most h after the last check: per-step publishes then run
/// at least every h of simulated time, and a witness crossing whose
/// excursion lasts longer than h is found. One found that way is located by
/// bisection on the interpolant (to the same tolerance), the step is cut
/// there (the integrator restarts from the crossing), and its handler runs
/// as for any crossing. This bounds the gap between checks without bounding
/// the integrator's steps (IntegratorSettings::max_step).

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "armguard/systems/analysis/integrator.h"
#include "armguard/systems/framework/context.h"
#include "armguard/systems/framework/system.h"

namespace armguard::systems {

/// Counters of a simulation, cumulative since Initialize().
struct SimulatorStatistics {
  long steps = 0;                         ///< integrator steps (or discrete time advances)
  long derivative_evaluations = 0;        ///< from the integrator
  long discrete_updates = 0;              ///< discrete-update events handled
  long unrestricted_updates = 0;          ///< unrestricted-update events handled
  long publishes = 0;                     ///< publish events handled (all triggers)
  long witness_events = 0;                ///< witness crossings handled
  long integrator_reinitializations = 0;  ///< restarts after updates and state changes
  double wall_seconds = 0.0;              ///< inside AdvanceTo()
  double simulated_seconds = 0.0;         ///< time advanced by AdvanceTo()
  /// Paced runs (target realtime rate > 0): the most the simulation was
  /// behind its wall-clock schedule at the end of a step, s. A stall of the
  /// simulating thread shows here; the run then catches up, as physical
  /// time would. 0 when not paced.
  double max_realtime_lag_seconds = 0.0;
  /// simulated / wall time (the rate actually achieved).
  double achieved_realtime_rate() const {
    return wall_seconds > 0 ? simulated_seconds / wall_seconds : 0.0;
  }
};

/// Runs a System through time (see the file comment).
class Simulator {
 public:
  /// Simulates `system` (not owned; must outlive the Simulator) from
  /// `context`, or from a default Context when none is given.
  explicit Simulator(const System& system, std::unique_ptr<Context> context = nullptr);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Chooses the integrator (before Initialize(); default CVODE BDF).
  /// Throws std::invalid_argument for invalid settings, among them an
  /// atol_per_state whose size is not the system's number of continuous
  /// states (see IntegratorSettings).
  void set_integrator(IntegratorKind kind, const IntegratorSettings& settings);
  /// The integrator set_integrator() chose.
  IntegratorKind integrator_kind() const { return integrator_kind_; }
  /// 0 (default) runs as fast as possible; 1.0 paces simulated time to the
  /// wall clock (never ahead of it); r paces at r times the wall clock.
  /// The schedule is anchored at the first paced AdvanceTo() after this call
  /// (or after Initialize()) and kept across AdvanceTo() calls, so a run
  /// advanced in many short calls (a hardware loop checked between periods)
  /// keeps the same clock as one long call, and time spent between calls is
  /// caught up. Call it again to re-anchor after a deliberate pause.
  void set_target_realtime_rate(double rate);
  /// The longest gap, s of simulated time, between per-step publishes and
  /// between evaluations of the witness functions (file comment); 0 (the
  /// default) checks at step ends only. Finite and >= 0, else throws
  /// std::invalid_argument.
  void set_check_interval(double interval);

  /// Runs initialization events, then publishes of per-step events and
  /// periodic publishes due at the start time. Called by AdvanceTo() if
  /// needed.
  void Initialize();
  /// Advances to `time` (>= current time), or less far when the monitor
  /// asks to stop (set_monitor()).
  void AdvanceTo(double time);
  /// `keep_going` is called after every step (after its per-step and
  /// periodic publishes, so what the step logs is logged); when it returns
  /// false, AdvanceTo() returns at that step's time, with the Context as the
  /// step left it, and stopped_by_monitor() is true until the next
  /// AdvanceTo(). As Drake's Simulator::set_monitor: a run cut short on
  /// request (a Ctrl-C) ends at a step like any other. Empty: no monitor.
  void set_monitor(std::function<bool(const Context&)> keep_going);
  /// The last AdvanceTo() returned early because the monitor said so.
  bool stopped_by_monitor() const { return stopped_by_monitor_; }

  /// The Context being simulated (the root of the system's tree).
  const Context& get_context() const { return *context_; }
  /// Changing the state between AdvanceTo() calls is allowed; the integrator
  /// is re-initialized before continuing.
  Context& get_mutable_context();
  /// The System being simulated.
  const System& get_system() const { return system_; }
  /// Counters since Initialize().
  const SimulatorStatistics& get_statistics() const { return statistics_; }

 private:
  class SystemOde;

  void HandleUpdatesAt(double time);
  void HandlePublishesAt(double time);
  void HandlePerStepPublishes();
  /// Runs the handlers of the witnesses flagged in root_flags_.
  void HandleWitnesses();
  /// The checks inside the step the integrator just took to `step_end`
  /// (file comment); true when it cut the step at a witness crossing (the
  /// Context then stands there, the handlers have run and the integrator
  /// must restart).
  bool CheckInsideStep(double step_end);
  /// Locates the first crossing in (t_before, t_after] on the interpolant,
  /// moves the Context there, flags the witnesses that crossed and runs
  /// their handlers.
  void CutStepAtCrossing(double t_before, double t_after);
  /// Moves the Context to the integrator's interpolant at t (inside the
  /// last step) and evaluates the witnesses there into witness_probe_.
  void ProbeAt(double t);
  /// The witness values at the Context's time and state into `g`.
  void EvaluateWitnesses(std::vector<double>* g) const;
  /// True if a witness crosses, in its direction, between the values
  /// `before` and `after`; flags[i] (when not null) is then +1 / -1 for
  /// those that rise / fall, 0 for the others.
  bool FlagCrossings(const std::vector<double>& before, const std::vector<double>& after,
                     int* flags) const;
  /// The per-step publishes, and the Context's time as the last check.
  /// HandlePerStepPublishes() also takes the witness values the next check
  /// compares with.
  void RunPerStepPublishes();
  double NextEventTime() const;
  bool IsDue(std::size_t periodic_index, double time) const;
  double EventTime(std::size_t periodic_index) const;
  void ReinitializeIntegrator();
  void PaceToWallClock();
  /// Adds one AdvanceTo() call's simulated and wall time and the
  /// integrator's evaluations to the statistics.
  void CountAdvance(double sim_start, std::chrono::steady_clock::time_point wall_start);

  const System& system_;
  std::unique_ptr<Context> context_;
  IntegratorKind integrator_kind_ = IntegratorKind::kCvodeBdf;
  IntegratorSettings integrator_settings_;
  std::unique_ptr<Integrator> integrator_;
  std::unique_ptr<SystemOde> ode_;
  double target_realtime_rate_ = 0.0;
  /// The pacing schedule: simulated time pace_sim_origin_ is due at wall
  /// time pace_wall_origin_ (set by the first paced AdvanceTo()).
  bool pace_anchored_ = false;
  std::chrono::steady_clock::time_point pace_wall_origin_;
  double pace_sim_origin_ = 0.0;
  bool initialized_ = false;
  bool needs_reinitialization_ = false;
  std::function<bool(const Context&)> monitor_;
  bool stopped_by_monitor_ = false;

  EventCollection events_;
  std::vector<long> periodic_counts_;  ///< k of each periodic event's next firing
  Eigen::VectorXd discrete_scratch_;
  Eigen::VectorXd continuous_scratch_;
  std::vector<int> root_flags_;
  double check_interval_ = 0.0;          ///< set_check_interval(); 0: step ends only
  double last_check_time_ = 0.0;         ///< of the last per-step publishes
  Eigen::VectorXd dense_state_;          ///< the interpolated state at a check
  std::vector<double> witness_checked_;  ///< witness values at the last check
  std::vector<double> witness_probe_;    ///< ... at the check being made
  SimulatorStatistics statistics_;
  IntegratorStatistics integrator_base_;  ///< counters of replaced integrators
};

}  // namespace armguard::systems
