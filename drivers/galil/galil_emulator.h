#pragma once
/// @file
/// GalilEmulator: an emulated Galil DMC-4020 on a TCP port, with an arm behind
/// it, for testing the hardware path end to end (the library behind the
/// armguard-galil-sim executable; tests run it in-process on port 0).
///
/// Network: listens on 127.0.0.1 by default (port 0 picks a free one, see
/// port()). Every client is one Ethernet handle (A..H, the first free one;
/// TH lists them with the client's address and port); like the DMC-40x0, which
/// "can have a maximum of 8 Ethernet handles open at any time" and sends a
/// 9th master "a reset packet" (DMC-40x0 user manual, Ethernet handles),
/// a client beyond handle_limit is accepted and reset at once. Each
/// command line is executed on the shared GalilControllerModel (see
/// galil_controller_model.h for the commands and reply formats) and
/// answered in order.
///
/// Behind it, the emulator is itself a diagram run by the framework's
/// Simulator at realtime rate 1.0:
///
///   +--> GalilServoAmplifier --torque--> arm plant (SimbodyArmPlant or
///   |    (servo loop, amplifiers)        AnalyticArmPlant, hard stops) --+
///   +------------------------------ state <--------------------------------+
///
/// The arm is the two-link `arm` by default, or a serial chain of up to 8
/// joints (`chain`: SimbodyChainPlant or AnalyticChainPlant), joint j on
/// axes[j]. The controller behind a chain runs the brake program generated
/// for it (chain_brake_program.h; with controller.brake_program off, the
/// motors-off watchdog of watchdog_motors_off.dmc).
///
/// with the servo tick at TM (1000 us by default; as on the controller,
/// "TM1000 actually specifies a servo update rate of 976 us", DMC-40x0
/// command reference TM, unless galil_clock is off), encoders quantised to
/// whole counts and counting from 0 at power-up, torque from the volts
/// through the true axis scaling (plus an optional amplifier bias), and the
/// joints' mechanical hard stops. The heartbeat watchdog of the model turns
/// the motors off when the host falls silent.
///
/// Fault injection, for tests of the driver's fault handling: added reply
/// latency (from the n-th command of a connection on), dropping a connection
/// after n commands, garbage instead of replies after n commands, refusing
/// every connection (nothing listens on the port).

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "armguard/drivers/galil/galil_axis_scaling.h"
#include "armguard/drivers/galil/galil_controller_model.h"
#include "armguard/drivers/galil/galil_servo_amplifier.h"
#include "armguard/multibody/arm_parameters.h"
#include "armguard/multibody/arm_plant_base.h"
#include "armguard/multibody/arm_presets.h"
#include "armguard/multibody/serial_chain.h"
#include "armguard/systems/analysis/integrator.h"

namespace armguard::drivers {

struct SharedGalilController;

/// Which plant the emulator integrates.
enum class GalilEmulatedPlant {
  kSimbody,  ///< multibody::SimbodyArmPlant (the independent "truth")
  kAnalytic  ///< multibody::AnalyticArmPlant (the closed form, faster)
};

/// The emulated controller, the arm behind it and the faults to inject.
struct GalilEmulatorOptions {
  std::string address = "127.0.0.1";       ///< where to listen
  std::uint16_t port = 0;                  ///< 0: any free port (see port())
  int handle_limit = 8;                    ///< DMC-40x0: 8 Ethernet handles
  GalilControllerModelOptions controller;  ///< the emulated controller's firmware

  // Per joint, one entry each (two by default, the paper's arm; a chain
  // needs as many as its joints): axes, amplifier_bias, stop_lower,
  // stop_upper, initial_position, initial_velocity.
  /// The true scaling, joint j on axes[j].
  std::vector<GalilAxisScaling> axes = {DefaultGalilAxes()[0], DefaultGalilAxes()[1]};
  std::vector<double> amplifier_bias = {0.0, 0.0};  ///< volts each amplifier adds
  bool galil_clock = true;  ///< servo tick = TM x 1000/1024 (976.5625 us at TM 1000)

