#pragma once
/// @file
/// GalilServoAmplifier: the emulated controller's servo loop and the
/// current-mode amplifiers, as a block of the emulator's diagram.
///
///                 +---------------------+
///   state (2N) -->| GalilServoAmplifier |---> torque (N, Nm)
///  q1..qN v1..vN  +---------------------+
///
/// N joints, 1 to 8, joint j on axes[j]. Discrete state: the output volts
/// of the joints' axes and whether each amplifier is enabled (motor on). Periodic
/// discrete update at the servo tick: the joint angles are read through the
/// encoders (quantised to whole counts, floor, as an incremental encoder
/// counts), the controller model's servo loop runs on them (under the shared
/// mutex, since the network thread executes commands on the same model), and
/// its output volts become the next state. The torque output is
/// TorqueFromVolts(volts + amplifier bias) (0 for a motor off), from the
/// discrete state, so the plant sees the voltage latched for the whole
/// servo period, as on the real controller.
///
/// Holding brakes (optional, per joint): an arm that carries its own weight
/// has brakes that engage when its motor is off (as the PUMA 560's do), or
/// it would fall. A joint with a brake of capacity b (N m) gets, while its
/// motor is off, the regularised Coulomb friction
///   tau = -b clamp(q' / slip_speed, -1, 1),
/// which holds the joint against any load below b (creeping at
/// slip_speed x load / b) and brakes a moving joint with b. This torque
/// depends on the measured speed, so the torque output then depends on the
/// state input (the plant's state does not depend on its torque: no loop).

#include <array>
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "armguard/drivers/galil/galil_axis_scaling.h"
#include "armguard/drivers/galil/galil_controller_model.h"
#include "armguard/systems/framework/leaf_system.h"

namespace armguard::drivers {

/// The amplifiers of every joint went off (from some on): when, and how
/// fast the arm moved then (the plant's state at that servo update).
struct GalilMotorsOffRecord {
  double time = 0.0;          ///< s, simulated
  std::vector<double> speed;  ///< joint speeds, rad/s
};

/// The controller shared between the simulation and the network threads.
struct SharedGalilController {
  /// A powered-up controller model with `options`, behind an arm of
  /// `joints` joints.
  SharedGalilController(GalilControllerModelOptions options, int joints)
      : model(std::move(options)), arm_state(2 * static_cast<std::size_t>(joints), 0.0) {}
  std::mutex mutex;            ///< guards every other field
  GalilControllerModel model;  ///< the emulated controller
  /// Latest plant state the servo loop saw (q1..qN v1..vN).
  std::vector<double> arm_state;
  double time = 0.0;  ///< simulated time of that state, s
  /// Every time all amplifiers went off (at most 10000 kept).
  std::vector<GalilMotorsOffRecord> motors_off;
};

/// Thrown out of the simulation by GalilServoAmplifier when its stop flag
/// is set: the emulator runs one AdvanceTo() (so the Simulator paces the
/// whole run against one wall-clock origin and catches up after a stall)
/// and ends it this way.
class EmulatorStopped : public std::runtime_error {
 public:
  /// what() is "emulator stopped".
  EmulatorStopped() : std::runtime_error("emulator stopped") {}
};

/// The servo loop and amplifiers of the file comment.
class GalilServoAmplifier final : public systems::LeafSystem {
 public:
  /// `axes[j]` is joint j's true scaling (its axis letter picks the model's
  /// axis); `amplifier_bias` volts are added by each amplifier (0 for an
  /// ideal one); `power_up_angles` are the joint angles at which the
  /// encoders read 0 (incremental encoders count from where the arm was at
  /// power-up). `tick` is the servo period, s.
  /// All vectors have one entry per joint; `holding_brake` may also be
  /// empty (no brakes): each joint's brake capacity, N m (0: none), which
  /// slips at `brake_slip_speed` rad/s (> 0).
  GalilServoAmplifier(std::shared_ptr<SharedGalilController> controller,
                      std::vector<GalilAxisScaling> axes, std::vector<double> amplifier_bias,
                      const std::vector<double>& power_up_angles, double tick,
                      std::vector<double> holding_brake = {}, double brake_slip_speed = 0.05);

  /// Makes every tick check `stop` (throwing EmulatorStopped once it is
  /// set) and call `housekeeping` every `every` ticks, outside the lock.
  void SetRunControl(const std::atomic<bool>* stop, std::function<void()> housekeeping, int every) {
    stop_ = stop;
    housekeeping_ = std::move(housekeeping);
    housekeeping_every_ = every;
  }

  /// Input "state" (2N: q1..qN v1..vN), rad and rad/s; index 0.
  const systems::InputPort& get_state_input_port() const { return get_input_port(0); }
  /// Output "torque" (N), Nm; index 0.
  const systems::OutputPort& get_torque_output_port() const { return get_output_port(0); }
  /// The servo period, s.
  double tick() const { return tick_; }

 private:
  void Update(const systems::Context& context, Eigen::Ref<Eigen::VectorXd> next) const;
  void CalcTorque(const systems::Context& context, Eigen::VectorXd* torque) const;

  std::shared_ptr<SharedGalilController> controller_;
  int joints_;
  std::vector<GalilAxisScaling> axes_;
  std::vector<int> axis_index_;
  std::vector<double> bias_;
  std::vector<double> power_up_counts_;
  std::vector<double> holding_brake_;
  double brake_slip_speed_;
  double tick_;
  const std::atomic<bool>* stop_ = nullptr;
  std::function<void()> housekeeping_;
  int housekeeping_every_ = 1;
  mutable long ticks_ = 0;
};

}  // namespace armguard::drivers
