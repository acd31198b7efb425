#pragma once
/// @file
/// The paper's simulated scenario (section 5; docs/method.md section 6) as
/// SimulationOptions: the arm, the limits (50) of each actuator capacity,
/// the reference (51)-(52) starting on it, 4 s of motion, and the list of
/// runs that reproduce Figs. 6-12 plus the guard-off run.

#include <string>
#include <vector>

#include "armguard/diagrams/simulation_diagram.h"
#include "armguard/multibody/arm_presets.h"

namespace armguard::diagrams {

/// The paper's scenario at one capacity, sample period T and lambda, guard
/// on: margin 1e-3 rad, no torque reserve (the controller's model is
/// exact), Simbody plant, default gains (kv = 20, kp = kv^2 / 4).
SimulationOptions PaperScenarioOptions(multibody::Capacity capacity, double period, double lambda);

/// The payload variant (Fig. 12): the arm carries `payload` kg; the guard
/// is safe for every payload in [payload_lower, payload_upper]; the
/// controller assumes the interval's middle with gains robust over it
/// (robust_gains.h, kv = 20); margin 0.02 rad and a 10 % torque reserve
/// leave room for the tracking error the mismatch causes.
SimulationOptions PaperPayloadOptions(multibody::Capacity capacity, double period, double lambda,
                                      double payload, double payload_lower, double payload_upper);

/// One run of the paper's results.
struct PaperRun {
  std::string name;           ///< file-name safe, e.g. "high_T0.2_lambda0"
  std::string description;    ///< one line for the table
  std::string figure;         ///< the paper's figures it corresponds to
  SimulationOptions options;  ///< what RunSimulation() runs
};

/// High and low capacity x T = 0.2, 0.01 s x lambda = 0, 0.5; payloads 0.8
/// and 1.3 kg (guard interval [0.8, 1.3], high capacity, T = 0.01 s,
/// lambda = 0.5); and the guard-off runs at both capacities.
std::vector<PaperRun> PaperRuns();

}  // namespace armguard::diagrams
