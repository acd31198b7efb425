#pragma once
/// @file
/// Serial chains of the presets (docs/multibody.md, "Serial chains"):
/// `paper` (the paper's two links, as ArmParameters has them), `planar3`
/// (three links of this project's choosing) and `puma560` (the Unimation
/// PUMA 560 with its published parameters).

#include <string>
#include <vector>

#include "armguard/multibody/arm_presets.h"
#include "armguard/multibody/serial_chain.h"

namespace armguard::multibody {

/// The paper's arm (PaperArmParameters) and limits (PaperArmLimits of
/// `capacity`) as a serial chain: horizontal plane, no payload.
SerialChain PaperChain(Capacity capacity);

/// A three-link planar arm in a vertical plane (gravity 9.81 m/s^2 along
/// -y), uniform slender rods, chosen for this project (not from a
/// publication):
///
/// | link | mass (kg) | length (m) | q range (rad) | speed (rad/s) | torque (N m) |
/// | --- | --- | --- | --- | --- | --- |
/// | 1 | 3.0 | 0.40 | [-1.5, 1.5] | 2.5 | 50 |
/// | 2 | 2.0 | 0.30 | [-2.0, 2.0] | 3.0 | 15 |
/// | 3 | 1.0 | 0.15 | [-2.0, 2.0] | 4.0 | 2.5 |
///
/// Holding the arm stretched out horizontally takes 24.3, 6.6 and 0.74 N m,
/// so each joint has about twice the torque gravity can demand.
SerialChain Planar3Chain();

// The table below is wider than the line limit.
// clang-format off
/// The Unimation PUMA 560, six joints, gravity 9.81 m/s^2 along the base's
/// -z (its z axis is joint 1's, pointing up).
///
/// Kinematic and link parameters: Armstrong, Khatib and Burdick (1986),
/// "The explicit dynamic model and inertial parameters of the PUMA 560
/// arm", Proc. IEEE ICRA, pp. 510-518, as tabulated (modified DH, SI units)
/// in P. Corke's Robotics Toolbox, `mdl_puma560akb`:
///
/// | i | alpha_{i-1} | a_{i-1} (m) | d_i (m) | m (kg) | c in frame i (m)       | Ixx, Iyy, Izz about c (kg m^2) |
/// | - | ----------- | ----------- | ------- | ------ | ---------------------- | ------------------------------ |
/// | 1 | 0           | 0           | 0       | 0      | 0                      | 0, 0, 0.35                     |
/// | 2 | -pi/2       | 0           | 0.2435  | 17.4   | (0.068, 0.006, -0.016) | 0.13, 0.524, 0.539             |
/// | 3 | 0           | 0.4318      | -0.0934 | 4.8    | (0, -0.070, 0.014)     | 0.066, 0.0125, 0.066           |
/// | 4 | pi/2        | -0.0203     | 0.4331  | 0.82   | (0, 0, -0.019)         | 1.8e-3, 1.8e-3, 1.3e-3         |
/// | 5 | -pi/2       | 0           | 0       | 0.34   | 0                      | 0.3e-3, 0.3e-3, 0.4e-3         |
/// | 6 | pi/2        | 0           | 0       | 0.09   | (0, 0, 0.032)          | 0.15e-3, 0.15e-3, 0.04e-3      |
///
/// One change: link 1's inertia (0, 0, 0.35), a moment about its joint
/// axis only, is not a rigid body's (Ixx + Iyy < Izz), and Validate
/// rejects it. It becomes (0.175, 0.175, 0.35), a flat disc with the same
/// moment about the axis. Link 1 turns about a fixed axis through a fixed
/// point and has no mass, so its Ixx and Iyy enter no joint torque: the
/// dynamics are unchanged. (Simbody holds no inertia without mass:
/// SimbodyChain gives such a first link a stand-in mass at its fixed
/// origin, docs/chain_plants.md.) The tool point is the wrist centre (the
/// origin of frame 6).
///
/// Armature. The same file gives each joint's motor inertia J_m and gear
/// ratio G; each joint's armature is J_m G^2 (serial_chain.h):
///
/// | i | J_m (kg m^2) | G        | J_m G^2 (kg m^2) |
/// | - | ------------ | -------- | ---------------- |
/// | 1 | 291e-6       | -62.6111 | 1.141            |
/// | 2 | 409e-6       | 107.815  | 4.754            |
/// | 3 | 299e-6       | -53.7063 | 0.862            |
/// | 4 | 35e-6        | 76.0364  | 0.202            |
/// | 5 | 35e-6        | 71.923   | 0.181            |
/// | 6 | 35e-6        | 76.686   | 0.206            |
///
/// Seen from the joints the rotors outweigh the wrist's links a
/// thousandfold (link 6 has 4e-5 kg m^2 about its axis): without them a
/// torque of 1 mN m, about one step of a 16-bit amplifier command, would
/// turn the wrist at 25 rad/s^2. Friction is not modelled (the file gives
/// none for this table).
///
/// Limits. ASSUMPTIONS, as no source gives all of them in this table's
/// convention: position ranges of +-160, +-110, +-135, +-266, +-100 and
/// +-266 degrees (symmetric ranges of the PUMA's published joint travel);
/// speeds 2, 2, 2, 4, 4 and 4 rad/s; torques 100, 190, 90, 25, 20 and 20 N m,
/// round numbers of the order of the PUMA's drives. Gravity needs at most
/// 0, 45.7, 8.5, 0.03, 0.03 and 0 N m anywhere in the ranges (sampled in
/// chain_dynamics_test.cc), so the arm holds itself with the payload too.
SerialChain Puma560Chain();
// clang-format on

/// The names of the chain presets, in a fixed order ("paper", "planar3",
/// "puma560").
std::vector<std::string> ChainPresetNames();

/// The chain preset `name` (the paper's arm with high capacity for
/// "paper"); throws systems::ConfigurationError naming the accepted names
/// otherwise.
SerialChain ChainPreset(const std::string& name);

}  // namespace armguard::multibody
