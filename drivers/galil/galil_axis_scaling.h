#pragma once
/// @file
/// How one joint of the arm maps onto one axis of a Galil controller: encoder
/// counts per radian, the current-mode amplifier's gain (A/V) and the motor's
/// torque constant at the joint (Nm/A), the sign between them, offsets and
/// the command voltage clamp. The driver and the emulator use the same
/// struct (the emulator as the "true" hardware).
///
///   q      = position_offset + direction * counts / counts_per_radian
///   q'     = direction * counts_per_second / counts_per_radian
///   volts  = clamp(direction * tau / (amplifier_gain * torque_constant)
///                  + voltage_offset, +-voltage_limit)
///   tau    = direction * volts * amplifier_gain * torque_constant
///            (what an ideal amplifier and motor make of `volts`)

#include <array>
#include <span>
#include <vector>

namespace armguard::drivers {

/// The largest command voltage of a Galil DMC analog output (OF and TL
/// accept -9.998 to 9.998 V, resolution 0.0003 V: DMC-40x0 command
/// reference, OF and TL).
inline constexpr double kGalilMaxVolts = 9.998;

/// How one joint maps onto one controller axis: encoder counts to radians,
/// joint torque to command volts.
struct GalilAxisScaling {
  char axis = 'A';                                          ///< controller axis letter, 'A'..'H'
  double counts_per_radian = 160000.0 / 6.283185307179586;  ///< encoder counts per joint radian
  double amplifier_gain = 0.5;            ///< A/V of the current-mode amplifier, > 0
  double torque_constant = 0.5;           ///< Nm/A at the joint (motor constant x gear ratio), > 0
  int direction = 1;                      ///< +1 or -1: joint sign vs counts and volts
  double position_offset = 0.0;           ///< joint angle at encoder count 0, rad
  double voltage_offset = 0.0;            ///< volts added to every command (amplifier bias), V
  double voltage_limit = kGalilMaxVolts;  ///< |command| clamp, in (0, 9.998] V; sent as TL

  /// Nm of joint torque per command volt.
  double torque_per_volt() const { return amplifier_gain * torque_constant; }
};

/// The default scaling (the emulator's hardware, and the driver's default
/// belief): axes A and B, 160000 counts per joint revolution, 0.5 A/V
/// amplifiers, 0.55 Nm/A on joint 1 and 0.22 Nm/A on joint 2: 2.749 and
/// 1.0998 Nm at the largest command, 9.998 V, the paper's high-capacity
/// limits (2.5, 1.0 Nm) with 10 % to spare, so that the amplifier makes every
/// torque within the limits.
std::array<GalilAxisScaling, 2> DefaultGalilAxes();

/// The scaling of an arm of N joints (1 to 8) with these torque limits (N m):
/// joint j on axis 'A' + j, the encoders and amplifiers of
/// DefaultGalilAxes(), and the torque constant that makes 10 % more than
/// the limit at the largest command (9.998 V), as DefaultGalilAxes() does
/// for the paper's arm. Throws std::invalid_argument naming the joint.
std::vector<GalilAxisScaling> GalilAxesForTorques(std::span<const double> torque_limits);

/// Throws std::invalid_argument naming `field` (e.g. "axes[1]") and the
/// member, the value and what is accepted.
void Validate(const GalilAxisScaling& scaling, const char* field = "scaling");

/// Joint angle (rad) of an encoder reading.
double JointAngle(const GalilAxisScaling& scaling, double counts);
/// Joint speed (rad/s) of a velocity in counts/s.
double JointVelocity(const GalilAxisScaling& scaling, double counts_per_second);
/// Encoder position (counts, unrounded) of a joint angle.
double EncoderCounts(const GalilAxisScaling& scaling, double joint_angle);
/// Command voltage for joint torque `torque`, clamped to the voltage limit;
/// *clamped (if given) says whether the clamp acted.
double CommandVolts(const GalilAxisScaling& scaling, double torque, bool* clamped = nullptr);
/// Joint torque an ideal amplifier and motor make of `volts`.
double TorqueFromVolts(const GalilAxisScaling& scaling, double volts);

}  // namespace armguard::drivers
