#pragma once
/// @file
/// ChainPlantBase: what AnalyticChainPlant and SimbodyChainPlant share, the
/// N-joint counterpart of ArmPlantBase (docs/chain_plants.md): ports,
/// state, torque saturation, the joint hard stops' law, the joint-limit
/// witness functions and the records of collisions and saturation. A
/// subclass supplies only the dynamics (CalcAcceleration) and the tool's
/// kinematics.
///
///              +---------------+
///              |               |--> state          (2N: q, v)
///   tau (N) -->|  chain plant  |--> tool           (3: p_WT, m)
///              |               |--> applied_torque (N: saturated, N m)
///              +---------------+
///
/// Continuous state x = [q v] with x' = [v, q''(q, v, sat(tau))]. Only
/// applied_torque depends on the input at the same instant.
///
/// Saturation, stops and collisions as ArmPlantBase's, joint by joint: the
/// torque is clamped to [-limits[i].torque, limits[i].torque] and a
/// per-step publish event records when it exceeded a limit; a compliant
/// stop (hard_stop.h) at each joint's [position_lower, position_upper]
/// when options.hard_stops; one witness per limit side per joint (2N), the
/// signed distance to the limit, whose falling zero crossing appends a
/// CollisionEvent to the record (GetCollisions), stops or not.

#include <array>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "armguard/multibody/arm_plant_base.h"
#include "armguard/multibody/chain_dynamics.h"
#include "armguard/multibody/serial_chain.h"
#include "armguard/systems/framework/leaf_system.h"

namespace armguard::multibody {

/// Options of a chain plant: the arm plants' (hard stops on or off, their
/// material).
using ChainPlantOptions = ArmPlantOptions;

/// When the torque input exceeded the actuator limits, as seen at each check
/// (per-step publish: every integrator step's end, between steps at the
/// simulator's check interval, and at initialization); entries 0 .. N - 1
/// used.
struct ChainSaturationRecord {
  long checks = 0;                                       ///< checks made (per-step publishes)
  std::array<long, kMaxChainJoints> saturated_checks{};  ///< of those, with |tau_i| > limit
  /// First time joint i was found saturated, s (NaN: never).
  JointVector<double> first_time = NotYet();
  /// Last time joint i was found saturated, s (NaN: never).
  JointVector<double> last_time = NotYet();
  JointVector<double> peak_request{};  ///< largest |tau_i| asked for, N m
  /// True when joint i was ever found saturated.
  bool was_saturated(int joint) const { return saturated_checks.at(joint) > 0; }

 private:
  static JointVector<double> NotYet() {
    JointVector<double> times;
    times.fill(std::numeric_limits<double>::quiet_NaN());
    return times;
  }
};

/// The common part of the chain plants (see the file comment): derive from
/// it and supply CalcAcceleration and CalcTool.
class ChainPlantBase : public systems::LeafSystem {
 public:
  ~ChainPlantBase() override;

  /// Input "tau" (N), N m; index 0.
  const systems::InputPort& get_torque_input_port() const { return get_input_port(0); }
  /// Output "state" (2N): q, v.
  const systems::OutputPort& get_state_output_port() const { return get_output_port(0); }
  /// Output "tool" (3): the tool point in the base frame, m.
  const systems::OutputPort& get_tool_output_port() const { return get_output_port(1); }
  /// Output "applied_torque" (N): the torque after saturation, N m.
  const systems::OutputPort& get_applied_torque_output_port() const { return get_output_port(2); }

  /// The description (its payload and gravity are the plant's).
  const SerialChain& chain() const { return chain_; }
  /// N, the number of joints.
  int joints() const { return chain_.size(); }
  /// Hard stops on or off, and their material.
  const ChainPlantOptions& options() const { return options_; }

  /// Collisions recorded so far in `context`, in time order.
  const std::vector<CollisionEvent>& GetCollisions(const systems::Context& context) const;
  /// Saturation seen so far in `context`.
  const ChainSaturationRecord& GetSaturation(const systems::Context& context) const;

  /// Writes q and v (N entries each) into the continuous state of `context`.
  void SetState(systems::Context* context, const Eigen::VectorXd& q,
                const Eigen::VectorXd& v) const;

  /// tau clamped to the actuator limits (entries 0 .. N - 1).
  JointVector<double> SaturateTorque(const JointVector<double>& tau) const;
  /// The hard stops' torques at (q, v) (hard_stop.h); zero when disabled.
  JointVector<double> CalcStopTorque(const JointVector<double>& q,
                                     const JointVector<double>& v) const;

 protected:
  /// Validates `chain` (systems::ConfigurationError) and the stop material
  /// (std::invalid_argument), and declares the ports, state, witnesses and
  /// records. `name` names the system.
  ChainPlantBase(const SerialChain& chain, const ChainPlantOptions& options, const char* name);

  /// q'' under the (already saturated) joint torques `tau`, including the
  /// hard stops when options().hard_stops. Called in every derivative
  /// evaluation.
  virtual JointVector<double> CalcAcceleration(const JointVector<double>& q,
                                               const JointVector<double>& v,
                                               const JointVector<double>& tau) const = 0;
  /// The tool point in the base frame at q.
  virtual Vec3<double> CalcTool(const JointVector<double>& q) const = 0;

  void DoCalcTimeDerivatives(const systems::Context& context,
                             Eigen::Ref<Eigen::VectorXd> derivatives) const final;

 private:
  JointVector<double> ReadTorque(const systems::Context& context) const;
  void CheckSaturation(const systems::Context& context) const;
  void RecordCollision(const systems::Context& context, int joint, JointLimitSide side) const;

  SerialChain chain_;
  ChainPlantOptions options_;
  int collisions_record_ = -1;
  int saturation_record_ = -1;
};

}  // namespace armguard::multibody
