#include "armguard/cli/stop_signals.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstddef>

namespace armguard::cli {
namespace {

std::atomic<int> signals_received{0};
std::atomic<int> first_signal_number{0};
// What the handler says, set before it is installed.
std::atomic<const StopMessages*> messages{&kHardwareStopMessages};
struct sigaction previous_int {};
struct sigaction previous_term {};

// write(2) of a NUL-terminated string (the length counted here: strlen is
// not on POSIX's list of async-signal-safe functions).
void WriteMessage(const char* text) {
  std::size_t length = 0;
  while (text[length] != '\0') ++length;
  [[maybe_unused]] const ssize_t n = write(STDERR_FILENO, text, length);
}

// Async-signal-safe only: atomics, write(2), sigaction(2).
void OnStopSignal(int signal_number) {
  int none = 0;
  first_signal_number.compare_exchange_strong(none, signal_number);
  const int count = signals_received.fetch_add(1) + 1;
  const StopMessages* said = messages.load();
  if (count == 1) {
    WriteMessage(said->first);
  } else {
    WriteMessage(said->second);
    // A third signal ends the process the usual way.
    sigaction(SIGINT, &previous_int, nullptr);
    sigaction(SIGTERM, &previous_term, nullptr);
  }
}

}  // namespace

const StopMessages kHardwareStopMessages = {
    "\narmguard: stop requested: bringing the arm to rest before the motors go off "
    "(interrupt again to turn the motors off at once)\n",
    "\narmguard: second interrupt: motors off at once (the arm is not braked)\n"};
const StopMessages kSimulationStopMessages = {
    "\narmguard: stop requested: the run ends at the next sample, its files kept up to there "
    "(interrupt again to end it at once)\n",
    "\narmguard: second interrupt: the next one ends the process\n"};
const StopMessages kCampaignStopMessages = {
    "\narmguard: stop requested: the runs in progress finish and every finished run is kept "
    "(continue with --resume)\n",
    "\narmguard: second interrupt: the next one ends the process (the runs in progress "
    "are lost)\n"};

StopSignals::StopSignals(const StopMessages& said) {
  signals_received = 0;
  first_signal_number = 0;
  messages = &said;
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // the loop's blocking calls go on
  sigaction(SIGINT, &action, &previous_int);
  sigaction(SIGTERM, &action, &previous_term);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
}

int StopSignals::count() { return signals_received.load(); }

int StopSignals::first_signal() { return first_signal_number.load(); }

const char* SignalName(int signal_number) {
  switch (signal_number) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "signal";
  }
}

}  // namespace armguard::cli
