#pragma once
/// @file
/// SimbodyArm: the planar two-link arm built in Simbody, the project's
/// independent "truth" model (docs/method.md section 1). This header does not
/// include Simbody (pimpl): only simbody_arm.cc does, compiled with -UNDEBUG
/// (docs/platform.md item 1).
///
/// The model: two pin joints about the base z axis (q1 of link 1 from the
/// base x axis, q2 of link 2 relative to link 1), each link a rigid body
/// whose frame sits at its joint with x along the link, carrying the link's
/// mass, centre of mass (c_i, 0, 0) and inertia (central inertia I_i about z
/// and y, shifted to the joint, which is what Simbody's MassProperties
/// wants); the payload a point mass welded at the tip of link 2; gravity g
/// along -y; the joint torques Force::MobilityDiscreteForce elements whose
/// values live in the Simbody State (docs/platform.md item 7); optionally one
/// Force::MobilityLinearStop per joint at the mechanical limits (the law of
/// hard_stop.h).
///
/// Simbody calls are slow in the packaged (debug-built) library, about
/// 17 us per forward dynamics (docs/platform.md item 6): use it as the plant and
/// the reference model, never in a real-time path.

#include <memory>

#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/arm_parameters.h"
#include "armguard/multibody/hard_stop.h"

namespace armguard::multibody {

/// Which of Simbody's own integrators SimulateWithSimbodyIntegrator uses.
enum class SimbodyIntegratorKind {
  kRungeKuttaMerson,  ///< SimTK::RungeKuttaMersonIntegrator (Simbody's default)
  kCPodes,            ///< SimTK::CPodesIntegrator (BDF, Simbody's CVODE 2.x)
};

/// Outcome of SimulateWithSimbodyIntegrator.
struct SimbodyRunResult {
  Vec2<double> q{};           ///< final joint positions, rad
  Vec2<double> v{};           ///< final joint speeds, rad/s
  double time = 0.0;          ///< final time reached, s
  long steps_taken = 0;       ///< accepted integrator steps
  long steps_attempted = 0;   ///< including rejected ones
  long realizations = 0;      ///< state realizations (derivative evaluations)
  double wall_seconds = 0.0;  ///< wall time of the integration alone
};

/// The arm in Simbody. All evaluation methods are const but reuse one
/// internal SimTK::State: one SimbodyArm must not be used from two threads at
/// once. Positions and speeds are the joint coordinates (q1, q2), (q1', q2').
class SimbodyArm {
 public:
  /// The arm of `parameters` (its payload and gravity included), without
  /// hard stops. Validates the parameters.
  explicit SimbodyArm(const ArmParameters& parameters);
  /// The same with a compliant stop per joint at [position_lower,
  /// position_upper] of `limits`, made of `stops`. Validates all three.
  SimbodyArm(const ArmParameters& parameters, const ArmLimits& limits,
             const HardStopSettings& stops);
  ~SimbodyArm();
  /// Movable (the Simbody system moves with it), not copyable.
  SimbodyArm(SimbodyArm&&) noexcept;
  /// Move assignment.
  SimbodyArm& operator=(SimbodyArm&&) noexcept;
  SimbodyArm(const SimbodyArm&) = delete;
  SimbodyArm& operator=(const SimbodyArm&) = delete;

  /// The parameters, with slender-rod defaults resolved.
  const ArmParameters& parameters() const;
  /// True when the arm was built with hard stops.
  bool has_hard_stops() const;

  /// M(q), from SimbodyMatterSubsystem::calcM.
  Mat2<double> CalcMassMatrix(const Vec2<double>& q) const;
  /// C(q, q') q': Simbody's residual generalized force at zero acceleration
  /// with no applied force (calcResidualForceIgnoringConstraints).
  Vec2<double> CalcBiasTorque(const Vec2<double>& q, const Vec2<double>& v) const;
  /// G(q) = -J(q)^T F_gravity, the gravity body forces of Force::Gravity
  /// mapped to the joints (zero with g = 0).
  Vec2<double> CalcGravityTorque(const Vec2<double>& q) const;
  /// Generalized torques of the hard stops at (q, q') (zero without stops).
  Vec2<double> CalcStopTorque(const Vec2<double>& q, const Vec2<double>& v) const;
  /// q'' from Simbody's forward dynamics (realize Acceleration) under joint
  /// torques `tau`, gravity and, when present, the hard stops.
  Vec2<double> CalcForwardDynamics(const Vec2<double>& q, const Vec2<double>& v,
                                   const Vec2<double>& tau) const;
  /// Position of the tip of link 2 in the base frame (x, y), m.
  Vec2<double> CalcEndEffectorPosition(const Vec2<double>& q) const;
  /// Kinetic energy, J.
  double CalcKineticEnergy(const Vec2<double>& q, const Vec2<double>& v) const;
  /// Potential energy of gravity (zero at y = 0) plus the stops' springs, J.
  double CalcPotentialEnergy(const Vec2<double>& q, const Vec2<double>& v) const;
  /// z component of the whole arm's angular momentum about the base origin
  /// (the joint 1 axis), kg m^2/s.
  double CalcAngularMomentum(const Vec2<double>& q, const Vec2<double>& v) const;

  /// Integrates the same Simbody system from (q0, v0) under constant joint
  /// torques `tau` for `duration` s with one of Simbody's own integrators at
  /// the given accuracy (Simbody's relative accuracy; it also serves as the
  /// absolute floor). For comparing against the framework's integrators.
  SimbodyRunResult SimulateWithSimbodyIntegrator(
      const Vec2<double>& q0, const Vec2<double>& v0, const Vec2<double>& tau, double duration,
      double accuracy, SimbodyIntegratorKind kind = SimbodyIntegratorKind::kRungeKuttaMerson) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace armguard::multibody
