#include "armguard/cli/campaign.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <mutex>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "armguard/cli/commands.h"
#include "armguard/cli/scenario_parser.h"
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
    smallest = std::min(smallest, 0.5 * (m(0, 0) + m(1, 1)) -
                                      std::hypot(0.5 * (m(0, 0) - m(1, 1)), m(0, 1)));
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
      s.controller.payload =
          std::clamp(R(p + k * (s.controller.payload - p)), s.guard.payload_lower, s.guard.payload_upper);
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

// What campaign.csv says of a run's scenario, kept from the draw.
struct DrawnFigures {
  bool vertical = false;
  double period = 0.0;
  double payload = 0.0;
  std::array<double, 2> guard_payload{};
  double controller_payload = 0.0;
};

struct CampaignRow {
  bool done = false;
  std::string kind;
  std::optional<DrawnFigures> drawn;  // empty when drawing the scenario failed
  RunResult result;
};

std::string Csv(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) {
    quoted += c;
    if (c == '"') quoted += '"';
  }
  return quoted + "\"";
}

std::string FailingName(long long index) {
  std::ostringstream name;
  name << "run_" << std::setw(6) << std::setfill('0') << index << ".yaml";
  return name.str();
}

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
// written to failing/ at once, so an interrupted campaign keeps its findings
// (`files` serialises the writes).
CampaignRow RunOne(const CampaignOptions& options, long long index, std::mutex& files) {
  CampaignRow row;
  Scenario scenario;
  try {
    scenario = CampaignScenario(options.base, options.seed, index, &row.kind);
    row.drawn = DrawnFigures{scenario.arm.gravity > 0, scenario.guard.period, scenario.arm.payload,
                             {scenario.guard.payload_lower, scenario.guard.payload_upper},
                             scenario.controller.payload};
    row.result = RunScenario(scenario, RunOutputs{});
  } catch (const std::exception& e) {
    row.result.status = RunStatus::kFailed;
    row.result.error =
        std::string(row.drawn ? "the run failed: " : "drawing the scenario failed: ") + e.what();
  }
  row.done = true;
  if (row.result.status != RunStatus::kSafe && row.drawn) {
    const std::string failing_dir = options.out_dir + "/failing";
    std::lock_guard lock(files);
    std::error_code ignored;
    fs::create_directories(failing_dir, ignored);
    std::ofstream file(failing_dir + "/" + FailingName(index));
    std::ostringstream comment;
    comment << "campaign seed " << options.seed << ", run " << index << " (" << row.kind
            << "): " << ToString(row.result.status);
    if (!row.result.error.empty()) comment << ": " << row.result.error;
    comment << "\nreplay: armguard simulate " << failing_dir << "/" << FailingName(index)
            << " --out DIR";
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
};

// Progress on `err` until every run finished: a bar redrawn every 200 ms,
// or a line every 10 % or every 30 s, whichever comes first.
void ReportProgress(const CampaignOptions& options, long long count,
                    std::chrono::steady_clock::time_point start, CampaignProgress& progress,
                    std::ostream& err) {
  std::unique_lock lock(progress.mutex);
  auto last_line = std::chrono::steady_clock::now();
  long long last_reported = -1;
  while (progress.finished < count) {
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
      if (finished != last_reported &&
          (milestone || now - last_line > std::chrono::seconds(30) || finished == count)) {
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

// The campaign's totals and worst cases over its rows.
struct CampaignTotals {
  long long safe = 0, collision = 0, torque = 0;
  double worst_distance = std::numeric_limits<double>::infinity();
  double worst_ratio = 0.0;
  double worst_guard_us = 0.0;
  long long guard_samples = 0, brake_samples = 0, limit_samples = 0;

  void Add(const RunResult& r) {
    switch (r.status) {
      case RunStatus::kSafe:
        ++safe;
        break;
      case RunStatus::kCollision:
        ++collision;
        break;
      case RunStatus::kTorqueExceeded:
        ++torque;
        break;
      case RunStatus::kFailed:
      case RunStatus::kInterrupted:  // only hardware runs are interrupted
        break;
    }
    if (r.status == RunStatus::kFailed) return;
    worst_distance = std::min({worst_distance, r.min_limit_distance[0], r.min_limit_distance[1]});
    worst_ratio = std::max({worst_ratio, r.max_torque_ratio[0], r.max_torque_ratio[1]});
    worst_guard_us = std::max(worst_guard_us, r.guard.time_us_max);
    guard_samples += r.guard.samples;
    brake_samples += r.guard.brake;
    limit_samples += r.guard.limit;
  }
};

// campaign.csv: one row per run, in index order.
void WriteCampaignCsv(const std::string& path, const std::vector<CampaignRow>& rows) {
  std::ofstream csv(path);
  csv << "index,kind,plane,period,payload,guard_payload_lo,guard_payload_hi,controller_payload,"
         "status,collisions,min_limit_distance1,min_limit_distance2,max_torque_ratio1,"
         "max_torque_ratio2,rms_tracking_error,max_plan_error1,max_plan_error2,guard_samples,"
         "track,limit,brake,faults,"
         "guard_time_us_median,guard_time_us_max,boxes_max,steps,wall_s,error\n";
  const auto n = [](double x) { return FormatNumber(x); };
  const auto count = [](long c) { return c >= 0 ? std::to_string(c) : std::string(); };
  for (std::size_t index = 0; index < rows.size(); ++index) {
    const CampaignRow& row = rows[index];
    const RunResult& r = row.result;
    csv << index << "," << Csv(row.kind) << ",";
    if (row.drawn) {
      const DrawnFigures& d = *row.drawn;
      csv << (d.vertical ? "vertical" : "horizontal") << "," << n(d.period) << ","
          << n(d.payload) << "," << n(d.guard_payload[0]) << "," << n(d.guard_payload[1]) << ","
          << n(d.controller_payload);
    } else {
      csv << ",,,,,";
    }
    csv << "," << ToString(r.status) << "," << r.collisions.size() << ","
        << n(r.min_limit_distance[0]) << "," << n(r.min_limit_distance[1]) << ","
        << n(r.max_torque_ratio[0]) << "," << n(r.max_torque_ratio[1]) << ","
        << n(r.rms_tracking_error) << "," << n(r.max_plan_error[0]) << ","
        << n(r.max_plan_error[1]) << "," << r.guard.samples << "," << r.guard.track << ","
        << r.guard.limit << "," << r.guard.brake << "," << count(r.guard.faults) << ","
        << n(r.guard.time_us_median) << "," << n(r.guard.time_us_max) << ","
        << count(r.guard.boxes_max) << "," << r.simulation.steps << "," << n(r.simulation.wall_s)
        << "," << Csv(r.error) << "\n";
  }
  if (!csv) throw std::runtime_error("cannot write " + path);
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
  fs::create_directories(options.out_dir);
  const std::string failing_dir = options.out_dir + "/failing";

  // Running: workers take the next index until none is left.
  std::vector<CampaignRow> rows(static_cast<std::size_t>(count));
  std::atomic<long long> next{0};
  std::mutex files;
  CampaignProgress progress;
  const auto start = std::chrono::steady_clock::now();
  auto worker = [&] {
    while (true) {
      const long long index = next.fetch_add(1);
      if (index >= count) return;
      CampaignRow row = RunOne(options, index, files);
      const RunStatus status = row.result.status;
      std::lock_guard lock(progress.mutex);
      rows[static_cast<std::size_t>(index)] = std::move(row);
      ++progress.finished;
      if (status != RunStatus::kSafe) {
        ++(status == RunStatus::kFailed ? progress.failed : progress.unsafe);
      }
      progress.changed.notify_all();
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int k = 0; k < threads; ++k) pool.emplace_back(worker);
  ReportProgress(options, count, start, progress, err);
  for (auto& thread : pool) thread.join();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // Reporting: campaign.csv, campaign.json, the summary on `out`.
  WriteCampaignCsv(options.out_dir + "/campaign.csv", rows);
  CampaignTotals t;
  nlohmann::ordered_json failing = nlohmann::ordered_json::array();
  long long failing_files = 0;
  for (long long index = 0; index < count; ++index) {
    const CampaignRow& row = rows[static_cast<std::size_t>(index)];
    t.Add(row.result);
    if (row.result.status != RunStatus::kSafe) {
      // A scenario that could not be drawn has no file to replay.
      const std::string file = failing_dir + "/" + FailingName(index);
      const auto or_null = [&](const std::string& text) {
        return row.drawn ? nlohmann::ordered_json(text) : nlohmann::ordered_json(nullptr);
      };
      failing.push_back({{"index", index},
                         {"seed", options.seed},
                         {"kind", row.kind},
                         {"status", ToString(row.result.status)},
                         {"error", row.result.error},
                         {"scenario", or_null(file)},
                         {"replay", or_null("armguard simulate " + file + " --out DIR")}});
      if (row.drawn) ++failing_files;
    }
  }
  const long long failed = count - t.safe - t.collision - t.torque;
  const auto finite_or_null = [](double x) {
    return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
  };
  nlohmann::ordered_json totals = {{"runs", count},
                                   {"safe", t.safe},
                                   {"unsafe", t.collision + t.torque},
                                   {"collision", t.collision},
                                   {"torque_exceeded", t.torque},
                                   {"failed", failed},
                                   {"worst_min_limit_distance", finite_or_null(t.worst_distance)},
                                   {"worst_max_torque_ratio", t.worst_ratio},
                                   {"worst_guard_time_us", t.worst_guard_us},
                                   {"guard_samples", t.guard_samples},
                                   {"guard_limit_samples", t.limit_samples},
                                   {"guard_brake_samples", t.brake_samples}};
  nlohmann::ordered_json summary = {
      {"seed", options.seed},
      {"count", count},
      {"threads", threads},
      {"base", options.base_path.empty() ? "(default campaign base)" : options.base_path},
      {"wall_s", wall},
      {"runs_per_second", wall > 0 ? count / wall : 0.0},
      {"totals", totals},
      {"failing", failing},
      {"base_scenario", ScenarioJson(options.base)}};
  WriteJsonFile(options.out_dir + "/campaign.json", summary);

  out << "armguard campaign: " << count << " runs (seed " << options.seed << ", " << threads
      << " threads) in " << Duration(wall) << ": " << t.safe << " safe, " << t.collision
      << " collision, " << t.torque << " torque_exceeded, " << failed << " failed\n";
  out << "worst min limit distance " << FormatNumber(t.worst_distance)
      << " rad, worst torque ratio " << FormatNumber(t.worst_ratio) << ", worst guard time "
      << FormatNumber(t.worst_guard_us) << " us\n";
  out << "wrote " << options.out_dir << "/campaign.csv, " << options.out_dir << "/campaign.json";
  if (failing_files > 0) out << ", " << failing_files << " scenarios in " << failing_dir;
  out << "\n";
  if (t.collision + t.torque > 0) return kExitUnsafe;
  if (t.safe < count) return kExitFailure;
  return kExitSafe;
}

}  // namespace armguard::cli
