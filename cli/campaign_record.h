#pragma once
/// @file
/// What a campaign records of each run, and the totals over the runs: the
/// rows of campaign.csv (written one at a time in index order, and read
/// back by `campaign --resume`), the totals and the list of failing runs in
/// campaign.json. One place for the format, so that a resumed campaign
/// writes what an uninterrupted one does.

#include <array>
#include <cstdint>
#include <istream>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>

#include "armguard/cli/run_scenario.h"

namespace armguard::cli {

/// What campaign.csv says of a run's scenario, kept from the draw.
struct DrawnFigures {
  bool vertical = false;                  ///< gravity on (a vertical plane)
  double period = 0.0;                    ///< the guard's period, s
  double payload = 0.0;                   ///< the true payload, kg
  std::array<double, 2> guard_payload{};  ///< the guard's interval, kg
  double controller_payload = 0.0;        ///< the controller's model, kg
};

/// One run of a campaign.
struct CampaignRow {
  long long index = 0;
  std::string kind;                   ///< "vertical sinusoid, mismatch", ...
  std::optional<DrawnFigures> drawn;  ///< empty when drawing the scenario failed
  /// The run's result. Read back from campaign.csv it holds what the row
  /// says: the collisions' number (not their times), the figures, the
  /// error.
  RunResult result;
};

/// campaign.csv's first line, with its newline.
std::string CampaignCsvHeader();

/// `row` as one campaign.csv record, with its newline. A figure that is
/// not defined (no guard sample timed, no limit distance measured) is an
/// empty field, never nan or inf.
std::string CampaignCsvRecord(const CampaignRow& row);

/// Reads the next record of campaign.csv from `in` (quoted fields may hold
/// commas, quotes and newlines) into `row`; false at the end. Throws
/// std::invalid_argument naming the record and column when it is not one
/// CampaignCsvRecord() writes.
bool ReadCampaignCsvRecord(std::istream& in, CampaignRow* row);

/// The name of run `index`'s scenario file in failing/: run_000042.yaml.
std::string FailingName(long long index);

/// Totals and worst cases over the runs, and the failing runs, in index
/// order (Add() them in that order).
class CampaignTotals {
 public:
  /// `failing_dir` is what campaign.json names the failing scenarios in.
  CampaignTotals(std::uint64_t seed, std::string failing_dir);
  void Add(const CampaignRow& row);

  long long runs() const { return runs_; }
  long long safe() const { return safe_; }
  long long collision() const { return collision_; }
  long long torque_exceeded() const { return torque_; }
  long long failed() const { return runs_ - safe_ - collision_ - torque_; }
  long long failing_files() const { return failing_files_; }
  /// campaign.json "totals" (undefined worst cases are null).
  nlohmann::ordered_json TotalsJson() const;
  /// campaign.json "failing".
  const nlohmann::ordered_json& failing() const { return failing_; }
  /// One line of worst cases for the terminal ("n/a" where undefined).
  std::string WorstCases() const;

 private:
  std::uint64_t seed_;
  std::string failing_dir_;
  long long runs_ = 0, safe_ = 0, collision_ = 0, torque_ = 0, failing_files_ = 0;
  double worst_distance_;  // +inf until a run measured one
  double worst_ratio_ = 0.0;
  double worst_guard_us_;  // NaN until a run timed a guard sample
  long long guard_samples_ = 0, brake_samples_ = 0, limit_samples_ = 0;
  nlohmann::ordered_json failing_ = nlohmann::ordered_json::array();
};

}  // namespace armguard::cli
