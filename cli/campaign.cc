#include "armguard/cli/campaign.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "armguard/cli/campaign_record.h"
#include "armguard/cli/commands.h"
#include "armguard/cli/run_folder.h"
#include "armguard/cli/scenario_parser.h"
#include "armguard/cli/stop_signals.h"
#include "armguard/cli/summary.h"
#include "armguard/multibody/arm_model.h"
#include "armguard/systems/controllers/robust_gains.h"

namespace armguard::cli {
namespace {

namespace fs = std::filesystem;

// SplitMix64 (Steele, Lea, Flood 2014): a tiny generator whose output is
// the same on every platform, unlike std:: distributions.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

class RunRandom {
 public:
  RunRandom(std::uint64_t seed, long long index)
      : state_(Mix(seed) ^ Mix(Mix(static_cast<std::uint64_t>(index)) + 0x632be59bd9b4e019ULL)) {}

  std::uint64_t Next() {
    state_ += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1) with 53 random bits.
  double Unit() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Unit(); }
  double LogUniform(double lo, double hi) { return lo * std::pow(hi / lo, Unit()); }
  bool Chance(double p) { return Unit() < p; }
  int Integer(int lo, int hi) {
    return lo + static_cast<int>(Next() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  /// Rounded to 6 significant digits, so scenario files read well.
  static double Round(double x) {
    if (x == 0.0) return 0.0;
    const double scale = std::pow(10.0, 5 - std::floor(std::log10(std::abs(x))));
    return std::round(x * scale) / scale;
  }

 private:
  std::uint64_t state_;
};

double R(double x) { return RunRandom::Round(x); }

// Torque limits scaled to the arm: gravity (vertical plane) with a factor,
// plus an acceleration capacity about each joint, both for the heaviest
// payload the guard assumes.
void DrawTorqueLimits(RunRandom& rng, Scenario* s) {
  const double payload = std::max(s->guard.payload_upper, s->arm.payload);
  const auto model = multibody::MakeArmModel<double>(s->arm, payload);
  // The largest |G| over the postures (cos = 1) and M at the stretched arm.
  const double gravity1 = model.gravity1 + model.gravity2;
  const double gravity2 = model.gravity2;
  const double m11 = model.alpha + 2.0 * model.beta;
  const double j2 = model.delta;
  const double accel1 = rng.LogUniform(3.0, 40.0);
  const double accel2 = rng.LogUniform(3.0, 40.0);
  s->limits.torque = {R(gravity1 * rng.Uniform(1.3, 3.0) + m11 * accel1),
                      R(gravity2 * rng.Uniform(1.3, 3.0) + j2 * accel2)};
}

// Where joint i leaves its range: beyond the limit on `side` (+1 upper,
// -1 lower) by an overshoot.
double Beyond(RunRandom& rng, const Scenario& s, int i, int side) {
  const double overshoot = rng.Uniform(0.1, 1.2);
  return side > 0 ? s.limits.position_upper[i] + overshoot : s.limits.position_lower[i] - overshoot;
}

double Inside(RunRandom& rng, const Scenario& s, int i) {
  const double lo = s.limits.position_lower[i], hi = s.limits.position_upper[i];
  const double range = hi - lo;
  return rng.Uniform(lo + 0.2 * range, hi - 0.2 * range);
}

void DrawReference(RunRandom& rng, Scenario* s, std::string* kind) {
  const double duration = s->simulation.duration;
  JointPair start{R(Inside(rng, *s, 0)), R(Inside(rng, *s, 1))};
  const int shape = rng.Integer(0, 3);
  ReferenceSpec& ref = s->reference;
  if (shape == 0) {
    // A sinusoid starting at rest at `start` (phase +-pi/2), swinging past
    // the far limit.
    *kind += "sinusoid";
    ref.type = ReferenceType::kSinusoid;
    for (int i = 0; i < 2; ++i) {
      const int side = rng.Chance(0.5) ? 1 : -1;  // direction of the swing
      const double target = Beyond(rng, *s, i, side);
      const double amplitude = R(std::abs(target - start[i]) / 2.0);
      ref.amplitude[i] = amplitude;
      ref.phase[i] = side > 0 ? -std::numbers::pi / 2 : std::numbers::pi / 2;
      ref.offset[i] = start[i] + side * amplitude;
      ref.frequency[i] = R(rng.Uniform(0.1, 0.8));
    }
    return;
  }
  ref.type = ReferenceType::kKnots;
  ref.knots.clear();
  const double rest = R(rng.Uniform(0.05, 0.4));
  ref.knots.push_back(Knot{0.0, start});
  ref.knots.push_back(Knot{rest, start});
  if (shape == 1 || shape == 2) {
    // A ramp (or a step: a ramp over one hundredth of a second) out past a
    // limit, a hold, and back inside.
    *kind += shape == 1 ? "ramp" : "step";
    JointPair out{Beyond(rng, *s, 0, rng.Chance(0.5) ? 1 : -1),
                  Beyond(rng, *s, 1, rng.Chance(0.5) ? 1 : -1)};
    const double rise = shape == 1 ? rng.Uniform(0.3, 1.5) : 0.01;
    const double t1 = R(rest + rise);
    const double t2 = R(t1 + rng.Uniform(0.1, 0.6));
    const double t3 = R(t2 + (shape == 1 ? rng.Uniform(0.3, 1.5) : 0.01));
    ref.knots.push_back(Knot{t1, {R(out[0]), R(out[1])}});
    ref.knots.push_back(Knot{t2, {R(out[0]), R(out[1])}});
    ref.knots.push_back(Knot{t3, {R(Inside(rng, *s, 0)), R(Inside(rng, *s, 1))}});
    return;
  }
  // Random knots over the run, about half of them outside the range.
  *kind += "knots";
  const int count = rng.Integer(3, 8);
  double t = rest;
  for (int k = 0; k < count; ++k) {
    t = R(t + std::max(0.02, rng.Uniform(0.0, 1.2 * duration / count)));
    JointPair q;
    for (int i = 0; i < 2; ++i) {
      q[i] = R(rng.Chance(0.5) ? Beyond(rng, *s, i, rng.Chance(0.5) ? 1 : -1) : Inside(rng, *s, i));
    }
    ref.knots.push_back(Knot{t, q});
  }
}

}  // namespace

MismatchEstimate EstimateMismatch(const Scenario& s) {
  const auto& a = s.arm;
  const double l1 = a.links[0].length, l2 = a.links[1].length;
  const auto model = multibody::MakeArmModel<double>(a, s.guard.payload_upper);
  // The smallest eigenvalue of M(q2) over the elbow angle.
  double smallest = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 72; ++k) {
    const double q2 = -std::numbers::pi + 2.0 * std::numbers::pi * k / 72;
    const auto m = multibody::MassMatrix(model, {0.0, q2});
    smallest = std::min(smallest,
                        0.5 * (m(0, 0) + m(1, 1)) - std::hypot(0.5 * (m(0, 0) - m(1, 1)), m(0, 1)));
  }
  // The tip's acceleration: each joint's acceleration capacity about the
  // stretched arm, plus the centripetal part at the speed limits.
  const double reach = l1 + l2;
  const double a1 = s.limits.torque[0] / (model.alpha + 2.0 * model.beta);
  const double a2 = s.limits.torque[1] / model.delta;
  const double speed = s.limits.velocity[0] + s.limits.velocity[1];
  const double tip = reach * a1 + l2 * a2 + reach * speed * speed;
  // The torque the controller's model leaves out, D |J_i| (g + |a_tip|).
  const double d = std::max(s.guard.payload_upper - s.controller.payload,
                            s.controller.payload - s.guard.payload_lower);
  const double force = d * (a.gravity + tip);
  MismatchEstimate estimate;
  estimate.tracking_error =
      force * std::hypot(reach, l2) / (smallest * std::min(s.controller.kp[0], s.controller.kp[1]));
  estimate.torque_fraction = {force * reach / s.limits.torque[0], force * l2 / s.limits.torque[1]};
  return estimate;
}

Scenario DefaultCampaignBase() {
  Scenario base = DefaultScenario();
  base.simulation.plant = diagrams::PlantKind::kAnalytic;
  base.simulation.duration = 3.0;
  // Even with an exact model the feedback answers the integration error:
  // planned with the whole torque, the command ends up to 1e-6 above it.
  base.guard.torque_reserve = 0.01;
  return base;
}

Scenario CampaignScenario(const Scenario& base, std::uint64_t seed, long long index,
                          std::string* kind) {
  RunRandom rng(seed, index);
  Scenario s = base;
  std::string description;
  const bool vertical = rng.Chance(0.5);
  description += vertical ? "vertical " : "horizontal ";
  s.preset = ArmPreset::kNone;
  s.arm.gravity = vertical ? 9.81 : 0.0;
  for (auto& link : s.arm.links) {
    link.mass = R(rng.LogUniform(0.5, 8.0));
    link.length = R(rng.Uniform(0.12, 0.6));
    link.com = R(link.length * rng.Uniform(0.3, 0.7));
    link.inertia = R(link.mass * link.length * link.length * rng.Uniform(1.0 / 30.0, 1.0 / 8.0));
  }
  // The payload: what the arm carries, what the guard assumes, what the
  // controller's model uses.
  const double payload = rng.Chance(0.3) ? 0.0 : R(rng.Uniform(0.0, 0.6 * s.arm.links[1].mass));
  s.arm.payload = payload;
  if (rng.Chance(0.5)) {
    description += "mismatch ";
    const double width = rng.Uniform(0.05, 0.5) * std::max(payload, 0.3);
    const double lower = R(std::max(0.0, payload - rng.Uniform(0.0, width)));
    const double upper = R(std::max(payload, lower + width));
    s.guard.payload_lower = lower;
    s.guard.payload_upper = upper;
    s.controller.payload = R(rng.Uniform(lower, upper));
  } else {
    s.guard.payload_lower = payload;
    s.guard.payload_upper = payload;
    s.controller.payload = payload;
  }
  for (int i = 0; i < 2; ++i) {
    s.limits.position_lower[i] = R(-rng.Uniform(0.6, 2.8));
    s.limits.position_upper[i] = R(rng.Uniform(0.6, 2.8));
    s.limits.velocity[i] = R(rng.Uniform(1.0, 5.0));
  }
  DrawTorqueLimits(rng, &s);
  DrawReference(rng, &s, &description);
  s.guard.period = R(rng.LogUniform(0.005, 0.2));
  if (s.guard.payload_lower < s.guard.payload_upper) {
    // The controller's model is off: gains non-oscillatory over the whole
    // interval, and room for the tracking error the mismatch causes (as the
    // paper's payload runs, diagrams/paper_scenario.h).
    s.guard.torque_reserve = std::max(s.guard.torque_reserve, kMismatchTorqueReserve);
    s.guard.margin = std::max(s.guard.margin, R(rng.Uniform(kMismatchMargin, 4 * kMismatchMargin)));
    const auto robust_kp = [&s] {
      return controllers::RobustCriticallyDampedGains(s.arm, s.controller.payload,
                                                      s.guard.payload_lower, s.guard.payload_upper,
                                                      s.controller.kv)
          .kp;
    };
    s.controller.kp = robust_kp();
    // Shrink the interval about the true payload until the tracking error
    // and the feedback torque it can cause fit in half the margin and half
    // the reserve (EstimateMismatch). The estimate depends a little on the
    // interval itself, hence a few rounds.
    for (int round = 0; round < 8; ++round) {
      const MismatchEstimate estimate = EstimateMismatch(s);
      double k = 0.5 * s.guard.margin / (kMismatchErrorFraction * estimate.tracking_error);
      for (double fraction : estimate.torque_fraction) {
        k = std::min(k, 0.5 * s.guard.torque_reserve / (kMismatchTorqueFraction * fraction));
      }
      if (!(k < 1.0)) break;
      k *= 0.98;
      const double p = s.arm.payload;
      s.guard.payload_lower = R(std::max(0.0, p - k * (p - s.guard.payload_lower)));
      s.guard.payload_upper = R(p + k * (s.guard.payload_upper - p));
      s.guard.payload_lower = std::min(s.guard.payload_lower, p);
      s.guard.payload_upper = std::max(s.guard.payload_upper, p);
      s.controller.payload = std::clamp(R(p + k * (s.controller.payload - p)),
                                        s.guard.payload_lower, s.guard.payload_upper);
      s.controller.kp = robust_kp();
    }
  } else {
    for (int i = 0; i < 2; ++i) s.controller.kp[i] = s.controller.kv[i] * s.controller.kv[i] / 4.0;
  }
  s.initial_state = InitialStateSpec{};  // on the reference, at rest
  ValidateScenario(s);
  if (kind) *kind = description;
  return s;
}

namespace {

std::string Duration(double seconds) {
  std::ostringstream text;
  if (seconds < 120) {
    text << std::fixed << std::setprecision(1) << seconds << " s";
  } else {
    const long s = std::lround(seconds);
    text << s / 60 << " min " << std::setw(2) << std::setfill('0') << s % 60 << " s";
  }
  return text.str();
}

// Draws and runs run `index`; a run that is not safe has its scenario
// written to `writing`/failing/ at once, so an interrupted campaign keeps
// its findings (`files` serialises the writes). Its replay command names
// options.out_dir, where the folder will be.
CampaignRow RunOne(const CampaignOptions& options, const std::string& writing, long long index,
                   std::mutex& files) {
  CampaignRow row;
  row.index = index;
  Scenario scenario;
  try {
    scenario = CampaignScenario(options.base, options.seed, index, &row.kind);
    row.drawn = DrawnFigures{scenario.arm.gravity > 0,
                             scenario.guard.period,
                             scenario.arm.payload,
                             {scenario.guard.payload_lower, scenario.guard.payload_upper},
                             scenario.controller.payload};
    row.result = RunScenario(scenario, RunOutputs{});
  } catch (const std::exception& e) {
    row.result.status = RunStatus::kFailed;
    row.result.error =
        std::string(row.drawn ? "the run failed: " : "drawing the scenario failed: ") + e.what();
  }
  if (row.result.status != RunStatus::kSafe && row.drawn) {
    const std::string failing_dir = writing + "/failing";
    std::lock_guard lock(files);
    std::error_code ignored;
    fs::create_directories(failing_dir, ignored);
    std::ofstream file(failing_dir + "/" + FailingName(index));
    std::ostringstream comment;
    comment << "campaign seed " << options.seed << ", run " << index << " (" << row.kind
            << "): " << ToString(row.result.status);
    if (!row.result.error.empty()) comment << ": " << row.result.error;
    comment << "\nreplay: armguard simulate " << options.out_dir << "/failing/"
            << FailingName(index) << " --out DIR";
    file << ScenarioToYaml(scenario, comment.str());
  }
  return row;
}

// The finished runs so far, shared by the workers and the progress report.
struct CampaignProgress {
  std::mutex mutex;
  std::condition_variable changed;
  long long finished = 0;
  long long unsafe = 0;
  long long failed = 0;
  int workers_left = 0;  // the report ends when none is left
};

// Progress on `err` until every worker is done: a bar redrawn every 200
// ms, or a line every 10 % or every 30 s, whichever comes first.
void ReportProgress(const CampaignOptions& options, long long count,
                    std::chrono::steady_clock::time_point start, CampaignProgress& progress,
                    std::ostream& err) {
  std::unique_lock lock(progress.mutex);
  auto last_line = std::chrono::steady_clock::now();
  long long last_reported = -1;
  while (progress.workers_left > 0) {
    progress.changed.wait_for(lock, std::chrono::milliseconds(options.progress_bar ? 200 : 1000));
    const long long finished = progress.finished;
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start).count();
    const double eta = finished > 0 ? elapsed * (count - finished) / finished : 0.0;
    if (options.progress_bar) {
      const int width = 30;
      const int filled = static_cast<int>(width * finished / count);
      err << "\r[" << std::string(filled, '#') << std::string(width - filled, '.') << "] "
          << finished << "/" << count << "  unsafe " << progress.unsafe << "  failed "
          << progress.failed << "  " << Duration(elapsed) << " (eta " << Duration(eta) << ")   "
          << std::flush;
    } else {
      const long long step = std::max<long long>(1, count / 10);
      const bool milestone = finished / step != last_reported / step;
      if (finished != last_reported && (milestone || now - last_line > std::chrono::seconds(30) ||
                                        finished == count || progress.workers_left == 0)) {
        err << "campaign: " << finished << "/" << count << " runs, unsafe " << progress.unsafe
            << ", failed " << progress.failed << ", " << Duration(elapsed) << " elapsed\n"
            << std::flush;
        last_line = now;
        last_reported = finished;
      }
    }
  }
  if (options.progress_bar) err << "\n";
}

// campaign.csv, written one record at a time in index order as the runs
// finish (in any order), flushed each time: an interrupted campaign keeps a
// prefix of its runs, and the totals follow the same order.
class CampaignWriter {
 public:
  CampaignWriter(const std::string& path, CampaignTotals* totals)
      : path_(path), csv_(path), totals_(totals) {
    csv_ << CampaignCsvHeader() << std::flush;
    if (!csv_) throw std::runtime_error("cannot write " + path_);
  }
  void Finished(CampaignRow row) {
    pending_.emplace(row.index, std::move(row));
    while (!pending_.empty() && pending_.begin()->first == next_) {
      const CampaignRow& ready = pending_.begin()->second;
      csv_ << CampaignCsvRecord(ready) << std::flush;
      if (!csv_) throw std::runtime_error("cannot write " + path_);
      totals_->Add(ready);
      pending_.erase(pending_.begin());
      ++next_;
    }
  }
  long long written() const { return next_; }

