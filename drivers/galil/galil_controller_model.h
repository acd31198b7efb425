#pragma once
/// @file
/// GalilControllerModel: the command interpreter and servo-loop registers of
/// an emulated Galil DMC-40x0 controller (the "firmware" of
/// armguard-galil-sim), independent of networking and of the arm behind it.
///
/// Commands (upper case; several per line separated by ';', each answered
/// separately, the rest of a line dropped after a rejected one):
///
///   ^R^V                 identification, e.g. "DMC4020 Rev 1.2h (armguard emulator)"
///   TC1 / TC0 / TC       last error code with / without its text
///   MG op[,op...]        operands: numbers, "text", variables, TIME, _TM and
///                        _TPx _TVx _TTx _TEx _OFx _TLx _KPx _KIx _KDx _ERx _OEx _MOx
///   TP TV TT TE [axes]   position (counts), velocity (counts/s, averaged over
///                        256 samples as the real TV is, about 0.25 s at TM 1000),
///                        output (V), position error (counts)
///   KP KI KD OF TL ER OE DP  n,n  ("?" interrogates a field, an empty field
///                        keeps it; OFA=n form too)
///   TM ?                 servo period in us (TM n only to its current value)
///   SH / MO / ST [axes]  servo on / motor off / stop (no profiled motion here)
///   AB [0|1]             abort: motors with OE set go off; AB or AB0 also
///                        aborts the (watchdog) program
///   XQ #AUTO             (re)starts the watchdog program
///   TH                   the Ethernet handles: a line with the controller's
///                        IP and Ethernet address, then one per handle A..H,
///                        "IHA TCP PORT 23 TO IP ADDRESS 192,168,0,5 PORT 49328"
///                        or "IHB AVAILABLE" (the table is the emulator's,
///                        ethernet())
///   NAME=value, NAME=    variables (up to 8 characters, letter first)
///
/// Anything else is rejected with '?' and a TC1 code: 1 "Unrecognized
/// command", 4 "Operand error" (wrong syntax, axis or field count),
/// 6 "Number out of range".
///
/// Replies follow the Ethernet protocol: data + "\r\n:", ':' or '?'. Numbers
/// in MG are printed as Galil prints variables (VF 10.4, no leading zeros, a
/// space where a '+' would be, a space before a negative operand after the
/// first); interrogation commands print integers ("1234,-56") or 4 decimals
/// for volts ("0.2500,-1.0000").
///
/// The heartbeat watchdog and brake: a real deployment runs a DMC program
/// from #AUTO (drivers/galil/watchdog.dmc) that, with a motor on, brakes the
/// arm when the host's heartbeat variable (HB) has not changed for longer
/// than WDT ms, or when the host sets BRK=1: each program loop it
/// differentiates _TP over TIME, asks each joint for a deceleration against
/// its velocity that stops it before the program's target (the joint limit
/// pulled in), outputs the computed torque of the two-link model as OF, and
/// turns the motors off (MO) once both joints are at rest
/// (galil_brake_program.h has the law and its constants). This model runs
/// the same program, variable for variable and line for line, every
/// `program_loop_ms` (its WT plus the time its lines take), with Galil's
/// fixed-point variables (1/65536) at every assignment, and logs an event
/// when a brake starts, when each joint comes to rest and at MO.
///
/// For a serial chain (any number of joints) the brake program is generated
/// (chain_brake_program.h) and given as `program`: the model then runs that
/// text itself, line by line in the controller's time (dmc_program.h), and
/// logs the same events from its variables (BRKON, WDTRIP, RSj, BST). With
/// brake_program off and no `program` the model runs
/// drivers/galil/watchdog_motors_off.dmc instead, whose watchdog turns
/// every motor off (MO) when the heartbeat has not changed for WDT ms;
/// BRKON and BRK are then undefined, so the driver knows there is no brake
/// to hand a stop to (docs/drivers.md, "Stops").
///
/// Servo loop: every tick, with the motor on, the output is
///   volts = OF + (KP e + KD (e - e_prev) + KI sum(e) / 8) * 10 / 2048,
///   e = commanded - actual position (counts), clamped to +-TL,
/// an approximation of Galil's digital filter (its exact gain units are not
/// reproduced). With KP = KI = KD = 0 (torque mode) the output is OF. A motor
/// off outputs 0 V. With OE set, |TE| > ER turns the motor off.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "armguard/drivers/galil/dmc_program.h"
#include "armguard/drivers/galil/galil_brake_program.h"

