#pragma once
/// @file
/// One hardware run (two-joint or N-joint) under stop_signals.h's handlers:
/// the first SIGINT or SIGTERM asks the run for a controlled stop, the
/// second for the motors off at once (docs/drivers.md, "Stops"), instead of
/// killing the process with the arm moving.

#include <exception>
#include <ostream>
#include <string>

#include "armguard/cli/stop_signals.h"

namespace armguard::cli {

/// Runs `run(*options)` into `*result` with the handlers installed and
/// `options->stop_requested` and `options->driver.power_off_requested`
/// answering them. A run that throws is reported on `err` ("armguard
/// hardware: the run failed: ...; what it wrote is in `writing`") and
/// false returned.
template <typename Options, typename Result>
bool RunStoppedBySignals(Options* options, Result (*run)(const Options&), Result* result,
                         std::ostream& err, const std::string& writing) {
  try {
    const StopSignals signals(kHardwareStopMessages);
    options->stop_requested = [] { return StopSignals::count() >= 1; };
    options->driver.power_off_requested = [] { return StopSignals::count() >= 2; };
    *result = run(*options);
    return true;
  } catch (const std::exception& e) {
    err << "armguard hardware: the run failed: " << e.what() << "; what it wrote is in " << writing
        << "\n";
    return false;
  }
}

}  // namespace armguard::cli
