#pragma once
/// @file
/// SerialChain: an arm of N revolute joints in series, as its user describes
/// it (docs/multibody.md, "Serial chains"). Plain data, validated by
/// Validate() with messages that name the field, the value and what is
/// accepted. The dynamics run on the canonical form chain_model.h builds
/// from it; Simbody builds its own model from this description.
///
/// Frames. The base frame is fixed. Joint i (0-based) has a frame fixed on
/// link i - 1 (the base for i = 0), placed by `joints[i].origin` and
/// `joints[i].orientation` in the frame of link i - 1. Link i's frame is
/// joint i's frame turned by q_i about `joints[i].axis` (a unit vector in
/// joint i's frame, so also in link i's). So, with X(R, p) the transform
/// x -> R x + p,
///
///   X_base_link(i) = X_base_link(i-1) X(orientation_i, origin_i) Rot(axis_i, q_i).
///
/// Link i's mass properties are in link i's frame; the tool point (where
/// the payload sits) is in the last link's frame. Denavit-Hartenberg
/// parameters, standard or modified, map onto this (FromStandardDh,
/// FromModifiedDh); so does the planar two-link arm (PlanarChain).

#include <string>
#include <vector>

#include <Eigen/Core>

namespace armguard::multibody {

/// The most joints a chain may have: the Galil controllers' eight axes, A to
/// H. The dynamics keep their work arrays on the stack at this size.
inline constexpr int kMaxChainJoints = 8;

/// Where a joint sits on the link before it, and the axis it turns about.
struct ChainJoint {
  /// Joint frame origin in the previous link's frame (the base's for the
  /// first joint), m.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  /// Joint frame axes in the previous link's frame (its columns); a rotation
  /// matrix.
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();
  /// The axis the joint turns about, a unit vector in the joint's frame
  /// (q > 0 turns the next link positively about it).
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  /// The joint's armature, kg m^2, >= 0: the inertia of what turns with the
  /// joint but is not a link, seen from the joint (a motor rotor of inertia
  /// J_m behind a gear of ratio G contributes J_m G^2). It adds to the
  /// joint's own diagonal entry of M(q) only: the model of MuJoCo's and
  /// Pinocchio's `armature` and of Corke's Robotics Toolbox, which leaves
  /// out the rotors' gyroscopic coupling (a fraction 1/G of the term kept).
  double armature = 0.0;
};

/// One rigid link, in its own frame.
struct ChainLink {
  double mass = 1.0;                                  ///< kg, >= 0
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< centre of mass, m
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the centre of mass, kg m^2
};

/// The limits of one joint.
struct ChainJointLimits {
  double position_lower = -1.0;  ///< rad, q >= position_lower
  double position_upper = 1.0;   ///< rad, q <= position_upper
  double velocity = 1.0;         ///< rad/s, |q'| <= velocity
  double torque = 1.0;           ///< N m, |tau| <= torque
};

/// An arm of N revolute joints, 1 <= N <= kMaxChainJoints.
struct SerialChain {
  std::string name;                ///< for messages and files ("puma560")
  std::vector<ChainJoint> joints;  ///< N joints, base first
  std::vector<ChainLink> links;    ///< N links; links[i] is moved by joints[i]
  /// The tool point, where a payload sits, in the last link's frame, m.
  Eigen::Vector3d tool = Eigen::Vector3d::Zero();
  /// Gravity's acceleration in the base frame, m/s^2 ((0, 0, -9.81) for a
  /// base whose z axis points up; zero for a horizontal planar arm).
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  double payload = 0.0;                  ///< kg the arm really carries at the tool point, >= 0
  std::vector<ChainJointLimits> limits;  ///< N joints' limits

  /// Number of joints.
  int size() const { return static_cast<int>(joints.size()); }
};

/// One row of a Denavit-Hartenberg table (lengths in m, angles in rad).
/// The joint angle is theta = q + offset.
struct DhRow {
  double a = 0.0;       ///< link length
  double alpha = 0.0;   ///< link twist
  double d = 0.0;       ///< link offset
  double offset = 0.0;  ///< joint angle at q = 0
};

/// Joints from a standard (distal) DH table: frame i = frame i-1
/// Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i). `links` (and the returned tool
/// point, the origin of the last DH frame) are given in the DH frames, as
/// Corke's Robotics Toolbox gives them, and are re-expressed in the joint
/// frames of SerialChain. The name, gravity, payload and limits are left
/// for the caller.
SerialChain FromStandardDh(const std::vector<DhRow>& rows, const std::vector<ChainLink>& links);

/// Joints from a modified (proximal, Craig) DH table: frame i = frame i-1
/// Rx(alpha_i) Tx(a_i) Rz(theta_i) Tz(d_i), where row i holds alpha_i and
/// a_i of the link before it (Corke's "modified" convention). The DH frames
/// are the link frames, so `links` carry over; the tool point is left at
/// the last frame's origin.
SerialChain FromModifiedDh(const std::vector<DhRow>& rows, const std::vector<ChainLink>& links);

/// One link of a planar arm: a rod along the link frame's x axis.
struct PlanarLink {
  double mass = 1.0;      ///< kg, > 0
  double length = 1.0;    ///< m, > 0
  double com = -1.0;      ///< m along the link; < 0 means length / 2
  double inertia = -1.0;  ///< kg m^2 about the centre of mass, normal to the plane; < 0: m l^2 / 12
};

/// A planar arm in the x-y plane, every joint about z, joint i + 1 at the
/// end of link i, the tool at the end of the last link, gravity
/// `gravity_y` m/s^2 along -y (the same arm as ArmParameters for two links:
/// each link's inertia about the axes normal to the link, y and z, as
/// SimbodyArm models it).
SerialChain PlanarChain(const std::vector<PlanarLink>& links, double gravity_y);

/// Throws systems::ConfigurationError (object "SerialChain") on: no joints
/// or more than kMaxChainJoints; links or limits not one per joint; a
/// non-finite value; an orientation that is not a rotation (to 1e-9); an
/// axis that is not a unit vector (to 1e-9); a negative mass, armature or payload; an
/// inertia that is not symmetric, positive semidefinite and within the
/// triangle inequalities a rigid body's obeys (to 1e-9 relative); limits
/// with lower >= upper, speed or torque <= 0; a joint that cannot be
/// accelerated (no mass or inertia anywhere outboard of it about its axis,
/// which makes M(q) singular). The field is named as in "links[2].inertia"
/// or "limits[5].torque".
void Validate(const SerialChain& chain);

}  // namespace armguard::multibody
