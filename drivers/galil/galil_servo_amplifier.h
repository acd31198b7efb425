#pragma once
/// @file
/// GalilServoAmplifier: the emulated controller's servo loop and the
/// current-mode amplifiers, as a block of the emulator's diagram.
///
///                 +---------------------+
///   state (4) --->| GalilServoAmplifier |---> torque (2, Nm)
///  q1 q2 v1 v2    +---------------------+
///
/// Discrete state: the output volts of the two joints' axes and whether each
/// amplifier is enabled (motor on). Periodic
/// discrete update at the servo tick: the joint angles are read through the
/// encoders (quantised to whole counts, floor, as an incremental encoder
/// counts), the controller model's servo loop runs on them (under the shared
/// mutex, since the network thread executes commands on the same model), and
/// its output volts become the next state. The torque output is
/// TorqueFromVolts(volts + amplifier bias) (0 for a motor off), from the state only (no
/// direct feedthrough), so the plant sees the voltage latched for the whole
/// servo period, as on the real controller.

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

/// The amplifiers of both joints went off (from some on): when, and how fast
/// the arm moved then (the plant's state at that servo update).
struct GalilMotorsOffRecord {
  double time = 0.0;              ///< s, simulated
  std::array<double, 2> speed{};  ///< joint speeds, rad/s
};

/// The controller shared between the simulation and the network threads.
struct SharedGalilController {
  /// A powered-up controller model with `options`.
  explicit SharedGalilController(GalilControllerModelOptions options) : model(std::move(options)) {}
  std::mutex mutex;            ///< guards every other field
  GalilControllerModel model;  ///< the emulated controller
  /// Latest plant state the servo loop saw (q1 q2 v1 v2).
  std::array<double, 4> arm_state{};
  double time = 0.0;  ///< simulated time of that state, s
  /// Every time both amplifiers went off (at most 10000 kept).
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
  GalilServoAmplifier(std::shared_ptr<SharedGalilController> controller,
                      const std::array<GalilAxisScaling, 2>& axes,
                      const std::array<double, 2>& amplifier_bias,
                      const std::array<double, 2>& power_up_angles, double tick);

  /// Makes every tick check `stop` (throwing EmulatorStopped once it is
  /// set) and call `housekeeping` every `every` ticks, outside the lock.
  void SetRunControl(const std::atomic<bool>* stop, std::function<void()> housekeeping, int every) {
    stop_ = stop;
    housekeeping_ = std::move(housekeeping);
    housekeeping_every_ = every;
  }

  /// Input "state" (4: q1 q2 v1 v2), rad and rad/s; index 0.
  const systems::InputPort& get_state_input_port() const { return get_input_port(0); }
  /// Output "torque" (2), Nm; index 0.
  const systems::OutputPort& get_torque_output_port() const { return get_output_port(0); }
  /// The servo period, s.
  double tick() const { return tick_; }

 private:
  void Update(const systems::Context& context, Eigen::Ref<Eigen::VectorXd> next) const;
  void CalcTorque(const systems::Context& context, Eigen::VectorXd* torque) const;

  std::shared_ptr<SharedGalilController> controller_;
  std::array<GalilAxisScaling, 2> axes_;
  std::array<int, 2> axis_index_{};
  std::array<double, 2> bias_;
  std::array<double, 2> power_up_counts_{};
  double tick_;
  const std::atomic<bool>* stop_ = nullptr;
  std::function<void()> housekeeping_;
  int housekeeping_every_ = 1;
  mutable long ticks_ = 0;
};

}  // namespace armguard::drivers
