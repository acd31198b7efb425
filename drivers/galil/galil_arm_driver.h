#pragma once
/// @file
/// GalilArmDriver: the arm on a Galil DMC controller, as a block with the
/// plant's ports, so that a controller diagram built for the simulated plant
/// drives the hardware unchanged.
///
///                 +----------------+
///   torque (N) -->| GalilArmDriver |--> state (2N: q1..qN v1..vN)
///      Nm         +----------------+      rad, rad/s
///
/// N joints, 1 to 8 (the DMC-40x0's axes A to H), joint j on axes[j]; the
/// two-link arm is N = 2 (the default axes A and B). Discrete state: the
/// latest measurement [q1..qN v1..vN]; the output is that state (no direct
/// feedthrough). Periodic discrete update every `period` (1 ms by default),
/// one cycle over the link:
///   1. the torque input becomes volts through each axis's scaling
///      (CommandVolts: sign, Nm/V, offset, clamp) and is written with "OF";
///   2. every `heartbeat_every` cycles the heartbeat variable is incremented;
///   3. one "MG TIME,_TPA,_TPB,_TVA,_TVB,_MOA,_MOB" (for N = 2 on A and B;
///      TIME, then _TP, _TV and _MO of each joint's axis in joint order)
///      reads the servo tick, the positions, the controller's velocities
///      and the motor-off flags;
///   4. q from the counts; q' from the positions differentiated over the
///      controller's own servo ticks (TIME), or from TV (a 0.25 s average on
///      the DMC-40x0, so lagging) when asked.
/// The measurement taken at t_k is the output over [t_k, t_k+1).
///
/// Start-up (StartUp(), run by the initialization event when not called
/// before), each step logged: connect (TCP_NODELAY); identify (^R^V); check
/// that no other client is connected (TH lists the Ethernet handles in use);
/// read the servo period (_TM); motors off (MO); zero command (OF 0,0); gains
/// to zero (KP, KI, KD) and off-on-error off (OE 0: without position control
/// the position error is meaningless); torque limits (TL = each axis's
/// voltage limit); check the controller's heartbeat watchdog program (its
/// timeout variable, WDT) and reset the heartbeat; check that the arm is at
/// rest (two position reads start_speed_interval apart on the controller's
/// clock, and TV) and, where the counts are the pose, that the encoders agree
/// with the start pose; define positions (DP, from the known initial pose);
/// read the first measurement and check it against the joint limits; servo
/// on (SH); arm the heartbeat. Shutdown(): zero command (OF 0,0), motors off
/// (MO), close.
///
/// Start-up refuses what it cannot make safe, before servo on: another
/// client on the controller (it could drive the motors during the run), an
/// arm moving faster than start_speed_limit (the guard's plan starts from a
/// state at rest, and with the motors off something else is moving it), and
/// encoders that disagree with initial_position by more than
/// start_pose_tolerance (start_pose_check). Each is a DriverFault of kind
/// kStartUp whose message says what was measured and what is accepted; the
/// motors are commanded off (OF 0, MO) and never on (no SH).
///
/// Faults the driver survives, so that the run can still stop the arm
/// under control (IEC 60204-1 category 1; docs/drivers.md): a deadline
/// fault (more than max_consecutive_deadline_misses late cycles in a row,
/// or a cycle more than max_lateness behind its schedule) when the
/// controller runs no brake program, a malformed or rejected reply, and more than max_failed_cycles
/// late replies in a row (each such cycle keeps the last measurement and the connection
/// resynchronizes). They are logged and reported by has_pending_fault();
/// the caller decides to stop, and the cycles after it use
/// stop_cycle_timeout.
///
/// Faults that end the run: a deadline fault with the brake program on the
/// controller (a host that cannot keep its period cannot keep its own
/// stop), a lost connection, more than max_failed_cycles
/// failed cycles in a row after a survived fault, a
/// torque input that is not finite, a measured state outside the joint
/// limits, a motor the controller turned off by itself (watchdog,
/// off-on-error), a controller clock that does not advance, or
/// power_off_requested(), the controller's brake program taking over
/// (BRKON: a heartbeat later than its timeout): where the link still works
/// and the controller runs the brake program (drivers/galil/watchdog.dmc),
/// the driver hands the stop to it (BRK=1) and waits until it has brought
/// the arm to rest and turned the motors off (IEC 60204-1 category 1);
/// without the program, on a power-off request and during start-up it
/// commands zero torque and motors off at once (each within
/// fault_timeout). Then it closes the link and throws DriverFault out of
/// the Simulator's AdvanceTo(). The diagram's Context, with every record
/// logged so far, stays with the caller.
///
/// Loop statistics: cycle latency (first send to last reply of a cycle,
/// median / p99 / max, 1 us histogram), deadline misses (a cycle whose I/O
/// ends after the next cycle is due on the wall clock, anchored at the first
/// cycle), lateness, achieved rate.
///
/// The cycle allocates nothing: commands are formatted into fixed buffers
/// and the connection reads into fixed buffers (faults, which throw, do).
/// The driver is single-threaded and talks to hardware: one driver per
/// controller connection, one Context (one run) per start-up.

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "armguard/drivers/galil/galil_axis_scaling.h"
#include "armguard/drivers/galil/galil_brake_program.h"
#include "armguard/systems/framework/leaf_system.h"

