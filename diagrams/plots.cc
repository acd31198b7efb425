#include "armguard/diagrams/plots.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace armguard::diagrams {
namespace {

constexpr const char* kColors[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd",
                                   "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

std::string ColorOf(std::size_t k) { return kColors[k % (sizeof kColors / sizeof *kColors)]; }

/// Quotes text for a gnuplot single-quoted string.
std::string Quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

/// A title without gnuplot's enhanced-text markup characters.
std::string Plain(const std::string& text) {
  std::string out;
  for (char c : text) out += (c == '_' || c == '^' || c == '@' || c == '&') ? ' ' : c;
  return out;
}

std::string Number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

/// Column numbers (1-based, gnuplot's) of a CSV header.
std::map<std::string, int> ReadColumns(const std::string& csv_path) {
  std::ifstream in(csv_path);
  if (!in) throw std::runtime_error("plots: cannot read '" + csv_path + "'");
  std::string header;
  std::getline(in, header);
  std::map<std::string, int> columns;
  std::stringstream fields(header);
  int index = 1;
  for (std::string name; std::getline(fields, name, ',');) {
    while (!name.empty() && (name.back() == '\r' || name.back() == ' ')) name.pop_back();
    columns[name] = index++;
  }
  for (const char* needed : {"t", "q1", "q2", "v1", "v2", "qd1", "qd2", "qr1", "qr2", "vr1", "vr2",
                             "tau1", "tau2", "mode"}) {
    if (!columns.count(needed)) {
      throw std::runtime_error("plots: '" + csv_path + "' has no column '" + needed +
                               "' (header: " + header + ")");
    }
  }
  return columns;
}

void Check(const PlotSettings& settings) {
  multibody::Validate(settings.limits);
  auto require = [](const char* field, double value, bool ok) {
    if (!ok || !std::isfinite(value)) {
      std::ostringstream message;
      message << "invalid PlotSettings: " << field << " = " << value << " is not accepted";
      throw std::invalid_argument(message.str());
    }
  };
  require("length1 (must be > 0)", settings.length1, settings.length1 > 0.0);
  require("length2 (must be > 0)", settings.length2, settings.length2 > 0.0);
  require("width (must be in [200, 8000])", settings.width,
          settings.width >= 200 && settings.width <= 8000);
  require("height (must be in [200, 8000])", settings.height,
          settings.height >= 200 && settings.height <= 8000);
  require("forbidden_grid (must be in [10, 2000])", settings.forbidden_grid,
          settings.forbidden_grid >= 10 && settings.forbidden_grid <= 2000);
  for (const std::array<double, 2>& window : settings.zoom_windows) {
    require("zoom_windows end (must be after its start)", window[1],
            std::isfinite(window[0]) && window[1] > window[0]);
  }
}

/// The forbidden region as a gnuplot image grid: 1 where reachable only
/// beyond the limits, NaN elsewhere.
void WriteForbiddenRegion(const std::string& path, const PlotSettings& settings) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("plots: cannot write '" + path + "'");
  const double reach = settings.length1 + settings.length2;
  const double inner = std::abs(settings.length1 - settings.length2);
  const int n = settings.forbidden_grid;
  const double cell = 2.0 * reach / n;
  for (int row = 0; row < n; ++row) {
    const double y = -reach + (row + 0.5) * cell;
    for (int col = 0; col < n; ++col) {
      const double x = -reach + (col + 0.5) * cell;
      const double r = std::hypot(x, y);
      const bool forbidden = r <= reach && r >= inner && !ReachableWithinLimits(x, y, settings);
      // Comma separated, like the logs (the script sets that separator).
      char cell[64];
      std::snprintf(cell, sizeof cell, "%.6g,%.6g,%s\n", x, y, forbidden ? "1" : "NaN");
      out << cell;
    }
    out << '\n';
  }
  if (!out) throw std::runtime_error("plots: writing '" + path + "' failed");
}

/// gnuplot expressions of the end effector for the angles in columns c1, c2.
std::string EndEffector(const PlotSettings& settings, int c1, int c2) {
  const std::string l1 = Number(settings.length1), l2 = Number(settings.length2);
  const std::string a = "column(" + std::to_string(c1) + ")";
  const std::string b = "column(" + std::to_string(c2) + ")";
  return "(" + l1 + "*cos(" + a + ")+" + l2 + "*cos(" + a + "+" + b + ")):(" + l1 + "*sin(" + a +
         ")+" + l2 + "*sin(" + a + "+" + b + "))";
}

struct Run {
  std::string csv;
  std::string label;
  std::map<std::string, int> columns;
};

/// One joint's panel. `zoom`: the limits do not take part in the
/// autoscaling (they are arrows, not curves), so the view fits the data.
void JointPanel(std::ostream& s, const std::vector<Run>& runs, int joint, const PlotSettings& p,
                bool angles, bool zoom = false) {
  const std::string j = std::to_string(joint + 1);
  const multibody::ArmLimits& limits = p.limits;
  const bool single = runs.size() == 1;
  if (angles) {
    const double lower = limits.position_lower[joint], upper = limits.position_upper[joint];
    s << "set ylabel 'q" << j << " (rad)'\n";
    // The forbidden bands beyond the limits, shaded behind the curves.
    s << "set object 1 rect from graph 0, first " << Number(upper)
      << " to graph 1, graph 1 fc rgb '#f6d5d5' fs solid 1.0 noborder behind\n";
    s << "set object 2 rect from graph 0, graph 0 to graph 1, first " << Number(lower)
      << " fc rgb '#f6d5d5' fs solid 1.0 noborder behind\n";
    if (zoom) {
      for (double limit : {lower, upper}) {
        s << "set arrow from graph 0, first " << Number(limit) << " to graph 1, first "
          << Number(limit) << " nohead dt 3 lc rgb 'gray30' front\n";
      }
    }
    s << "plot " << Quote(runs[0].csv) << " skip 1 using 1:" << runs[0].columns.at("qd" + j)
      << " with lines lw 2 lc rgb 'black' title 'reference'";
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const Run& run = runs[k];
      if (single) {
        s << ", " << Quote(run.csv) << " skip 1 using 1:" << run.columns.at("qr" + j)
          << " with lines lw 1.5 dt 2 lc rgb '#1f77b4' title 'guarded reference'";
        s << ", " << Quote(run.csv) << " skip 1 using 1:" << run.columns.at("q" + j)
          << " with lines lw 1.5 lc rgb '#d62728' title 'arm'";
      } else {
        s << ", " << Quote(run.csv) << " skip 1 using 1:" << run.columns.at("q" + j)
          << " with lines lw 1.5 dt " << (k + 2) << " lc rgb '" << ColorOf(k) << "' title "
          << Quote(Plain(run.label));
      }
    }
    if (zoom) {
      s << ", keyentry with lines dt 3 lc rgb 'gray30' title 'joint limits'\n";
    } else {
      s << ", " << Number(upper) << " with lines dt 3 lc rgb 'gray30' title 'joint limits', "
        << Number(lower) << " with lines dt 3 lc rgb 'gray30' notitle\n";
    }
    s << "unset object 1\nunset object 2\nunset arrow\n";
  } else {
    const double speed = limits.velocity[joint];
    s << "set ylabel 'dq" << j << "/dt (rad/s)'\n";
    s << "plot ";
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const Run& run = runs[k];
      if (k > 0) s << ", ";
      if (single) {
        s << Quote(run.csv) << " skip 1 using 1:" << run.columns.at("vr" + j)
          << " with lines lw 1.5 dt 2 lc rgb '#1f77b4' title 'guarded reference', ";
        s << Quote(run.csv) << " skip 1 using 1:" << run.columns.at("v" + j)
          << " with lines lw 1.5 lc rgb '#d62728' title 'arm'";
      } else {
        s << Quote(run.csv) << " skip 1 using 1:" << run.columns.at("v" + j)
          << " with lines lw 1.5 lc rgb '" << ColorOf(k) << "' title " << Quote(Plain(run.label));
      }
    }
    s << ", " << Number(speed) << " with lines dt 3 lc rgb 'gray30' title 'speed limits', "
      << Number(-speed) << " with lines dt 3 lc rgb 'gray30' notitle\n";
  }
}

