#pragma once
/// @file
/// Recorder: a log sink that keeps (time, input vector) samples, per step
/// or per period, in its Context, and optionally streams them to a CSV file
/// as they are taken (flushed at least every flush_interval of wall time and
/// when the log closes, so that an interrupted run keeps its rows up to the
/// interruption, or up to flush_interval before it when the process is
/// killed).
///
///   "input" (n) -> Recorder
///   record: the VectorLog; publish event per step or periodic.

#include <chrono>
#include <cstddef>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "armguard/systems/framework/leaf_system.h"

namespace armguard::systems {

/// The samples a Recorder took: times[k] and row k of the data.
struct VectorLog {
  int width = 0;                       ///< values per sample (the input's size)
  std::vector<double> times;           ///< s, one per sample
  std::vector<double> data;            ///< row major, width values per sample
  std::shared_ptr<std::ofstream> csv;  ///< open while streaming
  std::string row;  ///< the CSV row being written (reused: no allocation per row)
  /// When the CSV file was last flushed (the epoch: never, so the first row
  /// is flushed at once).
  std::chrono::steady_clock::time_point flushed{};

  /// Number of samples taken.
  int num_samples() const { return static_cast<int>(times.size()); }
  /// Column `column` of sample `sample` (no bounds check).
  double value(int sample, int column) const {
    return data[static_cast<std::size_t>(sample) * width + column];
  }
  /// Sample k as a vector (a view of `data`).
  Eigen::Map<const Eigen::VectorXd> sample(int k) const {
    return {data.data() + static_cast<std::ptrdiff_t>(k) * width, width};
  }
};

/// What a Recorder logs, how often, and where it streams it.
struct RecorderSettings {
  /// 0 logs after every integrator step (and at initialization); > 0 logs at
  /// t = k * period.
  double period = 0.0;
  /// Column names for the CSV header after "t"; empty = "u0", "u1", ...
  std::vector<std::string> column_names;
  /// When not empty, rows are appended to this CSV file as they are logged.
  std::string csv_path;
  /// Wall seconds between flushes of csv_path (0: after every row). The
  /// file is also flushed when the log closes (the Context is destroyed,
  /// on every exit path that unwinds). Flushing row by row cost a third of
  /// the paper's run on the analytic plant (run_benchmark.cc); every 0.1 s
  /// costs nothing and loses at most 0.1 s of rows to a SIGKILL.
  double flush_interval = 0.1;
  /// Per column, optional names of integer codes: when value_names[i] is not
  /// empty, a value k in [0, value_names[i].size()) of column i is written to
  /// the CSV as value_names[i][k] (e.g. a mode). The log in the Context keeps
  /// the number.
  std::vector<std::vector<std::string>> value_names;
  /// Samples to reserve room for up front: logging allocates nothing until
  /// the log grows beyond them.
  int reserve = 0;
  /// False: the samples are only streamed to csv_path, and the log in the
  /// Context stays empty, so that a run's memory does not grow with its
  /// length (a long run from the command line).
  bool keep_in_memory = true;
};

/// Logs its input (see the file comment).
class Recorder final : public LeafSystem {
 public:
  /// An input of `size` elements. Throws std::invalid_argument for a
  /// negative or non-finite period, or column / value names that do not
  /// match `size`. The CSV file is opened at the first sample, which throws
  /// std::runtime_error when it cannot be written.
  Recorder(int size, RecorderSettings settings = {});

  /// The samples taken so far in `context`.
  const VectorLog& GetLog(const Context& context) const;
  /// Writes the whole log as CSV (header "t,<columns>") to `path`; throws
  /// std::runtime_error naming the path when it cannot be written.
  void WriteCsv(const Context& context, const std::string& path) const;
  /// The CSV column names after "t" ("u0", "u1", ... unless given).
  const std::vector<std::string>& column_names() const { return columns_; }
  /// The settings it was made with.
  const RecorderSettings& settings() const { return settings_; }

 private:
  void Log(const Context& context) const;
  std::string HeaderRow() const;
  /// Appends ",<time>,<values...>\n" (no leading comma) to `row`.
  void AppendRow(std::string* row, double time, const double* values) const;

  RecorderSettings settings_;
  std::vector<std::string> columns_;
  int log_index_ = 0;
};

}  // namespace armguard::systems