namespace armguard::drivers {

/// Options of the emulated controller.
struct GalilControllerModelOptions {
  std::string model = "DMC4020";       ///< ^R^V's first word
  std::string firmware = "Rev 1.2h";   ///< the rest of ^R^V's answer
  int axes = 2;                        ///< axes A.. (1 to 8)
  double servo_period_us = 1000.0;     ///< TM (62.5 to 20000)
  bool watchdog = true;                ///< the watchdog program runs from power-up
  double watchdog_timeout_ms = 100.0;  ///< its timeout, WDT (> 0)
  /// Its timeout while a joint is near its limit (needs more than its least
  /// deceleration to stop before its target), WDTS, ms (at most WDT acts);
  /// 0: 0.3 x watchdog_timeout_ms, but at least 30 ms (three heartbeats
  /// of the driver's default 10 ms) and at most WDT: 30 ms for 100 ms, and
  /// for the hardware scenarios' 30 ms.
  double near_limit_timeout_ms = 0.0;
  std::string heartbeat_variable = "HB";  ///< the variable it watches
  std::string timeout_variable = "WDT";   ///< the variable it defines
  int max_variables = 510;                ///< DMC-40x0 variable space (VF/DM share it)
  /// The program run from #AUTO: watchdog.dmc (heartbeat watchdog and the
  /// two-link brake, with `brake`'s constants) when true,
  /// watchdog_motors_off.dmc (heartbeat watchdog, motors off) when false.
  bool brake_program = true;
  /// The brake program's constants (the #AUTO section of watchdog.dmc).
  GalilBrakeConstants brake = DefaultGalilBrakeConstants();
  /// One pass of the program's loop, ms: its WT (brake.loop_wait_ms) plus
  /// the time its lines take (an assumption of about 40 us a line; the
  /// program measures its own loop with TIME). Rounded to servo ticks.
  double program_loop_ms = 4.0;
  /// A DMC program to run from #AUTO instead of both (non-empty: a chain's
  /// brake program, MakeChainBrakeProgram()); its heartbeat and timeout
  /// variables are HB and WDT.
  std::string program;
  /// Controller time one line of `program` takes, us (the same assumption
  /// of about 40 us a line as program_loop_ms).
  double program_line_us = 40.0;
};

/// One brake of the controller's program, for the emulator's record.
struct GalilBrakeRecord {
  double start_time = 0.0;              ///< s (controller time, TIME x TM / 1024 us)
  bool requested = false;               ///< BRK=1 from the host (else a stale heartbeat)
  std::array<double, 8> start_speed{};  ///< measured joint speeds at the start, rad/s
  double rest_time = -1.0;              ///< s at MO with every joint at rest; -1 if not (yet)
  double motors_off_time = -1.0;        ///< s at the program's MO; -1 if not (yet)
  bool timed_out = false;               ///< MO after BTMX without rest
};

/// Throws std::invalid_argument naming the field.
void Validate(const GalilControllerModelOptions& options);

/// The near-limit heartbeat timeout (WDTS) the options make, ms:
/// near_limit_timeout_ms, or by default 0.3 WDT, never below 30 ms (three
/// heartbeats of 10 ms) nor above WDT.
double NearLimitTimeoutMs(const GalilControllerModelOptions& options);

/// One Ethernet handle as TH reports it.
struct GalilEthernetHandle {
  bool connected = false;             ///< in use by a master (a TCP client)
  std::uint16_t controller_port = 0;  ///< the controller's port of the connection
  std::string peer_address;           ///< the master's IPv4 address, dotted ("127.0.0.1")
  std::uint16_t peer_port = 0;        ///< the master's port
};

/// The controller's Ethernet side as TH reports it; the network code that
/// accepts and closes connections (GalilEmulator) keeps it current.
struct GalilEthernetStatus {
  std::string address = "0.0.0.0";  ///< the controller's IPv4 address, dotted
  /// Its Ethernet (MAC) address; 00-50-4C is Galil's prefix.
  std::string ethernet_address = "00-50-4C-00-00-00";
  std::array<GalilEthernetHandle, 8> handles{};  ///< A..H
};

/// TC1 code texts of the codes this model uses.
const char* GalilErrorText(int code);

/// The emulated controller of the file comment (no I/O of its own).
class GalilControllerModel {
 public:
  /// Axes A..H: the size of the per-axis arrays.
  static constexpr int kMaxAxes = 8;
  /// Samples over which TV averages (0.25 s at TM 1000, as the DMC-40x0's TV).
  static constexpr int kVelocityWindow = 256;

  /// Powered up: motors off, power-up gains, the watchdog program running
  /// if options.watchdog. Validates `options`.
  explicit GalilControllerModel(GalilControllerModelOptions options = {});

  /// Executes one command line (without its CR) and appends the reply bytes
  /// to *reply. Not thread-safe: the emulator serialises calls with
  /// ServoTick().
  void ExecuteLine(std::string_view line, std::string* reply);

  /// One servo update at controller time `time` (s) with the encoders' raw
  /// counts (before DP's offset). Returns the output volts of each axis for
  /// the coming period (0 for a motor off).
  const std::array<double, kMaxAxes>& ServoTick(double time,
                                                const std::array<long long, kMaxAxes>& raw_counts);

