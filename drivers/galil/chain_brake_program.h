#pragma once
/// @file
/// The controller-resident brake for a serial chain of any number of joints
/// (1 to 8, on axes A to H): the DMC program a Galil controller runs from
/// #AUTO so that a lost link ends with the arm braked to rest short of its
/// joint limits and then the motors off (IEC 60204-1 category 1), not with
/// the motors off mid-motion. docs/method.md, "The controller's brake for a
/// chain".
///
/// The law is that of the two-link brake (galil_brake_program.h,
/// drivers/galil/watchdog.dmc), joint by joint: each program loop it
/// measures q_i and v_i (_TP differentiated over TIME), asks each joint for
///   a_i = -sign(v_i) clamp(v_i^2 / (2 e_i), BMN_i, AMX_i), at most |v_i| / loop
///         (e_i: the distance to the target ahead, the joint limit pulled in)
///   a_i = -KRS v_i once |v_i| < VRS,
/// and outputs the computed torque tau = M(q) a + C(q, v) v + G(q) of the
/// chain's model. That torque is the recursive Newton-Euler algorithm of
/// multibody/chain_dynamics.h itself, traced into DMC lines (dmc_trace.h):
/// no second implementation of the dynamics to keep in step. Once every
/// joint is at rest and has held within a count for BHLD ms: MO. After
/// BTMX ms without rest: MO regardless (category 0).
///
/// The program works in kg, cm and s, so its torques are in units of
/// 1e-4 N m (TQ1.., NMV1.. in 1e-4 N m per volt): Galil's numbers have 16
/// bits of fraction and 31 of integer, and in these units the PUMA 560's
/// smallest inertia (4e-5 kg m^2 = 0.4 kg cm^2) keeps 4 digits while its
/// largest torque demand stays far inside the range.
///
/// The emulator runs the generated text itself (dmc_program.h), so the
/// program it tests is the program a deployment downloads.

#include <array>
#include <span>
#include <string>
#include <vector>

#include "armguard/drivers/galil/galil_axis_scaling.h"
#include "armguard/multibody/serial_chain.h"

namespace armguard::drivers {

/// The brake program's constants for a chain (per joint j = 1..N in the
/// program: CPRj, QZj, NMVj, QLOj, QHIj, BMNj, AMXj).
struct ChainBrakeConstants {
  int joints = 0;                             ///< N
  std::array<char, 8> axes{};                 ///< joint j on axis axes[j]
  std::array<double, 8> counts_per_radian{};  ///< direction x counts per rad: q = QZ + TP / CPR
  std::array<double, 8> angle_at_zero{};      ///< rad at TP = 0
  std::array<double, 8> torque_per_volt{};    ///< direction x N m per volt
  /// Where each joint must stop, rad: the joint limits pulled in by `margin`.
  std::array<double, 8> target_lower{};
  std::array<double, 8> target_upper{};  ///< see target_lower
  /// Least deceleration, rad/s^2, the same k for every joint: at rest,
  /// |M(q) a| for |a_j| <= k needs at most half of what gravity leaves of
  /// each axis, (T - |G(q)|) / 2; 0.8 of the least over 20000 sampled
  /// postures within the limits (a sampled value, not a bound).
  std::array<double, 8> min_deceleration{};
  std::array<double, 8> max_deceleration{};  ///< most deceleration asked for, rad/s^2
  double rest_speed = 0.01;                  ///< rad/s [VRS]
  double damping = 20.0;                     ///< 1/s [KRS], a = -KRS v once at rest
  double loop_wait_ms = 2.0;                 ///< WT of the loop [BLW]
  double timeout_ms = 3000.0;                ///< MO regardless after braking this long [BTMX]
  double hold_ms = 100.0;                    ///< at rest within a count this long before MO [BHLD]
  double watchdog_ms = 30.0;                 ///< heartbeat timeout [WDT]
  double near_limit_watchdog_ms = 30.0;      ///< the same near a limit [WDTS], <= watchdog_ms
};

/// The constants for `chain` (its `payload` is the one the program's model
/// assumes) with joint j on `axes[j]`, its targets `margin` inside the
/// chain's position limits. Throws std::invalid_argument naming the field
/// (a count of axes other than the chain's joints, an axis used twice, an
/// arm its axes cannot hold against gravity at a sampled posture).
ChainBrakeConstants MakeChainBrakeConstants(const multibody::SerialChain& chain,
                                            std::span<const GalilAxisScaling> axes,
                                            double margin = 0.02);

/// Throws std::invalid_argument naming the field.
void Validate(const ChainBrakeConstants& constants);

/// The program's computed torque: DMC assignments that compute, from
/// QPj (rad), VLj (rad/s) and ACj (rad/s^2), j = 1..N, the torque
/// tau = M(q) a + C(q, v) v + G(q) of `chain` (its payload as the model's)
/// into TQ1..TQN, in 1e-4 N m, through temporaries T1, T2, ...
std::vector<std::string> ChainTorqueLines(const multibody::SerialChain& chain);

/// The generated program and what it costs.
struct ChainBrakeProgram {
  std::string text;      ///< the program, REM lines included
  int lines = 0;         ///< downloaded lines (REM lines are not)
  int torque_lines = 0;  ///< of which the computed torque
  int variables = 0;     ///< distinct variables it defines
  /// Lines of one pass of its loop (#WDOG to JP #WDOG) and of the brake
  /// it calls once per pass while braking (#BRAKE to EN): a pass runs
  /// each at most once, so it takes at most their lines' time and the
  /// loop's WT (ChainBrakeTiming()).
  int loop_lines = 0;
  int brake_lines = 0;  ///< see loop_lines
  /// Its identity, BRKID in the program (0 to 999999): a hash of every
  /// downloaded line but WDT and WDTS, so that the driver can tell the
  /// program for this arm, axes and limits from any other
  /// (GalilArmDriverOptions::expected_brake_program_id).
  long id = 0;
};

/// The program for `chain` (its payload as the model's) with `constants`.
/// Throws std::invalid_argument if they disagree (joint count) or a line
/// would not fit the controller.
ChainBrakeProgram MakeChainBrakeProgram(const multibody::SerialChain& chain,
                                        const ChainBrakeConstants& constants);

}  // namespace armguard::drivers
