// The rules on a resolved scenario's hardware section, whether written or
// defaulted: the address, the file's own ranges (scenario_tables.h), the
// driver's validators (drivers::Validate for each axis and for the
// driver's options, diagrams::Validate for the stop) with their errors put
// on the scenario's keys, and, when the file has the section, the facts
// that tie it to the rest of the scenario.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "armguard/cli/hardware.h"
#include "armguard/cli/run_options.h"
#include "armguard/cli/scenario_sections.h"
#include "armguard/cli/scenario_tables.h"
#include "armguard/diagrams/hardware_diagram.h"
#include "armguard/drivers/galil/galil_arm_driver.h"

namespace armguard::cli {

void CheckHardwareSection(const Reader& r, const HardwareSpec& h) {
  if (!h.address.empty()) {
    std::string host;
    std::uint16_t port = 0;
    bool ok = h.address.find_first_of(" \t\r\n\"\\") == std::string::npos;
    try {
      if (ok) ParseAddress(h.address, &host, &port);
    } catch (const std::invalid_argument&) {
      ok = false;
    }
    if (!ok) {
      r.FailKey("hardware.address", "'" + h.address + "'", "is not HOST:PORT",
                "\"HOST:PORT\" with PORT in [1, 65535] and no spaces or quotes, e.g. "
                "\"127.0.0.1:23\" (or leave it out and give --address)");
    }
  }
  CheckBounds(r, "hardware", HardwareFields(), h);
  // The validators' errors on the scenario's keys (the driver's members
  // named "axes[j].member" are the axis tables').
  const auto fail_on_axis = [&](int j, const std::string& member,
                                const systems::ConfigurationError& e) {
    const systems::ConfigurationError on_member(e.object(), member, e.value(), e.accepted());
    FailOnField(r, Index("hardware.axes", j), AxisFields(), h.axes[j], on_member);
    r.FailKey(Index("hardware.axes", j) + "." + member, e.value(), "is not accepted", e.accepted());
  };
  for (int j = 0; j < static_cast<int>(h.axes.size()); ++j) {
    try {
      drivers::Validate(h.axes[j], "axis");
    } catch (const systems::ConfigurationError& e) {
      fail_on_axis(j, e.field().substr(e.field().find('.') + 1), e);
    }
  }
  try {
    drivers::Validate(DriverSettingsOf(h));
  } catch (const systems::ConfigurationError& e) {
    const std::string& field = e.field();
    if (field.rfind("axes[", 0) == 0) {
      fail_on_axis(field[5] - '0', field.substr(field.find('.') + 1), e);
    }
    FailOnField(r, "hardware", HardwareFields(), h, e);
    FailOnField(r, "hardware.start", StartFields(), h.start, e);
    r.FailKey("hardware", e.value(), "is not accepted (the driver's " + field + ")", e.accepted());
  }
  try {
    // A run known to be valid (the default scenario's): only the stop is judged here.
    diagrams::HardwareOptions stop;
    stop.run = SimulationOptionsOf(DefaultScenario(), RunOutputs{});
    stop.stop_time_constant = h.stop.time_constant;
    stop.stop_speed = h.stop.speed;
    stop.stop_timeout = h.stop.timeout;
    diagrams::Validate(stop);
  } catch (const systems::ConfigurationError& e) {
    FailOnField(r, "hardware.stop", StopFields(), h.stop, e);
    r.FailKey("hardware.stop", e.value(), "is not accepted (" + e.field() + ")", e.accepted());
  }
}

void CheckHardwareAgainstArm(const Reader& r, const HardwareSpec& h,
                             const std::vector<double>& torque_limits,
                             const std::function<std::string(int)>& torque_key, double guard_period,
                             const std::vector<double>& start_speed) {
  // A file with a hardware section claims the scenario runs on that
  // hardware: what the guard and the controller assume must be what the
  // amplifiers and the loop can do.
  for (int j = 0; j < static_cast<int>(h.axes.size()); ++j) {
    const drivers::GalilAxisScaling& a = h.axes[j];
    const std::string path = Index("hardware.axes", j);
    // The clamp acts on volts = direction tau / (Nm/V) + voltage_offset, so
    // the torque the axis makes in its weaker direction is (limit - |offset|) Nm/V.
    const double volts = a.voltage_limit - std::abs(a.voltage_offset);
    const double most = volts * a.torque_per_volt();
    const double needed = torque_limits[j];
    if (!(most >= needed)) {
      // Rounded up to 0.1 mV (the DAC's resolution is 0.3 mV).
      const double volts_needed =
          std::ceil((needed / a.torque_per_volt() + std::abs(a.voltage_offset)) * 1e4) / 1e4;
      std::string remedy = volts_needed <= drivers::kGalilMaxVolts
                               ? "voltage_limit >= " + FormatNumber(volts_needed) + " V, "
                               : std::string();
      r.FailCombination(
          path + ".voltage_limit", FormatNumber(a.voltage_limit),
          "makes at most " + FormatNumber(most) + " Nm on joint " + std::to_string(j + 1) +
              " ((voltage_limit " + FormatNumber(a.voltage_limit) + " V - |voltage_offset| " +
              FormatNumber(std::abs(a.voltage_offset)) + " V) x amplifier_gain " +
              FormatNumber(a.amplifier_gain) + " A/V x torque_constant " +
              FormatNumber(a.torque_constant) + " Nm/A), less than " + torque_key(j) + " = " +
              FormatNumber(needed) + " Nm: the guard would plan torques the amplifier cannot make",
          "axes that cover the torque limit: " + remedy +
              "a larger amplifier_gain or torque_constant, or " + torque_key(j) +
              " <= " + FormatNumber(most) + " Nm",
          {path + ".voltage_limit", path + ".amplifier_gain", path + ".torque_constant", path,
           torque_key(j)});
    }
  }
  if (!(h.period <= guard_period)) {
    r.FailCombination("hardware.period", FormatNumber(h.period),
                      "is longer than guard.period = " + FormatNumber(guard_period) +
                          " s: the guard would plan from measurements older than its sample",
                      "a servo period <= guard.period", {"hardware.period", "guard.period"});
  }
  if (std::any_of(start_speed.begin(), start_speed.end(), [](double v) { return v != 0.0; })) {
    std::string speeds;
    for (double v : start_speed) speeds += (speeds.empty() ? "" : ", ") + FormatNumber(v);
    std::string zeros;
    for (std::size_t j = 0; j < start_speed.size(); ++j) zeros += j == 0 ? "0" : ", 0";
    r.FailCombination(
        "initial_state.v", "[" + speeds + "]",
        "is not at rest, and the scenario has a hardware section",
        "[" + zeros + "]: on hardware the arm starts at rest (or no hardware section)",
        {"initial_state.v", "initial_state", "hardware"});
  }
}

void CheckHardware(const Reader& r, const Scenario& s) {
  const HardwareSpec& h = s.hardware;
  CheckHardwareSection(r, h);
  const HardwareControllerBrakeSpec& brake = h.controller_brake;
  CheckBounds(r, "hardware.controller_brake", ControllerBrakeFields(ControllerBrakeKeys::kTwoLink),
              brake);
  if (!h.given) return;
  const std::vector<double> start_speed =
      s.initial_state.on_reference
          ? std::vector<double>{0.0, 0.0}
          : std::vector<double>(s.initial_state.v.begin(), s.initial_state.v.end());
  CheckHardwareAgainstArm(
      r, h, std::vector<double>(s.limits.torque.begin(), s.limits.torque.end()),
      [](int j) { return Index("limits.torque", j); }, s.guard.period, start_speed);
  // The heartbeat must come at under half the brake's timeout (the driver
  // checks the controller's own WDT at start-up the same way).
  const double heartbeat_ms = h.heartbeat_every * h.period * 1e3;
  if (!(heartbeat_ms < 0.5 * brake.watchdog_ms)) {
    r.FailCombination(
        "hardware.controller_brake.watchdog_ms", FormatNumber(brake.watchdog_ms),
        "is too short for a heartbeat every " + FormatNumber(heartbeat_ms) +
            " ms (heartbeat_every x period): the heartbeat must come at under "
            "half of it",
        "watchdog_ms > " + FormatNumber(2.0 * heartbeat_ms) +
            " ms, or a smaller hardware.heartbeat_every",
        {"hardware.controller_brake.watchdog_ms", "hardware.heartbeat_every", "hardware.period"});
  }
  // The guard's stops end on its margin-limits: with the controller-brake
  // condition they must lie inside the brake's targets.
  if (s.guard.enabled && brake.guard_keeps && !(s.guard.margin >= brake.margin)) {
    r.FailCombination(
        "guard.margin", FormatNumber(s.guard.margin),
        "is less than hardware.controller_brake.margin = " + FormatNumber(brake.margin) +
            " rad: the guard's stops would end beyond the controller brake's "
            "targets, where it cannot hold the arm",
        "guard.margin >= hardware.controller_brake.margin, or guard_keeps: false",
        {"guard.margin", "hardware.controller_brake.margin",
         "hardware.controller_brake.guard_keeps"});
  }
}

}  // namespace armguard::cli
