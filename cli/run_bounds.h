#pragma once
/// @file
/// What a scenario may ask of a run, so that a file `check` accepts runs to
/// completion in bounded time and memory on a workstation (issue 10). Each
/// bound is stated in the message that enforces it, with the way round it
/// where there is one (a long reference goes in a CSV file).

#include <cstddef>

namespace armguard::cli {

/// The longest simulated run, s: at the simulation's 1 ms check interval
/// 10^7 checks, and about as many steps on the Simbody plant in contact,
/// some 20 min of wall time.
inline constexpr double kMostDuration = 1e4;
/// Rows of log.csv (duration / log_period): about 250 MB of CSV, and the
/// plots still drawn in seconds.
inline constexpr double kMostLogRows = 1e6;
/// Guard samples in a run (duration / guard.period): the guard's
/// per-sample statistics keep one time each (8 MB).
inline constexpr double kMostGuardSamples = 1e6;
/// The shortest guard period, s: ten times the servo rate. The guard's
/// worst sample takes about a millisecond; a faster guard cannot be paced.
inline constexpr double kShortestGuardPeriod = 1e-4;
/// The strongest gravity, m/s^2 (ten times the Earth's): beyond it the
/// arm's fall makes the dynamics so fast that the integrator stalls.
inline constexpr double kMostGravity = 100.0;
/// Knots of a reference written in the scenario file; longer references
/// (recorded trajectories) go in a CSV file (reference type csv).
inline constexpr std::size_t kMostKnots = 10000;
/// The largest scenario file, bytes: 10^4 knots fit many times over.
inline constexpr std::size_t kMostScenarioBytes = 1 << 20;
/// Rows of a CSV reference (about 80 MB of CSV, 200 MB once loaded).
inline constexpr std::size_t kMostCsvRows = 2000000;

}  // namespace armguard::cli
