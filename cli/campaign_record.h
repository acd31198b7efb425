#pragma once
/// @file
/// What a campaign records of each run, and the totals over the runs: the
/// rows of campaign.csv (written one at a time in index order, and read
/// back by `campaign --resume` and `campaign merge`), the totals and the
/// list of failing runs in campaign.json, and which runs a shard holds. One
/// place for the format, so that a resumed campaign and a merge of shards
/// write what an uninterrupted whole campaign does.

#include <array>
#include <cstdint>
#include <fstream>
#include <functional>
#include <istream>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "armguard/cli/run_scenario.h"

namespace armguard::cli {

/// Which of a campaign's runs one process runs: shard `index` of `of`.
/// Shard 0 of 1 is the whole campaign.
struct CampaignShard {
  long long index = 0;
  long long of = 1;
  bool whole() const { return of == 1; }
};

/// "I/K", as --shard takes it.
std::string ShardName(const CampaignShard& shard);
/// Parses --shard's "I/K" (integers, 0 <= I < K <= count). Throws
/// std::invalid_argument naming the value and what is accepted.
CampaignShard ParseShard(const std::string& text, long long count);

/// The most runs a campaign may have (--count): ShardRuns() multiplies a
/// shard's number by the count in 64 bits.
inline constexpr long long kMaxCampaignRuns = 1000000000;

/// Runs first .. end - 1.
struct RunRange {
  long long first = 0;
  long long end = 0;
  long long size() const { return end - first; }
};

/// The runs of `shard` in a campaign of `count` runs: floor(I N / K) ..
/// floor((I + 1) N / K) - 1, so the shards are contiguous, adjacent in
/// order, cover every run once, and differ in size by at most one run.
/// Requires 0 <= I < K <= count <= kMaxCampaignRuns.
RunRange ShardRuns(long long count, const CampaignShard& shard);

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

/// `text` as a CSV field: as it is, or quoted (quotes doubled) when it
/// holds a comma, a quote or a line break.
std::string CsvQuoted(const std::string& text);
/// The fields of the next CSV record of `in` (quoted fields may hold
/// commas, quotes and newlines); false at the end of the input.
bool ReadCsvFields(std::istream& in, std::vector<std::string>* fields);
/// The RunStatus ToString() names `name`; throws std::invalid_argument
/// saying what is accepted.
RunStatus RunStatusNamed(const std::string& name);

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

/// Reads a campaign.csv at `path`: its first line must be `header` (else
/// std::invalid_argument saying `accepted`), then records read by
/// `read_record` whose indices run from `first` in order, each passed to
/// `each`. Every error names the file. One reader for the two-joint and the
/// chain campaign's files (chain_campaign_record.h).
template <class Row>
void ReadCampaignCsvInOrder(const std::string& path, long long first, const std::string& header,
                            const std::string& accepted, bool (*read_record)(std::istream&, Row*),
                            const std::function<void(Row&&)>& each) {
  std::ifstream csv(path);
  if (!csv) throw std::invalid_argument(path + " cannot be read");
  std::string line;
  std::getline(csv, line);
  if (line + "\n" != header) {
    throw std::invalid_argument(path + " does not start with " + accepted + "'s header; " +
                                "accepted: " + accepted + " this version wrote");
  }
  long long expected = first;
  try {
    while (true) {
      Row row;
      if (!read_record(csv, &row)) break;
      if (row.index != expected) {
        throw std::invalid_argument("record " + std::to_string(row.index) + " where record " +
                                    std::to_string(expected) + " belongs");
      }
      ++expected;
      each(std::move(row));
    }
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

/// Reads campaign.csv at `path` (its header, then records in index order
/// from `first`), calling `each` for every record. Throws
/// std::invalid_argument naming the file and the record that is not what
/// CampaignCsvRecord() writes or breaks the order.
void ReadCampaignCsv(const std::string& path, long long first,
                     const std::function<void(CampaignRow&&)>& each);

/// The name of run `index`'s scenario file in failing/: run_000042.yaml.
std::string FailingName(long long index);

/// Totals and worst cases over the runs, and the failing runs, in index
/// order (Add() them in that order).
class CampaignTotals {
 public:
  /// campaign.json names the failing scenarios failing/run_<i>.yaml,
  /// relative to the campaign's folder (so that a folder can be moved, and
  /// a merge of shards names them as the whole campaign does).
  explicit CampaignTotals(std::uint64_t seed);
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
  long long runs_ = 0, safe_ = 0, collision_ = 0, torque_ = 0, failing_files_ = 0;
  double worst_distance_;  // +inf until a run measured one
  double worst_ratio_ = 0.0;
  double worst_guard_us_;  // NaN until a run timed a guard sample
  long long guard_samples_ = 0, brake_samples_ = 0, limit_samples_ = 0;
  nlohmann::ordered_json failing_ = nlohmann::ordered_json::array();
};

/// What campaign.json says a campaign (or a shard of one) is and how far it
/// got, besides the totals.
// Its implicit moves are noexcept (nlohmann::json's move is); clang-tidy
// sees the json's internal assertions as throwing.
// NOLINTNEXTLINE(bugprone-exception-escape)
struct CampaignState {
  std::uint64_t seed = 0;
  long long count = 0;                   ///< runs of the whole campaign
  CampaignShard shard;                   ///< "shard" in campaign.json; absent for the whole
  std::string version;                   ///< the armguard that wrote it (ArmguardVersion())
  std::string base;                      ///< the base scenario's path, or "(default campaign base)"
  nlohmann::ordered_json base_scenario;  ///< ScenarioJson(base)
  long long finished = 0;                ///< runs finished (from the shard's first)
  bool interrupted = false;
  int threads = 1;
  double wall_s = 0.0;  ///< for a merge, the shards' sum
};

/// Where two base scenarios (ScenarioJson) differ: "" when they are the
/// same (objects compared key by key, in any order), else the first
/// difference, e.g. "guard.torque_reserve = 0.05 against 0.06".
std::string BaseScenarioDifference(const nlohmann::ordered_json& mine,
                                   const nlohmann::ordered_json& theirs);

/// campaign.json. `shards`, when not null, is what a merge adds: which
/// folders it merged.
nlohmann::ordered_json CampaignJson(const CampaignState& state, const CampaignTotals& totals,
                                    const nlohmann::ordered_json& shards = nullptr);

/// Reads DIR/campaign.json's CampaignState. Throws std::invalid_argument
/// naming the file and the field that is missing or not what CampaignJson()
/// writes.
CampaignState ReadCampaignState(const std::string& dir);

}  // namespace armguard::cli