  /// The paper's arm (horizontal plane) by default.
  multibody::ArmParameters arm = multibody::PaperArmParameters();
  /// Set: the emulated arm is this chain instead of `arm` (its payload is
  /// carried; its joint limits are replaced by the hard stops and the
  /// amplifiers' torque), and the controller runs the chain's brake program
  /// (MakeChainBrakeProgram for this chain, brake_payload, these axes and
  /// the hard stops pulled in by brake_margin; controller.brake_program
  /// off: watchdog_motors_off.dmc; brake_from_arm does not apply).
  std::optional<multibody::SerialChain> chain;
  /// Mechanical hard stops (rad), outside the guard's limits (+-2 pi / 3).
  /// Lower stops.
  std::vector<double> stop_lower = {-2.3, -2.3};
  /// Upper stops, rad (> stop_lower).
  std::vector<double> stop_upper = {2.3, 2.3};
  std::vector<double> initial_position = {0.0, 0.0};  ///< rad; the encoders read 0 here
  std::vector<double> initial_velocity = {0.0, 0.0};  ///< rad/s
  /// Each joint's holding brake, engaged while its motor is off
  /// (galil_servo_amplifier.h): its capacity, N m (empty: no brakes, as the
  /// paper's horizontal arm needs none; an arm that carries its weight
  /// falls without them).
  std::vector<double> holding_brake;
  double brake_slip_speed = 0.05;                           ///< rad/s at which a brake slips (> 0)
  GalilEmulatedPlant plant = GalilEmulatedPlant::kSimbody;  ///< which plant
  /// The plant's integrator.
  systems::IntegratorKind integrator = systems::IntegratorKind::kArkodeDormandPrince;
  /// rtol 1e-8, atol 1e-10, no step bound (every servo tick is a discrete
  /// update the integrator stops at).
  systems::IntegratorSettings integrator_settings{1e-8, 1e-10, 0.0, 1000000};
  double realtime_rate = 1.0;  ///< the Simulator's pacing (> 0)
  /// SCHED_FIFO priority of the simulation and network threads (0: normal
  /// scheduling), so that the emulated hardware keeps time on a busy machine.
  int realtime_priority = 0;

  // ---- fault injection ------------------------------------------------------
  std::chrono::microseconds reply_latency{0};  ///< added before each reply...
  long latency_after_commands = 0;             ///< ...from this many commands of a connection on
  long drop_after_commands = -1;     ///< close a connection after this many commands (-1: never)
  long garbage_after_commands = -1;  ///< garbage replies after this many commands (-1: never)...
  long garbage_replies = -1;         ///< ...this many of them (-1: every reply from then on)
  bool refuse_connections = false;   ///< nothing listens: connections are refused

  // ---- the brake program (watchdog.dmc) -------------------------------------
  /// Give the controller's brake program the constants of this arm, these
  /// axes and these hard stops (MakeGalilBrakeConstants, the stops pulled in
  /// by brake_margin), as a deployment writes them into watchdog.dmc. False:
  /// controller.brake as given.
  bool brake_from_arm = true;
  /// The payload the program's model assumes, kg (< 0: the arm's payload).
  double brake_payload = -1.0;
  double brake_margin = 0.02;  ///< rad inside the hard stops the brake aims at
  /// The arm counts as at rest when the motors go off below this speed
  /// (each joint), rad/s: the emulator's record, not the program's.
  double rest_speed = 0.02;

  /// Receives the log lines (connections, faults, watchdog trips); called
  /// from the emulator's threads, one call at a time. Empty: stdout.
  std::function<void(const std::string&)> log;
};

/// Number of joints of the emulated arm: the chain's, or 2.
int EmulatedJoints(const GalilEmulatorOptions& options);

/// Throws std::invalid_argument naming the field.
void Validate(const GalilEmulatorOptions& options);

/// The emulated controller and arm behind a TCP command port (see above).
class GalilEmulator {
 public:
  /// Validates `options` (std::invalid_argument); Start() starts it.
  explicit GalilEmulator(GalilEmulatorOptions options);
  /// Stop()s it.
  ~GalilEmulator();
  GalilEmulator(const GalilEmulator&) = delete;
  GalilEmulator& operator=(const GalilEmulator&) = delete;

