#pragma once
/// @file
/// ArmPlantBase: what SimbodyArmPlant and AnalyticArmPlant share — ports,
/// state, torque saturation, the joint hard stops' law, the joint-limit
/// witness functions and the records of collisions and saturation. A
/// subclass supplies only the dynamics (CalcAcceleration) and the end
/// effector's kinematics.
///
///                 +----------------+
///                 |                |--> state          (4: q1 q2 v1 v2)
///   torque (2) -->|   arm plant    |--> position       (2: q, rad)
///                 |                |--> velocity       (2: q', rad/s)
///                 |                |--> end_effector   (2: p_WE x y, m)
///                 |                |--> applied_torque (2: saturated, Nm)
///                 +----------------+
///
/// Continuous state x = [q1 q2 v1 v2] with x' = [v, q''(q, v, sat(tau))].
/// Only applied_torque depends on the input at the same instant.
///
/// Torque saturation: each joint's torque is clamped to
/// [-limits.torque[i], limits.torque[i]] before it reaches the dynamics. A
/// per-step publish event checks the torque input after every integrator
/// step, between steps at the simulator's check interval, and at
/// initialization, and counts in the SaturationRecord how often and when it
/// exceeded a limit (a torque that exceeds it only between checks is
/// clamped but not counted).
///
/// Hard stops (optional, on by default): a compliant stop at each mechanical
/// limit [limits.position_lower[i], limits.position_upper[i]] with the law
/// and material of hard_stop.h, the same in both plants.
///
/// Collisions: one witness function per limit (4), the signed distance of
/// the joint to that limit, positive inside the range; its falling zero
/// crossing is located by the integrator's root finding and appends a
/// CollisionEvent {joint, limit, time, speed, position} to the collision
/// record (GetCollisions). Entering a limit again after bouncing off it is a
/// new collision. The witnesses exist with or without hard stops.

#include <array>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/arm_parameters.h"
#include "armguard/multibody/hard_stop.h"
#include "armguard/systems/framework/leaf_system.h"

namespace armguard::multibody {

/// Which end of a joint's range.
enum class JointLimitSide {
  kLower,  ///< position_lower
  kUpper,  ///< position_upper
};

/// One crossing of a joint limit into the stop (a self-collision).
struct CollisionEvent {
  int joint = 0;                                  ///< 0 (q1) or 1 (q2)
  JointLimitSide limit = JointLimitSide::kLower;  ///< which limit
  double time = 0.0;                              ///< located crossing time, s
  double speed = 0.0;                             ///< |q_i'| at the crossing, rad/s
  double position = 0.0;  ///< q_i at the crossing (the limit, to root-finding accuracy)
};

/// When the torque input exceeded the actuator limits, as seen at each check
/// (the per-step publishes: initialization, every integrator step end, and
/// between them at the simulator's check interval).
struct SaturationRecord {
  long checks = 0;                         ///< checks made (per-step publishes)
  std::array<long, 2> saturated_checks{};  ///< of those, with |tau_i| > limit
  /// First time joint i was found saturated, s (NaN: never).
  std::array<double, 2> first_time{std::numeric_limits<double>::quiet_NaN(),
                                   std::numeric_limits<double>::quiet_NaN()};
  /// Last time joint i was found saturated, s (NaN: never).
  std::array<double, 2> last_time{std::numeric_limits<double>::quiet_NaN(),
                                  std::numeric_limits<double>::quiet_NaN()};
  std::array<double, 2> peak_request{};  ///< largest |tau_i| asked for, Nm
  /// True when joint i was ever found saturated.
  bool was_saturated(int joint) const { return saturated_checks.at(joint) > 0; }
};

/// Options of an arm plant.
struct ArmPlantOptions {
  bool hard_stops = true;   ///< model the mechanical limits as stops
  HardStopSettings stop{};  ///< their material
};

/// The common part of the arm plants (see the file comment): derive from it
/// and supply CalcAcceleration and CalcEndEffector.
class ArmPlantBase : public systems::LeafSystem {
 public:
  ~ArmPlantBase() override;

  /// Input "torque" (2), Nm; index 0.
  const systems::InputPort& get_torque_input_port() const { return get_input_port(0); }
  /// Output "state" (4): q1 q2 v1 v2.
  const systems::OutputPort& get_state_output_port() const { return get_output_port(0); }
  /// Output "position" (2): q, rad.
  const systems::OutputPort& get_position_output_port() const { return get_output_port(1); }
  /// Output "velocity" (2): q', rad/s.
  const systems::OutputPort& get_velocity_output_port() const { return get_output_port(2); }
  /// Output "end_effector" (2): p_WE, m.
  const systems::OutputPort& get_end_effector_output_port() const { return get_output_port(3); }
  /// Output "applied_torque" (2): the torque after saturation, Nm.
  const systems::OutputPort& get_applied_torque_output_port() const { return get_output_port(4); }

  /// The parameters, with slender-rod defaults resolved.
  const ArmParameters& parameters() const { return parameters_; }
  /// The limits: torque saturation, stops and collision witnesses.
  const ArmLimits& limits() const { return limits_; }
  /// Hard stops on or off, and their material.
  const ArmPlantOptions& options() const { return options_; }

  /// Collisions recorded so far in `context`, in time order.
  const std::vector<CollisionEvent>& GetCollisions(const systems::Context& context) const;
  /// Saturation seen so far in `context`.
  const SaturationRecord& GetSaturation(const systems::Context& context) const;

  /// Writes q and v into the continuous state of `context`.
  void SetState(systems::Context* context, const Vec2<double>& q, const Vec2<double>& v) const;

  /// tau clamped to the actuator limits.
  Vec2<double> SaturateTorque(const Vec2<double>& tau) const;
  /// The hard stops' torques at (q, v) (hard_stop.h); zero when disabled.
  Vec2<double> CalcStopTorque(const Vec2<double>& q, const Vec2<double>& v) const;

 protected:
  /// Validates all three (std::invalid_argument) and declares the ports,
  /// state, witnesses and records. `name` names the system.
  ArmPlantBase(const ArmParameters& parameters, const ArmLimits& limits,
               const ArmPlantOptions& options, const char* name);

  /// q'' under the (already saturated) joint torques `tau`, including the
  /// hard stops when options().hard_stops. Called in every derivative
  /// evaluation: must not allocate.
  virtual Vec2<double> CalcAcceleration(const Vec2<double>& q, const Vec2<double>& v,
                                        const Vec2<double>& tau) const = 0;
  /// p_WE(q).
  virtual Vec2<double> CalcEndEffector(const Vec2<double>& q) const = 0;

  void DoCalcTimeDerivatives(const systems::Context& context,
                             Eigen::Ref<Eigen::VectorXd> derivatives) const final;

 private:
  Vec2<double> ReadTorque(const systems::Context& context) const;
  void CheckSaturation(const systems::Context& context) const;
  void RecordCollision(const systems::Context& context, int joint, JointLimitSide side) const;

  ArmParameters parameters_;
  ArmLimits limits_;
  ArmPlantOptions options_;
  int collisions_record_ = -1;
  int saturation_record_ = -1;
};

}  // namespace armguard::multibody
