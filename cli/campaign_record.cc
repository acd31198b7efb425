#include "armguard/cli/campaign_record.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "armguard/cli/scenario_parser.h"
#include "armguard/cli/version.h"

namespace armguard::cli {

namespace {

// The columns, in order: one list for the header, the writer and the reader.
const char* const kColumns[] = {"index",
                                "kind",
                                "plane",
                                "period",
                                "payload",
                                "guard_payload_lo",
                                "guard_payload_hi",
                                "controller_payload",
                                "status",
                                "collisions",
                                "min_limit_distance1",
                                "min_limit_distance2",
                                "max_torque_ratio1",
                                "max_torque_ratio2",
                                "rms_tracking_error",
                                "max_plan_error1",
                                "max_plan_error2",
                                "guard_samples",
                                "track",
                                "limit",
                                "brake",
                                "faults",
                                "guard_time_us_median",
                                "guard_time_us_max",
                                "boxes_max",
                                "steps",
                                "wall_s",
                                "error"};
constexpr std::size_t kColumnCount = std::size(kColumns);

// A number, or nothing where it is not defined.
std::string Number(double x) { return std::isfinite(x) ? FormatNumber(x) : std::string(); }
// A count, or nothing where it was not measured (< 0).
std::string Count(long c) { return c >= 0 ? std::to_string(c) : std::string(); }

}  // namespace

std::string CsvQuoted(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) {
    quoted += c;
    if (c == '"') quoted += '"';
  }
  return quoted + "\"";
}

RunStatus RunStatusNamed(const std::string& name) {
  for (RunStatus s : {RunStatus::kSafe, RunStatus::kCollision, RunStatus::kTorqueExceeded,
                      RunStatus::kFailed, RunStatus::kInterrupted}) {
    if (name == ToString(s)) return s;
  }
  throw std::invalid_argument("is not a run status (safe, collision, torque_exceeded, failed)");
}

bool ReadCsvFields(std::istream& in, std::vector<std::string>* fields) {
  fields->clear();
  int c = in.get();
  if (c == std::char_traits<char>::eof()) return false;
  std::string field;
  bool quoted = false;
  for (; c != std::char_traits<char>::eof(); c = in.get()) {
    if (quoted) {
      if (c == '"') {
        if (in.peek() == '"') {
          field += static_cast<char>(in.get());
        } else {
          quoted = false;
        }
      } else {
        field += static_cast<char>(c);
      }
    } else if (c == '"' && field.empty()) {
      quoted = true;
    } else if (c == ',') {
      fields->push_back(field);
      field.clear();
    } else if (c == '\n') {
      break;
    } else {
      field += static_cast<char>(c);
    }
  }
  fields->push_back(field);
  return true;
}

std::string ShardName(const CampaignShard& shard) {
  return std::to_string(shard.index) + "/" + std::to_string(shard.of);
}

CampaignShard ParseShard(const std::string& text, long long count) {
  const auto whole_number = [](std::string_view digits, long long* value) {
    const auto end = digits.data() + digits.size();
    const auto result = std::from_chars(digits.data(), end, *value);
    return !digits.empty() && result.ec == std::errc() && result.ptr == end;
  };
  const std::size_t slash = text.find('/');
  CampaignShard shard;
  if (slash == std::string::npos ||
      !whole_number(std::string_view(text).substr(0, slash), &shard.index) ||
      !whole_number(std::string_view(text).substr(slash + 1), &shard.of) || shard.index < 0 ||
      shard.of < 1 || shard.index >= shard.of || shard.of > count) {
    throw std::invalid_argument("--shard = '" + text + "' is not accepted; accepted: I/K, " +
                                "integers with 0 <= I < K <= the count (" + std::to_string(count) +
                                "), e.g. 0/" + std::to_string(std::min(count, 8LL)));
  }
  return shard;
}