 private:
  std::string path_;
  std::ofstream csv_;
  CampaignTotals* totals_;
  std::map<long long, CampaignRow> pending_;
  long long next_ = 0;
};

// The campaign `options` asks to resume, from its folder: its records
// (into `writer`), its failing scenarios (copied into `writing`), its wall
// time. Throws OutputFolderError (bad input) when the folder holds no
// interrupted campaign of the same seed, count and base.
double TakeOverInterrupted(const CampaignOptions& options, const std::string& writing,
                           CampaignWriter* writer) {
  const std::string flag = "armguard campaign: --resume: ";
  const fs::path dir = options.out_dir;
  std::ifstream json_file(dir / "campaign.json");
  if (!json_file) {
    throw OutputFolderError(flag + (dir / "campaign.json").string() + " cannot be read; " +
                            "accepted: the --out of a campaign that was interrupted");
  }
  nlohmann::ordered_json previous;
  try {
    previous = nlohmann::ordered_json::parse(json_file);
  } catch (const std::exception& e) {
    throw OutputFolderError(flag + (dir / "campaign.json").string() + " is not JSON: " + e.what());
  }
  const auto differs = [&](const char* key, const nlohmann::ordered_json& now) {
    if (previous.value(key, nlohmann::ordered_json()) != now) {
      throw OutputFolderError(flag + "the campaign in " + dir.string() + " has " + key + " = " +
                              previous.value(key, nlohmann::ordered_json()).dump() +
                              ", this command " + now.dump() +
                              "; accepted: the same --count, --seed and --base as the "
                              "interrupted campaign");
    }
  };
  differs("seed", options.seed);
  differs("count", options.count);
  differs("base_scenario", ScenarioJson(options.base));
  if (!previous.value("interrupted", false)) {
    throw OutputFolderError(flag + "the campaign in " + dir.string() + " finished; accepted: " +
                            "the --out of a campaign that was interrupted");
  }
  std::ifstream csv(dir / "campaign.csv");
  std::string header;
  std::getline(csv, header);
  if (header + "\n" != CampaignCsvHeader()) {
    throw OutputFolderError(flag + (dir / "campaign.csv").string() + " does not start with " +
                            "campaign.csv's header; accepted: a campaign.csv this version wrote");
  }
  CampaignRow row;
  try {
    while (ReadCampaignCsvRecord(csv, &row)) {
      if (row.index != writer->written()) {
        throw std::invalid_argument("campaign.csv record " + std::to_string(row.index) +
                                    " follows record " + std::to_string(writer->written() - 1));
      }
      writer->Finished(std::move(row));
    }
  } catch (const std::invalid_argument& e) {
    throw OutputFolderError(flag + (dir / "campaign.csv").string() + ": " + e.what());
  }
  std::error_code error;
  if (fs::exists(dir / "failing", error)) {
    fs::copy(dir / "failing", fs::path(writing) / "failing", fs::copy_options::recursive, error);
    if (error) {
      throw OutputFolderError(flag + "cannot copy " + (dir / "failing").string() + ": " +
                              error.message());
    }
  }
  return previous.value("wall_s", 0.0);
}

}  // namespace