namespace armguard::drivers {

class GalilConnection;

/// Where the velocity outputs come from.
enum class GalilVelocitySource {
  kDifferentiatedPositions,  ///< finite differences over the controller's TIME
  kControllerTV              ///< TV (filtered by the controller)
};

/// When start-up compares the encoders' positions (read before DP) with
/// initial_position.
enum class GalilStartPoseCheck {
  /// When define_positions is off: the counts are then the only source of
  /// the pose (absolute or already homed encoders), so they must agree with
  /// the start pose. With define_positions on, DP asserts the pose and
  /// incremental encoders count from wherever the arm was at power-up, so
  /// the counts before DP say nothing and are not checked.
  kAuto,
  /// Always, DP or not: for encoders referenced earlier in this power cycle
  /// (homed, or a previous run's DP), where DP only re-asserts the pose and
  /// a disagreement means the arm is not where the scenario starts.
  kRequired,
  /// Never (the operator vouches for the pose).
  kOff
};

/// "auto", "required", "off".
const char* ToString(GalilStartPoseCheck check);

/// Relative difference allowed between a brake constant the guard assumes
/// and the controller's (4 decimals, stored as 1/65536 fixed point).
inline constexpr double kBrakeConstantTolerance = 1e-3;

/// The most joints one controller drives: its axes A to H.
inline constexpr int kGalilMaxJoints = 8;

/// How the driver reaches and drives the controller (Validate() checks it).
/// The per-joint fields (axes, initial_position, position_lower,
/// position_upper, max_speed) have one entry per joint, 1 to
/// kGalilMaxJoints of them; the defaults are the two-link arm's.
struct GalilArmDriverOptions {
  std::string host = "127.0.0.1";  ///< controller's IP address or host name
  std::uint16_t port = 23;         ///< Galil's command port
  /// Joint j on axes[j] (distinct axis letters); the scaling is the
  /// driver's belief about the hardware. Its size is the number of joints.
  std::vector<GalilAxisScaling> axes = {DefaultGalilAxes()[0], DefaultGalilAxes()[1]};
  double period = 0.001;  ///< s, > 0

  std::chrono::nanoseconds connect_timeout = std::chrono::seconds(2);  ///< TCP connect
  std::chrono::nanoseconds setup_timeout =
      std::chrono::milliseconds(500);  ///< start-up/shutdown commands
  std::chrono::nanoseconds cycle_timeout =
      std::chrono::milliseconds(10);  ///< each command of a cycle
  std::chrono::nanoseconds fault_timeout =
      std::chrono::milliseconds(200);  ///< OF 0 / MO after a fault
  /// How long a fault waits for the controller's brake program to bring the
  /// arm to rest and turn the motors off (then MO).
  std::chrono::nanoseconds controller_brake_wait = std::chrono::seconds(4);
  /// Each command of a cycle once a fault has been survived (the stop runs
  /// at whatever rate the link allows).
  std::chrono::nanoseconds stop_cycle_timeout = std::chrono::milliseconds(50);

  /// DP at start-up so that the counts read `initial_position` (the arm's
  /// known pose, e.g. after homing); off when the encoders are absolute.
  bool define_positions = true;
  std::vector<double> initial_position = {0.0, 0.0};  ///< rad, per joint