RunRange ShardRuns(long long count, const CampaignShard& shard) {
  if (!(shard.of >= 1 && shard.of <= count && shard.index >= 0 && shard.index < shard.of &&
        count <= kMaxCampaignRuns)) {
    throw std::invalid_argument("shard " + std::to_string(shard.index) + "/" +
                                std::to_string(shard.of) + " of " + std::to_string(count) +
                                " runs; accepted: I/K with 0 <= I < K <= the count <= 10^9");
  }
  return {shard.index * count / shard.of, (shard.index + 1) * count / shard.of};
}

std::string CampaignCsvHeader() {
  std::string header;
  for (std::size_t k = 0; k < kColumnCount; ++k)
    header += (k ? "," : "") + std::string(kColumns[k]);
  return header + "\n";
}

std::string CampaignCsvRecord(const CampaignRow& row) {
  const RunResult& r = row.result;
  std::vector<std::string> f;
  f.reserve(kColumnCount);
  f.push_back(std::to_string(row.index));
  f.push_back(CsvQuoted(row.kind));
  if (row.drawn) {
    const DrawnFigures& d = *row.drawn;
    f.insert(f.end(), {d.vertical ? "vertical" : "horizontal", Number(d.period), Number(d.payload),
                       Number(d.guard_payload[0]), Number(d.guard_payload[1]),
                       Number(d.controller_payload)});
  } else {
    f.insert(f.end(), 6, "");
  }
  f.insert(f.end(), {ToString(r.status),
                     std::to_string(r.collisions.size()),
                     Number(r.min_limit_distance[0]),
                     Number(r.min_limit_distance[1]),
                     Number(r.max_torque_ratio[0]),
                     Number(r.max_torque_ratio[1]),
                     Number(r.rms_tracking_error),
                     Number(r.max_plan_error[0]),
                     Number(r.max_plan_error[1]),
                     std::to_string(r.guard.samples),
                     std::to_string(r.guard.track),
                     std::to_string(r.guard.limit),
                     std::to_string(r.guard.brake),
                     Count(r.guard.faults),
                     Number(r.guard.time_us_median),
                     Number(r.guard.time_us_max),
                     Count(r.guard.boxes_max),
                     std::to_string(r.simulation.steps),
                     Number(r.simulation.wall_s),
                     CsvQuoted(r.error)});
  std::string record;
  for (std::size_t k = 0; k < f.size(); ++k) record += (k ? "," : "") + f[k];
  return record + "\n";
}

