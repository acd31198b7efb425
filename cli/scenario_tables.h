#pragma once
/// @file
/// The fields of each section of a scenario file that has a regular shape
/// (scenario_fields.h says what a field holds). The order of a table is the
/// order ScenarioToYaml writes and the summary reports. The arm, the limits,
/// the reference, the initial state and the list of hardware axes have
/// shapes of their own and are read and written by hand
/// (scenario_sections.h, scenario_writer.cc); each axis of the list is a
/// table's.

#include "armguard/cli/scenario.h"
#include "armguard/cli/scenario_fields.h"
#include "armguard/drivers/galil/galil_axis_scaling.h"

namespace armguard::cli {

/// guard: judged by safety::Validate(GuardSettings).
const Fields<GuardSpec>& GuardFields();
/// controller: the file's own ranges.
const Fields<ControllerSpec>& ControllerFields();
/// simulation: the file's own ranges (log_period is checked by hand against
/// the duration).
const Fields<SimulationSpec>& SimulationFields();
/// hardware's own keys (the axes, stop, start and controller_brake below).
const Fields<HardwareSpec>& HardwareFields();
/// One map of hardware.axes: judged by drivers::Validate(GalilAxisScaling).
const Fields<drivers::GalilAxisScaling>& AxisFields();
/// hardware.stop: judged by diagrams::Validate(HardwareOptions).
const Fields<HardwareStopSpec>& StopFields();
/// hardware.start: judged by drivers::Validate(GalilArmDriverOptions).
const Fields<HardwareStartSpec>& StartFields();
/// hardware.controller_brake: the file's own ranges.
const Fields<HardwareControllerBrakeSpec>& ControllerBrakeFields(ControllerBrakeKeys keys);

}  // namespace armguard::cli