  /// The validated options.
  const GalilControllerModelOptions& options() const { return options_; }
  /// True when axis `axis` (0 = A) is off (MO, watchdog, OE, power-up).
  bool motor_off(int axis) const { return !axes_.at(axis).servo; }
  /// Output of axis `axis` for the current period, V (0 when off).
  double output_volts(int axis) const { return output_.at(axis); }
  /// TP of an axis (counts).
  double position(int axis) const { return axes_.at(axis).tp; }
  /// Times the watchdog found the heartbeat stale (each starts a brake).
  long watchdog_trips() const { return watchdog_trips_; }
  /// The brakes the program has started (stale heartbeat or BRK=1).
  const std::vector<GalilBrakeRecord>& brakes() const { return brakes_; }
  /// The brake program is braking now.
  bool braking() const { return braking_; }
  /// The watchdog program runs (not aborted by AB, or restarted by XQ).
  bool watchdog_running() const { return watchdog_running_; }
  /// Commands executed, rejected and empty ones included.
  long commands_executed() const { return commands_; }
  /// SH (servo on) commands accepted so far, from any handle.
  long servo_on_commands() const { return servo_on_commands_; }
  /// ServoTick() calls so far.
  long ticks() const { return ticks_; }
  /// TC1 code of the last rejected command; 0 if none was rejected.
  int last_error_code() const { return error_code_; }
  /// The value of variable `name`; empty when it is not defined.
  std::optional<double> variable(const std::string& name) const;
  /// The Ethernet handles TH lists (set by the emulator's network side).
  GalilEthernetStatus& ethernet() { return ethernet_; }
  /// The same, read only.
  const GalilEthernetStatus& ethernet() const { return ethernet_; }
  /// Notable events since the last call (watchdog trips, OE shut-offs,
  /// program aborts), oldest first, for the emulator's log.
  std::vector<std::string> TakeEvents();

 private:
  struct Axis {
    bool servo = false;                    // powered up with motors off
    double kp = 6.0, ki = 0.0, kd = 64.0;  // DMC-40x0 power-up gains
    double of = 0.0, tl = 9.998;
    double er = 16384.0, oe = 0.0;
    long long raw = 0;       // last raw encoder count
    double dp_offset = 0.0;  // TP = raw + dp_offset
    double tp = 0.0, rp = 0.0, tv = 0.0, tt = 0.0;
    double integral = 0.0, previous_error = 0.0;
    std::array<double, kVelocityWindow> history{};
    int history_count = 0, history_head = 0;
  };

  /// Executes one command; returns the error code (0 = accepted) and
  /// appends its data (without CR LF and colon) to *data, setting *has_data.
  int Execute(std::string_view command, std::string* data, bool* has_data);
  int AxisSetter(std::string_view name, std::string_view args, std::string* data, bool* has_data);
  int AxisCommand(std::string_view name, std::string_view args, std::string* data, bool* has_data);
  int Message(std::string_view args, std::string* data);
  int Assign(std::string_view name, std::string_view value);
  /// Value of an MG operand; false when it is not one.
  bool Operand(std::string_view token, double* value) const;
  /// Axis indexes named by `letters` ("" = all); false on a bad letter.
  bool ParseAxes(std::string_view letters, std::array<bool, kMaxAxes>* selected) const;
  static const double* AxisField(const Axis& axis, std::string_view name);
  static double* AxisField(Axis& axis, std::string_view name) {
    return const_cast<double*>(AxisField(static_cast<const Axis&>(axis), name));
  }
  void ResetHistory(Axis& axis);
  void Event(std::string text);
  /// The #AUTO section: the program's constants and initial variables.
  void RunAutoSection();
  /// One pass of the program's #WDOG loop (watchdog.dmc).
  void RunProgramLoop();
  /// The #BRAKE subroutine (watchdog.dmc).
  void RunBrake(double now_ticks);
  /// Runs options_.program's lines due by now, and logs what they did.
  void AdvanceProgram();
  class ProgramMachine;
  /// #AUTO and one pass of #WDOG of watchdog_motors_off.dmc.
  void RunMotorsOffAutoSection();
  void RunMotorsOffLoop();
  /// Variable `name` of the program (defined as 0 when missing).
  double& Var(const char* name);
  /// name = value, as the controller stores it (1/65536).
  void Set(const char* name, double value);

  GalilControllerModelOptions options_;
  std::array<Axis, kMaxAxes> axes_{};
  std::array<double, kMaxAxes> output_{};
  std::unordered_map<std::string, double> variables_;
  int error_code_ = 0;
  long commands_ = 0;
  long servo_on_commands_ = 0;
  long ticks_ = 0;
  double time_ = 0.0;
  bool watchdog_running_ = false;
  long watchdog_trips_ = 0;
  bool auto_pending_ = false;  // #AUTO runs at the next tick
  bool braking_ = false;
  int program_loop_ticks_ = 4;
  std::vector<GalilBrakeRecord> brakes_;
  std::optional<DmcProgram> program_;  // options_.program, parsed
  std::vector<std::string> events_;
  GalilEthernetStatus ethernet_;
};

}  // namespace armguard::drivers
