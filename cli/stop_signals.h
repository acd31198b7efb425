#pragma once
/// @file
/// SIGINT and SIGTERM during a hardware run (docs/drivers.md, "Stops"): the
/// first asks for a controlled stop (the guard brings the arm to rest, then
/// the motors go off: IEC 60204-1 category 1), the second for the motors
/// off at once (category 0); a third one kills the process as usual.
/// During a campaign the first ends it after the runs in progress, during a
/// simulation at the next sample.

namespace armguard::cli {

/// What the handler writes to stderr on the first signal and on the
/// second (static strings: it runs in a signal handler).
struct StopMessages {
  const char* first;
  const char* second;
};
/// `armguard hardware`: a controlled stop, then the motors off at once.
extern const StopMessages kHardwareStopMessages;
/// `armguard simulate`: the run ends at the next sample.
extern const StopMessages kSimulationStopMessages;
/// `armguard campaign`: the runs in progress finish.
extern const StopMessages kCampaignStopMessages;

/// Installs the handlers for its lifetime and restores the previous ones
/// when it goes. One at a time; `said` (which must outlive it) is what the
/// handler says.
class StopSignals {
 public:
  explicit StopSignals(const StopMessages& said);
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