std::string Header(const PlotSettings& p, const std::string& image, int height) {
  std::ostringstream s;
  s << "set terminal pngcairo size " << p.width << "," << height << " font 'Sans,10' noenhanced\n";
  s << "set output " << Quote(image) << "\n";
  return s.str();
}

}  // namespace

bool ReachableWithinLimits(double x, double y, const PlotSettings& settings) {
  const double l1 = settings.length1, l2 = settings.length2;
  const double c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  if (c2 < -1.0 - 1e-12 || c2 > 1.0 + 1e-12) return false;
  const double base = std::acos(std::clamp(c2, -1.0, 1.0));
  const multibody::ArmLimits& limits = settings.limits;
  for (double q2 : {base, -base}) {
    if (q2 < limits.position_lower[1] || q2 > limits.position_upper[1]) continue;
    const double q1 = std::atan2(y, x) - std::atan2(l2 * std::sin(q2), l1 + l2 * std::cos(q2));
    for (int k = -2; k <= 2; ++k) {
      const double q1k = q1 + 2.0 * std::numbers::pi * k;
      if (q1k >= limits.position_lower[0] && q1k <= limits.position_upper[0]) return true;
    }
  }
  return false;
}

PlotFiles WritePlotScript(const std::vector<PlotSeries>& series, const std::string& prefix,
                          const PlotSettings& p) {
  Check(p);
  if (series.empty()) throw std::invalid_argument("plots: no run to plot");
  PlotFiles files;
  files.script = prefix + ".gp";
  // The script names every file relative to its own folder and is rendered
  // from there, so that it still renders after the folder has moved (a run
  // writes its folder beside --out and moves it into place).
  const std::filesystem::path folder =
      std::filesystem::absolute(files.script).lexically_normal().parent_path();
  const auto local = [&](const std::string& path) {
    return std::filesystem::absolute(path).lexically_normal().lexically_relative(folder).string();
  };
  std::vector<Run> runs;
  runs.reserve(series.size());
  for (const PlotSeries& s : series) {
    runs.push_back({local(s.csv_path), s.label, ReadColumns(s.csv_path)});
  }
  const std::string forbidden = prefix + "_forbidden.dat";
  WriteForbiddenRegion(forbidden, p);
  std::ofstream s(files.script);
  if (!s) throw std::runtime_error("plots: cannot write '" + files.script + "'");
  s << "# Figures of " << runs.size() << " run(s); render with: gnuplot " << local(files.script)
    << " (in this folder)"
    << "\nset datafile separator ','\nset grid\nset key outside right top box opaque\nset lmargin "
       "10\nset rmargin at screen 0.78\n";
  const std::string title = p.title.empty() ? "" : " title " + Quote(p.title);

  // Joint angles (Figs. 6-8) and angular rates (Figs. 9, 10, 12).
  for (bool angles : {true, false}) {
    const std::string image = prefix + (angles ? "_angles.png" : "_rates.png");
    files.images.push_back(image);
    s << "\n" << Header(p, local(image), p.height) << "set multiplot layout 2,1" << title << "\n";
    s << "set xlabel 't (s)'\n";
    for (int joint = 0; joint < 2; ++joint) JointPanel(s, runs, joint, p, angles);
    s << "unset multiplot\n";
  }
  // Enlarged views of the angles (Figs. 7, 8).
  for (std::size_t k = 0; k < p.zoom_windows.size(); ++k) {
    const std::array<double, 2>& window = p.zoom_windows[k];
    const std::string image = prefix + "_zoom" + std::to_string(k + 1) + ".png";
    files.images.push_back(image);
    s << "\n" << Header(p, local(image), p.height) << "set multiplot layout 2,1" << title << "\n";
    s << "set xlabel 't (s)'\nset xrange [" << Number(window[0]) << ":" << Number(window[1])
      << "]\n";
    for (int joint = 0; joint < 2; ++joint) JointPanel(s, runs, joint, p, true, true);
    s << "unset multiplot\nset xrange [*:*]\n";
  }

  // End effector in the x-y plane over the forbidden region (Fig. 11).
  {
    const std::string image = prefix + "_xy.png";
    files.images.push_back(image);
    const double reach = p.length1 + p.length2;
    s << "\n" << Header(p, local(image), p.height) << "set size ratio -1\n";
    if (!p.title.empty()) s << "set title " << Quote(p.title) << "\n";
    s << "set xlabel 'x (m)'\nset ylabel 'y (m)'\n";
    s << "set xrange [" << Number(-1.05 * reach) << ":" << Number(1.05 * reach) << "]\n";
    s << "set yrange [" << Number(-1.05 * reach) << ":" << Number(1.05 * reach) << "]\n";
    s << "set palette defined (0 '#f2b8b8', 1 '#f2b8b8')\nunset colorbox\nset cbrange [0:1]\n";
    s << "set object 3 circle at 0,0 size " << Number(reach)
      << " fs empty border lc rgb 'gray50' dt 3\n";
    s << "plot " << Quote(local(forbidden)) << " using 1:2:3 with image notitle"
      << ", keyentry with boxes fs solid 1.0 fc rgb '#f2b8b8' title 'forbidden region'";
    s << ", " << Quote(runs[0].csv) << " skip 1 using "
      << EndEffector(p, runs[0].columns.at("qd1"), runs[0].columns.at("qd2"))
      << " with lines lw 2 lc rgb 'black' title 'reference'";
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const Run& run = runs[k];
      if (runs.size() == 1) {
        s << ", " << Quote(run.csv) << " skip 1 using "
          << EndEffector(p, run.columns.at("qr1"), run.columns.at("qr2"))
          << " with lines lw 1.5 dt 2 lc rgb '#1f77b4' title 'guarded reference'";
        s << ", " << Quote(run.csv) << " skip 1 using "
          << EndEffector(p, run.columns.at("q1"), run.columns.at("q2"))
          << " with lines lw 1.5 lc rgb '#d62728' title 'arm'";
      } else {
        s << ", " << Quote(run.csv) << " skip 1 using "
          << EndEffector(p, run.columns.at("q1"), run.columns.at("q2"))
          << " with lines lw 1.5 lc rgb '" << ColorOf(k) << "' title " << Quote(Plain(run.label));
      }
    }
    s << ", '+' using (0):(0) with points pt 7 ps 1 lc rgb 'black' title 'base'\n";
    s << "unset object 3\nunset title\nset size noratio\nset xrange [*:*]\nset yrange [*:*]\n";
  }

  // Commanded torques with their limits, and the mode.
  {
    const std::string image = prefix + "_torque.png";
    files.images.push_back(image);
    s << "\n" << Header(p, local(image), p.height) << "set multiplot layout 3,1" << title << "\n";
    s << "set xlabel 't (s)'\n";
    for (int joint = 0; joint < 2; ++joint) {
      const std::string j = std::to_string(joint + 1);
      const double limit = p.limits.torque[joint];
      s << "set ylabel 'tau" << j << " (Nm)'\nplot ";
      for (std::size_t k = 0; k < runs.size(); ++k) {
        if (k > 0) s << ", ";
        s << Quote(runs[k].csv) << " skip 1 using 1:" << runs[k].columns.at("tau" + j)
          << " with lines lw 1.2 lc rgb '" << ColorOf(k) << "' title "
          << Quote(runs.size() == 1 ? "commanded" : Plain(runs[k].label));
      }
      s << ", " << Number(limit) << " with lines dt 3 lc rgb 'gray30' title 'torque limits', "
        << Number(-limit) << " with lines dt 3 lc rgb 'gray30' notitle\n";
    }
    // log.csv names the mode; gnuplot plots its code.
    s << "mode_code(m) = m eq 'TRACK' ? 0 : m eq 'LIMIT' ? 1 : m eq 'BRAKE' ? 2 : "
         "m eq 'OFF' ? 3 : m + 0\n";
    s << "set ylabel 'mode'\nset yrange [-0.5:3.5]\n"
      << "set ytics ('TRACK' 0, 'LIMIT' 1, 'BRAKE' 2, 'OFF' 3)\nplot ";
    for (std::size_t k = 0; k < runs.size(); ++k) {
      if (k > 0) s << ", ";
      s << Quote(runs[k].csv) << " skip 1 using 1:(mode_code(strcol(" << runs[k].columns.at("mode")
        << ")))"
        << " with steps lw 1.2 lc rgb '" << ColorOf(k) << "' title "
        << Quote(runs.size() == 1 ? "mode" : Plain(runs[k].label));
    }
    s << "\nunset multiplot\nset yrange [*:*]\nset ytics autofreq\n";
  }
  s << "set output\n";
  if (!s) throw std::runtime_error("plots: writing '" + files.script + "' failed");
  return files;
}

void RenderPlotScript(const std::string& script, const std::string& gnuplot) {
  // From the script's folder: it names its files relative to it.
  const std::filesystem::path path = std::filesystem::absolute(script);
  const std::string messages = path.string() + ".log";
  const std::string command = "cd " + Quote(path.parent_path().string()) + " && " + gnuplot + " " +
                              Quote(path.filename().string()) + " > " + Quote(messages) + " 2>&1";
  const int status = std::system(command.c_str());
  if (status != 0) {
    std::ifstream in(messages);
    std::stringstream text;
    text << in.rdbuf();
    throw std::runtime_error("plots: '" + command + "' failed (status " + std::to_string(status) +
                             "): " + text.str());
  }
  std::remove(messages.c_str());
}

PlotFiles PlotComparison(const std::vector<PlotSeries>& runs, const std::string& prefix,
                         const PlotSettings& settings) {
  PlotFiles files = WritePlotScript(runs, prefix, settings);
  RenderPlotScript(files.script, settings.gnuplot);
  return files;
}

PlotFiles PlotRun(const std::string& csv_path, const std::string& prefix,
                  const PlotSettings& settings) {
  return PlotComparison({{csv_path, "arm"}}, prefix, settings);
}

}  // namespace armguard::diagrams