  /// Builds the diagram, starts the simulation, binds the port and starts
  /// serving. Throws std::runtime_error when the port cannot be bound or the
  /// simulation cannot start.
  void Start();
  /// Closes every connection and stops; safe to call twice.
  void Stop();

  /// The port listened on (after Start(); with refuse_connections, the port
  /// that was bound and closed again, so connecting to it is refused).
  std::uint16_t port() const { return port_; }
  /// The validated options.
  const GalilEmulatorOptions& options() const { return options_; }

  // ---- observations (thread-safe) ------------------------------------------
  /// The arm's state (q1..qN v1..vN) at the latest servo tick, and that time.
  std::vector<double> arm_state(double* time = nullptr) const;
  /// The motor of joint `joint` (0-based, on its axis) is off.
  bool motor_off(int joint) const;
  /// Times the controller's watchdog turned the motors off.
  long watchdog_trips() const;
  /// Commands the controller executed (GalilControllerModel's count).
  long commands_executed() const;
  /// SH (servo on) commands the controller accepted, from any client.
  long servo_on_commands() const;
  /// Connections open now.
  int connected_clients() const { return active_clients_.load(); }
  /// Connections accepted so far (reset ones not counted).
  long accepted_clients() const { return accepted_clients_.load(); }
  /// Clients reset because every handle was in use.
  long reset_clients() const { return reset_clients_.load(); }
  /// The brakes the controller's program started (stale heartbeat or BRK=1).
  std::vector<GalilBrakeRecord> brakes() const;
  /// Every time all motors went off, with the arm's speed then.
  std::vector<GalilMotorsOffRecord> motors_off_records() const;
  /// One line for the final statistics: the motors-off events (largest
  /// speed per joint, whether the arm was at rest each time) and the
  /// brakes (started, the longest time to rest), e.g. "1 motors-off events
  /// (largest speed at motors off 0.0010,0.0004 rad/s, at rest: yes), 1 brakes
  /// started (at rest after 412.0 ms at most, 0 timed out)".
  std::string StopReport() const;
  /// Hard-stop contacts so far (the plant's collision records).
  std::vector<multibody::CollisionEvent> collisions() const;
  /// Simulated over wall time of the simulation so far.
  double achieved_realtime_rate() const;
  /// The most the simulation thread has been behind the wall clock, s
  /// (SimulatorStatistics::max_realtime_lag_seconds): a stall there holds
  /// the arm's torque as a stall of the host's loop does.
  double max_realtime_lag() const;
  /// True when the simulation thread stopped on an error (see the log).
  bool failed() const { return failed_.load(); }
  /// The model's variable `name` (e.g. the heartbeat), if defined.
  std::optional<double> variable(const std::string& name) const;

 private:
  class Server;

  void Log(const std::string& line);
  void RunSimulation();
  void DrainEvents();

  GalilEmulatorOptions options_;
  std::shared_ptr<SharedGalilController> controller_;
  std::unique_ptr<Server> server_;
  std::thread simulation_thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> started_{false};
  std::atomic<bool> failed_{false};
  std::uint16_t port_ = 0;
  std::atomic<int> active_clients_{0};
  std::atomic<long> accepted_clients_{0};
  std::atomic<long> reset_clients_{0};
  mutable std::mutex log_mutex_;
  mutable std::mutex results_mutex_;
  std::vector<multibody::CollisionEvent> collisions_;
  double achieved_realtime_rate_ = 0.0;
  double max_realtime_lag_ = 0.0;
  std::mutex ready_mutex_;
  std::condition_variable ready_;
  bool simulation_ready_ = false;
  std::string simulation_error_;
};

}  // namespace armguard::drivers
