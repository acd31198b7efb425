#pragma once
/// @file
/// Reading a run's log.csv back (plots, tests, the paper table). The log's
/// columns are fixed by issue 5:
///   t,q1,q2,v1,v2,qd1,qd2,qr1,qr2,vr1,vr2,ar1,ar2,tau1,tau2,mode
/// `mode` is TRACK / LIMIT / BRAKE / OFF (a numeric code is accepted too).

#include <array>
#include <string>
#include <vector>

namespace armguard::cli {

/// The header row of log.csv, without the line end.
extern const char* const kLogHeader;

/// The guard's mode as logged.
enum class LogMode {
  kTrack = 0,  ///< TRACK: the guard follows the reference
  kLimit = 1,  ///< LIMIT: the guard's optimised step
  kBrake = 2,  ///< BRAKE: the guard's verified stop
  kOff = 3     ///< OFF: no guard, the raw reference
};

/// "TRACK", "LIMIT", "BRAKE", "OFF".
const char* ToString(LogMode mode);

/// One row of log.csv.
struct LogRow {
  double t = 0.0;                  ///< time, s
  std::array<double, 2> q{},       ///< measured (plant) position, rad
      v{},                         ///< measured velocity, rad/s
      qd{},                        ///< raw reference position, rad
      qr{},                        ///< guarded (desired) position, rad
      vr{},                        ///< guarded velocity, rad/s
      ar{},                        ///< guarded acceleration, rad/s^2
      tau{};                       ///< commanded torque, Nm
  LogMode mode = LogMode::kTrack;  ///< the controller's mode
};

/// Reads log.csv; throws std::runtime_error naming the file and line when
/// the header differs from kLogHeader or a row does not parse.
std::vector<LogRow> ReadLogCsv(const std::string& path);

}  // namespace armguard::cli
