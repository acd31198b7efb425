#pragma once
/// @file
/// SimbodyChain: a serial chain (serial_chain.h) built in Simbody from its
/// description, the independent check of the canonical model and its
/// dynamics (chain_model.h, chain_dynamics.h) and the model under
/// SimbodyChainPlant (docs/chain_plants.md). This header does not include
/// Simbody (pimpl): only simbody_chain.cc does, compiled with -UNDEBUG and
/// as C++17 (docs/platform.md item 1).
///
/// The model: one MobilizedBody::Pin per joint. A pin turns about the z
/// axis of its frames, so joint i's inboard frame sits at X(orientation_i,
/// origin_i) R_i on link i - 1 and its outboard frame at R_i on link i, with
/// R_i a rotation taking z to the joint's axis (Simbody's own choice of
/// one): then X_link(i-1)_link(i) = X(orientation_i, origin_i) Rot(axis_i,
/// q_i), the chain's convention. Each body is the link in its own frame
/// (mass, centre of mass, central inertia shifted to the body origin, which
/// is what Simbody's MassProperties wants); the payload a point mass welded
/// at the tool point; Force::UniformGravity with the chain's gravity; the
/// joint torques Force::MobilityDiscreteForce elements, kept in the Simbody
/// State (docs/platform.md item 7); optionally a Force::MobilityLinearStop
/// per joint at its position limits (the law of hard_stop.h). Simbody has
/// no armature element: the joints' armatures D (docs/chain_plants.md) are
/// added to Simbody's M(q), inverse dynamics and kinetic energy, and the
/// forward dynamics solves (M + D) q'' = M a0 for Simbody's own
/// acceleration a0 of the links.
///
/// Simbody calls are slow in the packaged (debug-built) library
/// (docs/platform.md item 6), and these methods allocate: the plant and the
/// tests' reference, never a real-time path.

#include <memory>

#include <Eigen/Core>

#include "armguard/multibody/hard_stop.h"
#include "armguard/multibody/serial_chain.h"

namespace armguard::multibody {

/// The chain in Simbody. The evaluation methods are const but reuse one
/// internal SimTK::State: one SimbodyChain must not be used from two threads
/// at once. Positions q and speeds v are the joint coordinates (N each);
/// every argument must have N entries (std::invalid_argument otherwise).
class SimbodyChain {
 public:
  /// The chain of `chain`, its payload (chain.payload at the tool point)
  /// and gravity included, without hard stops. Validates the chain
  /// (systems::ConfigurationError).
  explicit SimbodyChain(const SerialChain& chain);
  /// The same with a compliant stop of `stops` at each joint's position
  /// limits. Validates both.
  SimbodyChain(const SerialChain& chain, const HardStopSettings& stops);
  ~SimbodyChain();
  /// Movable (the Simbody system moves with it), not copyable.
  SimbodyChain(SimbodyChain&&) noexcept;
  /// Move assignment.
  SimbodyChain& operator=(SimbodyChain&&) noexcept;
  SimbodyChain(const SimbodyChain&) = delete;
  SimbodyChain& operator=(const SimbodyChain&) = delete;

  /// The description the model was built from.
  const SerialChain& chain() const;
  /// N, the number of joints.
  int size() const;
  /// True when the chain was built with hard stops.
  bool has_hard_stops() const;

  /// M(q), from SimbodyMatterSubsystem::calcM.
  Eigen::MatrixXd CalcMassMatrix(const Eigen::VectorXd& q) const;
  /// tau = M(q) a + C(q, v) v + G(q): Simbody's residual generalized force
  /// (calcResidualForceIgnoringConstraints) with gravity's body forces as
  /// the applied forces. Payload included; stops and joint torques not.
  Eigen::VectorXd CalcInverseDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                      const Eigen::VectorXd& a) const;
  /// G(q) = -J(q)^T F_gravity, gravity's body forces mapped to the joints
  /// (multiplyBySystemJacobianTranspose; zero without gravity).
  Eigen::VectorXd CalcGravityTorque(const Eigen::VectorXd& q) const;
  /// C(q, v) v + G(q), the inverse dynamics at zero acceleration.
  Eigen::VectorXd CalcBiasTorque(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const;
  /// q'' from Simbody's forward dynamics (realize Acceleration) under joint
  /// torques `tau`, gravity and, when present, the hard stops.
  Eigen::VectorXd CalcForwardDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                      const Eigen::VectorXd& tau) const;
  /// The hard stops' generalized torques at (q, v) (zero without stops).
  Eigen::VectorXd CalcStopTorque(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const;
  /// The tool point in the base frame, m.
  Eigen::Vector3d CalcToolPosition(const Eigen::VectorXd& q) const;
  /// Kinetic energy, payload included, J.
  double CalcKineticEnergy(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const;
  /// Potential energy of gravity (zero at the base origin) plus the stops'
  /// springs, J.
  double CalcPotentialEnergy(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace armguard::multibody
