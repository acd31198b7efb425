#pragma once
/// @file
/// SIGINT and SIGTERM during a hardware run (docs/drivers.md, "Stops"): the
/// first asks for a controlled stop (the guard brings the arm to rest, then
/// the motors go off: IEC 60204-1 category 1), the second for the motors
/// off at once (category 0); a third one kills the process as usual.
/// During a campaign the first ends it after the runs in progress.

namespace armguard::cli {

/// Installs the handlers for its lifetime and restores the previous ones
/// when it goes. One at a time.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  /// Signals received since construction (any thread may ask).
  static int count();
  /// The first signal's number (0 when none came), e.g. for the summary.
  static int first_signal();
};

/// "SIGINT", "SIGTERM", or "signal N".
const char* SignalName(int signal_number);

}  // namespace armguard::cli
