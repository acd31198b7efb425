#pragma once
/// @file
/// The instruments the simulation and the hardware diagrams attach to a run,
/// the same way in both: the recorder (columns LogColumnNames(), through a
/// log mux of the arm's state, the raw reference, the guarded reference, the
/// torque and the mode) and the run monitor (metrics as the run goes).
///
///   arm state (4) ------+--> log mux --> recorder (CSV streamed)
///   reference value (2) |
///   controller desired (6), torque (2), mode (1)
///   arm state, reference (stacked), controller desired, torque, mode,
///   statistics --> run monitor

#include "armguard/diagrams/run_monitor.h"
#include "armguard/diagrams/simulation_diagram.h"
#include "armguard/systems/framework/diagram_builder.h"

namespace armguard::diagrams {

/// The blocks AddRunInstruments() added (owned by the builder's diagram).
struct RunInstruments {
  const systems::Recorder* recorder = nullptr;  ///< the log, "recorder"
  const RunMonitor* monitor = nullptr;          ///< the run's metrics
};

/// Adds the recorder ("recorder", every `log_period` s, or at every check
/// when 0) and the run monitor for `run` (limits, metrics, guard period), wired to
/// `arm_state` (the plant's or the driver's state output), `reference` and
/// the controller subdiagram `controller`. Their buffers are reserved for
/// `longest_run` seconds, so that the run allocates nothing for them.
RunInstruments AddRunInstruments(systems::DiagramBuilder* builder, const SimulationOptions& run,
                                 const systems::OutputPort& arm_state,
                                 const systems::TrajectorySource& reference,
                                 const systems::Diagram& controller, double log_period,
                                 double longest_run);

}  // namespace armguard::diagrams
