#pragma once
/// @file
/// The sections of a scenario file, internal to the parser: each Read*
/// takes its section's node (undefined when the file leaves the section
/// out or writes it empty) and fills its part of the scenario with the
/// file's values and the defaults, checking types and shapes only; the
/// Check* functions judge the resolved values (ranges through the library's
/// validators where it has them, and the rules that tie sections together),
/// so that scenarios built in code meet the same rules.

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
void ReadHardware(Reader& r, const YAML::Node& node, Scenario* s);

/// Every rule on the resolved scenario, the hardware section's included.
void CheckScenario(const Reader& r, const Scenario& s);
/// The hardware section's rules (CheckScenario calls it last).
void CheckHardware(const Reader& r, const Scenario& s);

}  // namespace armguard::cli