  /// A measured position outside [lower, upper] or a speed above max_speed
  /// is a fault. Lower position limits, rad (also checked at start-up).
  std::vector<double> position_lower = {-std::numeric_limits<double>::infinity(),
                                        -std::numeric_limits<double>::infinity()};
  /// Upper position limits, rad.
  std::vector<double> position_upper = {std::numeric_limits<double>::infinity(),
                                        std::numeric_limits<double>::infinity()};
  /// Largest |q'| per joint, rad/s (> 0); checked every cycle.
  std::vector<double> max_speed = {std::numeric_limits<double>::infinity(),
                                   std::numeric_limits<double>::infinity()};

  /// Where the velocity outputs come from.
  GalilVelocitySource velocity_source = GalilVelocitySource::kDifferentiatedPositions;
  /// Servo tick = _TM x this (1000/1024: "TM1000 actually specifies a servo
  /// update rate of 976 us", DMC-40x0 command reference, TM).
  double controller_tick_scale = 1000.0 / 1024.0;

  /// Controller variable the heartbeat writes (reset to 0 at start-up, 1
  /// when armed, then incremented): what the watchdog program watches.
  std::string heartbeat_variable = "HB";
  /// Controller variable holding the watchdog program's timeout, ms; the
  /// heartbeat must come at under half of it.
  std::string watchdog_timeout_variable = "WDT";
  /// Cycles between heartbeats (>= 1); sooner when cycles run late (once
  /// heartbeat_every periods have passed, and every cycle after a survived
  /// fault).
  int heartbeat_every = 10;
  bool require_watchdog = true;               ///< start-up fails without the watchdog program
  std::string expected_model_prefix = "DMC";  ///< ^R^V must start with this

  /// More late cycles in a row than this is a deadline fault (>= 1). With
  /// the controller's brake program it hands the stop to the controller;
  /// without, the driver survives it: it is reported (pending_fault()) so
  /// that the run stops the arm under control, and the cycles go on at
  /// whatever rate the link allows.
  int max_consecutive_deadline_misses = 10;
  /// A cycle that ends more than this behind its schedule is a deadline
  /// fault too, however many late cycles in a row are allowed (> 0): a loop
  /// that falls behind (a host at 600 Hz for a 1 kHz schedule) holds every
  /// command longer than the guard's plan assumes. With the default
  /// max_consecutive_deadline_misses a stall faults sooner (after about
  /// 11 ms); this bounds how far a raised one lets the schedule slip.
  std::chrono::nanoseconds max_lateness = std::chrono::milliseconds(100);
  /// Failed cycles (a reply that is malformed, rejected or late, with the
  /// link open; each keeps the last measurement and the connection
  /// resynchronizes): a malformed or rejected reply, or more than this many
  /// late ones in a row, is a fault the driver survives (pending_fault());
  /// during the stop that follows, more than this many failed cycles in a
  /// row end the run (>= 1).
  int max_failed_cycles = 5;
  /// Checked at every cycle: true demands the motors off at once (IEC
  /// 60204-1 category 0, e.g. a second interrupt). Empty: never.
  std::function<bool()> power_off_requested;

  // ---- start-up checks (refused before servo on, see the file comment) ----
  /// The arm must be at rest at start-up: |q'| of every joint at most this,
  /// rad/s (> 0), both from the positions differentiated over
  /// start_speed_interval of the controller's clock and from TV. 0.02 rad/s
  /// is twice the speed below which the hardware diagram's controlled stop
  /// calls the arm at rest (diagrams/hardware_diagram.h, stop_speed 0.01),
  /// so an arm a previous run stopped passes, and an arm drifting that fast
  /// moves 2 mrad over a 0.1 s start-up, far inside the guard's margin.
  double start_speed_limit = 0.02;
  /// Seconds between the two position reads of the speed check, in (0, 1]:
  /// one encoder count over it must be at most half of start_speed_limit
  /// (with the default encoders, 25465 counts/rad: 0.8 mrad/s per count).
  double start_speed_interval = 0.05;
  /// Refuse to start when TH lists an Ethernet handle in use other than the
  /// driver's own (matched by this end's address and port). Off for a
  /// controller that does not answer TH, or behind address translation.
  bool require_sole_client = true;
  /// The controller's brake program the guard relies on (its
  /// controller-brake condition, docs/method.md section 7). Set: start-up
  /// refuses a controller without the brake program (BRKON undefined),
  /// with a heartbeat timeout (WDT) longer than expected_watchdog_ms, or
  /// whose program's targets (QLO, QHI), decelerations (BMN, AMX) or
  /// Nm per volt (NMV) differ from these by more than
  /// kBrakeConstantTolerance (relative; the program stores 4 decimals).
  std::optional<GalilBrakeConstants> expected_brake;
  /// The longest heartbeat timeout the guard's condition allows, ms.
  double expected_watchdog_ms = 0.0;
  /// The identity (BRKID) of the brake program generated for this arm
  /// (MakeChainBrakeProgram(...).id, chain_brake_program.h). Set: start-up
  /// refuses a controller without a brake program (BRKON undefined) or
  /// whose BRKID differs (a program for another arm, other axes or other
  /// limits), so that a lost link is always the brake's category-1 stop.
  std::optional<long> expected_brake_program_id;
  /// When the encoders' positions are compared with initial_position.
  GalilStartPoseCheck start_pose_check = GalilStartPoseCheck::kAuto;
  /// Largest |q - initial_position| of the pose check, rad (> 0, at least
  /// one encoder count).
  double start_pose_tolerance = 0.01;