int RunCampaign(const CampaignOptions& options, std::ostream& out, std::ostream& err) {
  if (options.count < 1) {
    throw std::invalid_argument("campaign: count = " + std::to_string(options.count) +
                                " is not accepted; accepted: an integer >= 1");
  }
  const long long count = options.count;
  const int threads = static_cast<int>(std::min<long long>(std::max(1, options.threads), count));
  // Draw the first scenario before any run: a bug in the generator shows at once.
  CampaignScenario(options.base, options.seed, 0);
  // Written into the folder's incomplete copy, moved into out_dir when the
  // campaign is done or interrupted (run_folder.h).
  RunFolder folder("campaign", options.out_dir);
  const std::string& writing = folder.writing();
  const std::string failing_dir = folder.final() + "/failing";
  CampaignTotals totals(options.seed, failing_dir);
  CampaignWriter writer(writing + "/campaign.csv", &totals);
  const double earlier_wall = options.resume ? TakeOverInterrupted(options, writing, &writer) : 0.0;
  const long long resumed = writer.written();

  // Running: workers take the next index until none is left, or until a
  // SIGINT / SIGTERM, after which the runs in progress finish (so that the
  // finished runs are exactly 0 .. next - 1).
  const StopSignals signals;
  std::atomic<long long> next{resumed};
  std::mutex files;
  CampaignProgress progress;
  progress.finished = resumed;
  progress.workers_left = threads;
  std::exception_ptr write_error;
  const auto start = std::chrono::steady_clock::now();
  auto worker = [&] {
    while (StopSignals::count() == 0) {
      const long long index = next.fetch_add(1);
      if (index >= count) break;
      CampaignRow row = RunOne(options, writing, index, files);
      const RunStatus status = row.result.status;
      std::lock_guard lock(progress.mutex);
      try {
        writer.Finished(std::move(row));
      } catch (...) {
        if (!write_error) write_error = std::current_exception();
      }
      ++progress.finished;
      if (status != RunStatus::kSafe) {
        ++(status == RunStatus::kFailed ? progress.failed : progress.unsafe);
      }
      progress.changed.notify_all();
    }
    std::lock_guard lock(progress.mutex);
    --progress.workers_left;
    progress.changed.notify_all();
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int k = 0; k < threads; ++k) pool.emplace_back(worker);
  ReportProgress(options, count, start, progress, err);
  for (auto& thread : pool) thread.join();
  if (write_error) std::rethrow_exception(write_error);
  const double wall =
      earlier_wall +
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const long long finished = writer.written();
  const bool interrupted = finished < count;

  // Reporting: campaign.json, the summary on `out`.
  nlohmann::ordered_json summary = {
      {"seed", options.seed},
      {"count", count},
      {"finished", finished},
      {"interrupted", interrupted},
      {"threads", threads},
      {"base", options.base_path.empty() ? "(default campaign base)" : options.base_path},
      {"wall_s", wall},
      {"runs_per_second", wall > 0 ? static_cast<double>(finished) / wall : 0.0},
      {"totals", totals.TotalsJson()},
      {"failing", totals.failing()},
      {"base_scenario", ScenarioJson(options.base)}};
  WriteJsonFile(writing + "/campaign.json", summary);
  folder.Commit();

  out << "armguard campaign: " << finished << " runs (seed " << options.seed << ", " << threads
      << " threads) in " << Duration(wall) << ": " << totals.safe() << " safe, "
      << totals.collision() << " collision, " << totals.torque_exceeded() << " torque_exceeded, "
      << totals.failed() << " failed\n";
  out << totals.WorstCases() << "\n";
  out << "wrote " << folder.final() << "/campaign.csv, " << folder.final() << "/campaign.json";
  if (totals.failing_files() > 0) {
    out << ", " << totals.failing_files() << " scenarios in " << failing_dir;
  }
  out << "\n";
  if (interrupted) {
    out << "interrupted (" << SignalName(StopSignals::first_signal()) << ") after " << finished
        << " of " << count << " runs; continue with: armguard campaign --count " << count
        << " --seed " << options.seed << " --out " << folder.final()
        << (options.base_path.empty() ? "" : " --base " + options.base_path) << " --resume\n";
  }
  if (totals.collision() + totals.torque_exceeded() > 0) return kExitUnsafe;
  if (totals.failed() > 0) return kExitFailure;
  if (interrupted) return kExitInterrupted;
  return kExitSafe;
}

}  // namespace armguard::cli
