#pragma once
/// @file
/// The sections of a scenario file, internal to the parser: each Read*
/// takes its section's node (undefined when the file leaves the section
/// out or writes it empty) and fills its part of the scenario with the
/// file's values and the defaults, checking types and shapes only; the
/// Check* functions judge the resolved values (ranges through the library's
/// validators where it has them, and the rules that tie sections together),
/// so that scenarios built in code meet the same rules.

#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "armguard/cli/scenario.h"
#include "armguard/cli/scenario_reader.h"

namespace armguard::cli {

/// arm (before limits: a preset gives the default limits too).
void ReadArm(Reader& r, const YAML::Node& node, Scenario* s);
void ReadLimits(Reader& r, const YAML::Node& node, Scenario* s);
void ReadReference(Reader& r, const YAML::Node& node, Scenario* s);
/// guard (after arm: the payload interval defaults to the arm's payload).
void ReadGuard(Reader& r, const YAML::Node& node, Scenario* s);
/// controller (after arm: its payload defaults to the arm's).
void ReadController(Reader& r, const YAML::Node& node, Scenario* s);
void ReadSimulation(Reader& r, const YAML::Node& node, Scenario* s);
void ReadInitialState(Reader& r, const YAML::Node& node, Scenario* s);
/// The hardware section of an arm of `joints` joints (its axes list has one
/// per joint; *h holds the defaults); controller_brake: the section may
/// have a controller_brake (the two-link arm's brake program).
void ReadHardware(Reader& r, const YAML::Node& node, int joints, ControllerBrakeKeys brake_keys,
                  HardwareSpec* h);

/// Every rule on the resolved scenario, the hardware section's included.
void CheckScenario(const Reader& r, const Scenario& s);
/// The hardware section's rules (CheckScenario calls it last).
void CheckHardware(const Reader& r, const Scenario& s);
/// The rules on the section alone, for any number of joints: the address,
/// the ranges, the axes' and the driver's validators, the stop.
void CheckHardwareSection(const Reader& r, const HardwareSpec& h);
/// The rules that tie a section the file has to the arm (any number of
/// joints): each axis makes its joint's torque limit (`torque_key(j)` names
/// the limit's key), the servo period is at most the guard's, the arm
/// starts at rest (`start_speed` is the initial state's, all zero when
/// started on the reference).
void CheckHardwareAgainstArm(const Reader& r, const HardwareSpec& h,
                             const std::vector<double>& torque_limits,
                             const std::function<std::string(int)>& torque_key, double guard_period,
                             const std::vector<double>& start_speed);
/// The hardware section written with every key (controller_brake: with
/// the two-link arm's brake program's); without a section in the file, as
/// comment lines (the defaults `armguard hardware` uses), so that the text
/// reads back to a scenario without one.
void WriteHardware(const HardwareSpec& h, ControllerBrakeKeys brake_keys, std::ostream& stream);

}  // namespace armguard::cli