  /// Receives the start-up, shutdown and fault log (one line per call).
  /// Empty: std::clog.
  std::function<void(const std::string&)> log;
};

/// Throws std::invalid_argument naming the field.
void Validate(const GalilArmDriverOptions& options);

/// Why a run stopped.
enum class DriverFaultKind {
  kTimeout,         ///< a reply (or the connection) did not come in time
  kConnection,      ///< the link was lost or could not be made
  kRejected,        ///< the controller answered '?' to a command
  kProtocol,        ///< a malformed or unexpected reply
  kStartUp,         ///< the controller is not what start-up expects
  kLimits,          ///< measured state outside the joint limits
  kMotorOff,        ///< the controller turned a motor off by itself
  kDeadlines,       ///< too many late cycles in a row, or too far behind the schedule
  kInput,           ///< torque input not finite
  kPowerOff,        ///< motors off at once on request (power_off_requested)
  kControllerBrake  ///< the controller's brake program took over (a late heartbeat)
};

/// "timeout", "connection", "command rejected", "protocol", "start-up",
/// "joint limits", "motor off", "deadlines", "input", "power off",
/// "controller brake".
const char* ToString(DriverFaultKind kind);

/// The run stopped on a fault; what() says why, at what time, and whether
/// the motors were commanded off.
class DriverFault : public std::runtime_error {
 public:
  /// `message` becomes what(); `time` is NaN for a start-up fault.
  DriverFault(DriverFaultKind kind, double time, bool motors_off_confirmed,
              const std::string& message)
      : std::runtime_error(message),
        kind_(kind),
        time_(time),
        motors_off_confirmed_(motors_off_confirmed) {}
  /// What went wrong.
  DriverFaultKind kind() const { return kind_; }
  /// Simulated time of the cycle that failed (NaN during start-up).
  double time() const { return time_; }
  /// True when "OF 0,0" and "MO" were both acknowledged after the fault.
  bool motors_off_confirmed() const { return motors_off_confirmed_; }

 private:
  DriverFaultKind kind_;
  double time_;
  bool motors_off_confirmed_;
};

/// Loop statistics of a run. Latencies in microseconds.
struct GalilLoopStatistics {
  long cycles = 0;                 ///< cycles completed
  long deadline_misses = 0;        ///< cycles whose I/O ended after the next was due
  int max_consecutive_misses = 0;  ///< longest run of misses in a row
  double latency_median_us = 0.0;  ///< cycle I/O: first send to last reply
  double latency_p99_us = 0.0;     ///< its 99th percentile (1 us bins)
  double latency_max_us = 0.0;     ///< its largest
  /// Cycle start after its due wall time. The schedule is the Simulator's:
  /// its phase (cycle start - simulated time) is the earliest phase seen,
  /// since a paced Simulator is never ahead of its schedule; so a slow first
  /// cycle is late by as much as the burst that catches it up shows.
  double lateness_max_us = 0.0;
  double wall_seconds = 0.0;      ///< first to last cycle
  double achieved_rate_hz = 0.0;  ///< (cycles - 1) / wall_seconds
  long voltage_clamps = 0;        ///< cycles with a torque beyond the voltage limit
  long failed_cycles = 0;         ///< cycles whose commands failed (survived)
  long resynchronizations = 0;    ///< reply streams brought back in step
  long heartbeats = 0;            ///< heartbeat writes
  /// One line: "cycles 10000, rate 1000.0 Hz, latency median 45.1 us, ...".
  std::string Summary() const;
};

/// The driver of the file comment.
class GalilArmDriver final : public systems::LeafSystem {
 public:
  /// Validates `options` (std::invalid_argument); does not connect.
  explicit GalilArmDriver(GalilArmDriverOptions options);
  /// Shuts the controller down if a start-up succeeded and neither
  /// Shutdown() nor a fault has done it.
  ~GalilArmDriver() override;

