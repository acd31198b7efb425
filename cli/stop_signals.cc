#include "armguard/cli/stop_signals.h"

#include <unistd.h>

#include <atomic>
#include <csignal>

namespace armguard::cli {
namespace {

std::atomic<int> signals_received{0};
std::atomic<int> first_signal_number{0};
struct sigaction previous_int {};
struct sigaction previous_term {};

// Async-signal-safe only: atomics, write(2), sigaction(2).
void OnStopSignal(int signal_number) {
  int none = 0;
  first_signal_number.compare_exchange_strong(none, signal_number);
  const int count = signals_received.fetch_add(1) + 1;
  if (count == 1) {
    static const char kFirst[] =
        "\narmguard: stop requested: bringing the arm to rest before the motors go off "
        "(interrupt again to turn the motors off at once)\n";
    [[maybe_unused]] const ssize_t n = write(STDERR_FILENO, kFirst, sizeof(kFirst) - 1);
  } else {
    static const char kSecond[] =
        "\narmguard: second interrupt: motors off at once (the arm is not braked)\n";
    [[maybe_unused]] const ssize_t n = write(STDERR_FILENO, kSecond, sizeof(kSecond) - 1);
    // A third signal ends the process the usual way.
    sigaction(SIGINT, &previous_int, nullptr);
    sigaction(SIGTERM, &previous_term, nullptr);
  }
}

}  // namespace

StopSignals::StopSignals() {
  signals_received = 0;
  first_signal_number = 0;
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