bool ReadCampaignCsvRecord(std::istream& in, CampaignRow* row) {
  std::vector<std::string> f;
  if (!ReadCsvFields(in, &f)) return false;
  const std::string where = "campaign.csv record " + (f.empty() ? std::string("?") : f[0]);
  if (f.size() != kColumnCount) {
    throw std::invalid_argument(where + " has " + std::to_string(f.size()) + " fields; accepted: " +
                                std::to_string(kColumnCount) + " (" + CampaignCsvHeader() + ")");
  }
  std::size_t column = 0;
  const auto fail = [&](const std::string& why) {
    throw std::invalid_argument(where + ": " + kColumns[column] + " = '" + f[column] + "' " + why);
  };
  const auto number = [&](std::size_t k) {
    column = k;
    if (f[k].empty()) return std::numeric_limits<double>::quiet_NaN();
    double x = 0.0;
    const auto end = f[k].data() + f[k].size();
    const auto result = std::from_chars(f[k].data(), end, x);
    if (result.ec != std::errc() || result.ptr != end) fail("is not a number");
    return x;
  };
  const auto count = [&](std::size_t k) {
    column = k;
    if (f[k].empty()) return -1L;
    long c = 0;
    const auto end = f[k].data() + f[k].size();
    const auto result = std::from_chars(f[k].data(), end, c);
    if (result.ec != std::errc() || result.ptr != end || c < 0) fail("is not a count");
    return c;
  };
  CampaignRow r;
  r.index = count(0);
  r.kind = f[1];
  if (!f[2].empty()) {
    column = 2;
    if (f[2] != "vertical" && f[2] != "horizontal") fail("is not a plane (vertical, horizontal)");
    r.drawn =
        DrawnFigures{f[2] == "vertical", number(3), number(4), {number(5), number(6)}, number(7)};
  }
  RunResult& result = r.result;
  column = 8;
  try {
    result.status = RunStatusNamed(f[8]);
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
  result.collisions.resize(static_cast<std::size_t>(std::max(0L, count(9))));
  result.min_limit_distance = {number(10), number(11)};
  result.max_torque_ratio = {number(12), number(13)};
  result.rms_tracking_error = number(14);
  result.max_plan_error = {number(15), number(16)};
  result.guard.samples = count(17);
  result.guard.track = count(18);
  result.guard.limit = count(19);
  result.guard.brake = count(20);
  result.guard.faults = count(21);
  result.guard.time_us_median = number(22);
  result.guard.time_us_max = number(23);
  result.guard.boxes_max = count(24);
  result.simulation.steps = count(25);
  result.simulation.wall_s = number(26);
  result.error = f[27];
  *row = std::move(r);
  return true;
}

void ReadCampaignCsv(const std::string& path, long long first,
                     const std::function<void(CampaignRow&&)>& each) {
  ReadCampaignCsvInOrder<CampaignRow>(path, first, CampaignCsvHeader(), "a campaign.csv",
                                      &ReadCampaignCsvRecord, each);
}

std::string FailingName(long long index) {
  std::ostringstream name;
  name << "run_" << std::setw(6) << std::setfill('0') << index << ".yaml";
  return name.str();
}

CampaignTotals::CampaignTotals(std::uint64_t seed)
    : seed_(seed),
      worst_distance_(std::numeric_limits<double>::infinity()),
      worst_guard_us_(std::numeric_limits<double>::quiet_NaN()) {}

void CampaignTotals::Add(const CampaignRow& row) {
  const RunResult& r = row.result;
  ++runs_;
  switch (r.status) {
    case RunStatus::kSafe:
      ++safe_;
      break;
    case RunStatus::kCollision:
      ++collision_;
      break;
    case RunStatus::kTorqueExceeded:
      ++torque_;
      break;
    case RunStatus::kFailed:
    case RunStatus::kInterrupted:  // only hardware runs are interrupted
      break;
  }
  if (r.status != RunStatus::kSafe) {
    // A scenario that could not be drawn has no file to replay.
    const std::string file = "failing/" + FailingName(row.index);
    const auto or_null = [&](const std::string& text) {
      return row.drawn ? nlohmann::ordered_json(text) : nlohmann::ordered_json(nullptr);
    };
    failing_.push_back({{"index", row.index},
                        {"seed", seed_},
                        {"kind", row.kind},
                        {"status", ToString(r.status)},
                        {"error", r.error},
                        {"scenario", or_null(file)},
                        {"replay", or_null("armguard simulate " + file + " --out DIR")}});
    if (row.drawn) ++failing_files_;
  }
  if (r.status == RunStatus::kFailed) return;
  // fmin/fmax: an undefined figure (NaN) leaves the worst case as it is.
  worst_distance_ =
      std::fmin(worst_distance_, std::fmin(r.min_limit_distance[0], r.min_limit_distance[1]));
  worst_ratio_ = std::fmax(worst_ratio_, std::fmax(r.max_torque_ratio[0], r.max_torque_ratio[1]));
  worst_guard_us_ = std::fmax(worst_guard_us_, r.guard.time_us_max);
  guard_samples_ += r.guard.samples;
  brake_samples_ += r.guard.brake;
  limit_samples_ += r.guard.limit;
}

nlohmann::ordered_json CampaignTotals::TotalsJson() const {
  const auto finite_or_null = [](double x) {
    return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
  };
  return {{"runs", runs_},
          {"safe", safe_},
          {"unsafe", collision_ + torque_},
          {"collision", collision_},
          {"torque_exceeded", torque_},
          {"failed", failed()},
          {"worst_min_limit_distance", finite_or_null(worst_distance_)},
          {"worst_max_torque_ratio", worst_ratio_},
          {"worst_guard_time_us", finite_or_null(worst_guard_us_)},
          {"guard_samples", guard_samples_},
          {"guard_limit_samples", limit_samples_},
          {"guard_brake_samples", brake_samples_}};
}

std::string CampaignTotals::WorstCases() const {
  const auto n = [](double x, const char* unit) {
    return std::isfinite(x) ? FormatNumber(x) + unit : std::string("n/a");
  };
  return "worst min limit distance " + n(worst_distance_, " rad") + ", worst torque ratio " +
         FormatNumber(worst_ratio_) + ", worst guard time " + n(worst_guard_us_, " us");
}

std::string BaseScenarioDifference(const nlohmann::ordered_json& mine,
                                   const nlohmann::ordered_json& theirs) {
  const auto at = [](const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  };
  const std::function<std::string(const nlohmann::ordered_json&, const nlohmann::ordered_json&,
                                  const std::string&)>
      differ = [&](const nlohmann::ordered_json& a, const nlohmann::ordered_json& b,
                   const std::string& path) -> std::string {
    if (a.is_object() && b.is_object()) {
      for (const auto& [key, value] : a.items()) {
        if (!b.contains(key)) return at(path, key) + " = " + value.dump() + " against none";
        if (std::string d = differ(value, b.at(key), at(path, key)); !d.empty()) return d;
      }
      for (const auto& [key, value] : b.items()) {
        if (!a.contains(key)) return at(path, key) + " = none against " + value.dump();
      }
      return "";
    }
    if (a == b) return "";
    return (path.empty() ? std::string("the scenario") : path) + " = " + a.dump() + " against " +
           b.dump();
  };
  return differ(mine, theirs, "");
}

nlohmann::ordered_json CampaignJson(const CampaignState& state, const CampaignTotals& totals,
                                    const nlohmann::ordered_json& shards) {
  nlohmann::ordered_json json = {{"seed", state.seed}, {"count", state.count}};
  if (!state.shard.whole()) json["shard"] = {{"index", state.shard.index}, {"of", state.shard.of}};
  json["finished"] = state.finished;
  json["interrupted"] = state.interrupted;
  json["armguard_version"] = state.version;
  json["threads"] = state.threads;
  if (!shards.is_null()) json["shards"] = shards;
  json["base"] = state.base;
  json["wall_s"] = state.wall_s;
  json["runs_per_second"] =
      state.wall_s > 0 ? static_cast<double>(state.finished) / state.wall_s : 0.0;
  json["totals"] = totals.TotalsJson();
  json["failing"] = totals.failing();
  json["base_scenario"] = state.base_scenario;
  return json;
}

CampaignState ReadCampaignState(const std::string& dir) {
  const std::string path = dir + "/campaign.json";
  std::ifstream file(path);
  if (!file) throw std::invalid_argument(path + " cannot be read");
  nlohmann::ordered_json json;
  try {
    json = nlohmann::ordered_json::parse(file);
  } catch (const std::exception& e) {
    throw std::invalid_argument(path + " is not JSON: " + e.what());
  }
  std::string field;
  try {
    CampaignState state;
    const auto get = [&](const char* key) -> const nlohmann::ordered_json& {
      field = key;
      return json.at(key);
    };
    state.seed = get("seed").get<std::uint64_t>();
    state.count = get("count").get<long long>();
    if (json.contains("shard")) {
      state.shard.index = get("shard").at("index").get<long long>();
      state.shard.of = get("shard").at("of").get<long long>();
    }
    state.finished = get("finished").get<long long>();
    state.interrupted = get("interrupted").get<bool>();
    state.version = get("armguard_version").get<std::string>();
    state.threads = get("threads").get<int>();
    state.base = get("base").get<std::string>();
    state.wall_s = get("wall_s").get<double>();
    state.base_scenario = get("base_scenario");
    return state;
  } catch (const nlohmann::ordered_json::exception& e) {
    throw std::invalid_argument(path + ": \"" + field + "\" is missing or not what campaign " +
                                "writes (" + e.what() + ")");
  }
}

}  // namespace armguard::cli