  /// Number of joints N (options().axes.size()).
  int num_joints() const { return static_cast<int>(options_.axes.size()); }
  /// Input "torque" (N), Nm; index 0.
  const systems::InputPort& get_torque_input_port() const { return get_input_port(0); }
  /// Output "state" (2N: q1..qN v1..vN), rad and rad/s; index 0.
  const systems::OutputPort& get_state_output_port() const { return get_output_port(0); }
  /// The validated options.
  const GalilArmDriverOptions& options() const { return options_; }

  /// Connects and runs the start-up sequence (see the file comment); throws
  /// DriverFault (after commanding the motors off where it can). Called by
  /// the initialization event when not called before. The motors are on and
  /// the heartbeat armed when it returns: the run must start (the first
  /// cycles) within the controller's watchdog timeout, or the watchdog turns
  /// the motors off and the first cycle reports it.
  void StartUp() const;
  /// Zero command, motors off, close; logged. Never throws; returns false
  /// when the controller did not acknowledge both commands.
  bool Shutdown() const;
  /// StartUp() has completed (stays true after a fault or Shutdown()).
  bool started() const;

  /// A fault the driver survived with the link working (too many late
  /// cycles, failed cycles): the run should stop the arm under control and
  /// end. The first such fault is kept.
  bool has_pending_fault() const;
  /// Its kind (meaningful when has_pending_fault()).
  DriverFaultKind pending_fault_kind() const;
  /// Its message, with the simulated time it happened.
  std::string pending_fault() const;

  /// The latest measurement (q1..qN v1..vN; after StartUp(), the start-up
  /// one), e.g. to start a guard from the state the arm is in. The
  /// reference stays valid (and current) for the driver's lifetime, so that
  /// a loop can watch it without copying.
  const Eigen::VectorXd& last_measurement() const;
  /// The controller's clock at that measurement: TIME x its servo tick, s.
  double last_measurement_time() const;

  /// Statistics since start-up.
  GalilLoopStatistics statistics() const;
  /// Adds `line` to the start-up, shutdown and fault log (and its sink):
  /// also for the diagram's own steps, e.g. the stop before Shutdown().
  /// Not for the real-time path (it allocates).
  void Log(const std::string& line) const;
  /// The start-up, shutdown and fault log so far.
  std::vector<std::string> log_lines() const;
  /// What ^R^V answered at start-up.
  std::string controller_identity() const;

 private:
  struct Runtime;

  void Initialize(systems::Context* context) const;
  void Cycle(const systems::Context& context, Eigen::Ref<Eigen::VectorXd> next) const;
  void CalcState(const systems::Context& context, Eigen::VectorXd* state) const;
  /// Commands zero torque and motors off (best effort), closes, throws.
  [[noreturn]] void Fault(DriverFaultKind kind, double time, const std::string& what) const;
  /// After a fault handed to the controller's brake: polls until it has
  /// turned the motors off (true) or controller_brake_wait passed (MO).
  bool WaitForControllerBrake() const;
  /// Records a fault the driver survives (the first one is kept).
  void NotePendingFault(DriverFaultKind kind, double time, const std::string& what) const;
  /// Reads one measurement into runtime_ (positions, velocities, flags).
  void Measure(std::chrono::nanoseconds timeout) const;
  /// Start-up: refuses (Fault) when TH lists a handle other than ours.
  void CheckSoleClient(std::string* step) const;
  /// Start-up, motors off, before DP: refuses an arm that moves, and
  /// encoders that disagree with the start pose where they are the pose.
  void CheckAtRestAndPose(std::string* step) const;
  /// Start-up: refuses (Fault) a controller whose brake program is not the
  /// one expected_brake describes (see there).
  void CheckControllerBrakeProgram() const;
  /// Start-up: the controller runs the brake program expected_brake_program_id names.
  void CheckBrakeProgramId() const;
  /// Start-up: refuses (Fault, `refusal`) a controller without a brake program (BRKON).
  void RequireBrakeProgram(const std::string& refusal) const;

  GalilArmDriverOptions options_;
  std::unique_ptr<Runtime> runtime_;
};

}  // namespace armguard::drivers
