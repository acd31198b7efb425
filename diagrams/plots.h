#pragma once
/// @file
/// Figures of closed-loop runs in the manner of the paper's Figs. 6-12,
/// rendered by gnuplot (pngcairo terminal) from the run's log CSV (the
/// columns of LogColumnNames(): t,q1,q2,v1,v2,qd1,qd2,qr1,qr2,vr1,vr2,ar1,
/// ar2,tau1,tau2,mode):
///
/// * <prefix>_angles.png: each joint's angle against the raw reference and
///   the guarded reference, the limits drawn and the forbidden band shaded
///   (Figs. 6-8);
/// * <prefix>_rates.png: each joint's angular rate and the guarded
///   reference's, with the speed limits (Figs. 9, 10, 12);
/// * <prefix>_xy.png: the end effector in the x-y plane (arm, raw and
///   guarded reference) over the forbidden region, the positions reachable
///   only with some joint beyond its limits (Fig. 11);
/// * <prefix>_torque.png: commanded torques with their limits, and the
///   guard's mode;
/// * <prefix>_zoom<k>.png: the joint angles over PlotSettings::zoom_windows
///   (Figs. 7-8).
///
/// A comparison overlays several runs of the same reference (Fig. 6: high
/// against low capacity; Fig. 12: two payloads). The script and the
/// forbidden-region grid are written next to the images
/// (<prefix>.gp, <prefix>_forbidden.dat), so a figure can be re-rendered or
/// restyled by hand.

#include <array>
#include <string>
#include <vector>

#include "armguard/multibody/arm_parameters.h"

namespace armguard::diagrams {

/// How to draw.
struct PlotSettings {
  /// Limits drawn on the plots (positions, speeds, torques).
  multibody::ArmLimits limits;
  /// Link lengths for the end effector, m (> 0): link 1.
  double length1 = 1.0;
  /// Length of link 2, m (> 0).
  double length2 = 1.0;
  /// Title over each figure (may be empty).
  std::string title;
  /// Image size, pixels: width.
  int width = 1000;
  /// Image height, pixels.
  int height = 750;
  /// The gnuplot program.
  std::string gnuplot = "gnuplot";
  /// Cells per side of the forbidden-region grid in the x-y plot.
  int forbidden_grid = 200;
  /// Time windows [from, to] (s) for enlarged views of the joint angles
  /// (the paper's Figs. 7 and 8): <prefix>_zoom<k>.png, k = 1, 2, ...
  std::vector<std::array<double, 2>> zoom_windows;
};

/// One run's log, for a comparison.
struct PlotSeries {
  std::string csv_path;  ///< the run's CSV log (LogColumnNames() columns)
  std::string label;     ///< legend text (plain text)
};

/// What was written.
struct PlotFiles {
  std::string script;               ///< the gnuplot script
  std::vector<std::string> images;  ///< the PNG files, in the order of the file comment
};

/// Writes the script and data for the figures of one run and renders them.
/// Throws std::invalid_argument for bad settings, std::runtime_error when
/// the CSV lacks a column, a file cannot be written, or gnuplot fails (with
/// gnuplot's message).
PlotFiles PlotRun(const std::string& csv_path, const std::string& output_prefix,
                  const PlotSettings& settings);

/// The same figures with several runs overlaid (the raw reference from the
/// first one). Throws like PlotRun.
PlotFiles PlotComparison(const std::vector<PlotSeries>& runs, const std::string& output_prefix,
                         const PlotSettings& settings);

/// Only the script (and the forbidden-region data) for PlotComparison,
/// without running gnuplot; returns the script's path. Throws like PlotRun.
PlotFiles WritePlotScript(const std::vector<PlotSeries>& runs, const std::string& output_prefix,
                          const PlotSettings& settings);

/// Renders a script with gnuplot; throws std::runtime_error with gnuplot's
/// output when it fails.
void RenderPlotScript(const std::string& script, const std::string& gnuplot = "gnuplot");

/// True when the end effector can be at (x, y) with both joints inside
/// their position limits (either elbow solution; q1 up to multiples of
/// 2 pi). A reachable point for which this is false is in the forbidden
/// region.
bool ReachableWithinLimits(double x, double y, const PlotSettings& settings);

}  // namespace armguard::diagrams
