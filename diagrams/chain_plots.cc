#include "armguard/diagrams/chain_plots.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "armguard/diagrams/plots.h"

namespace armguard::diagrams {
namespace {

std::ofstream Open(const std::string& path) {
  std::ofstream file(path);
  if (!file) throw std::runtime_error("cannot write " + path);
  return file;
}

// The figure's script: one panel per joint with its limits and the
// series `series(i, &gp)` writes for joint i (each ", 'file' u ...").
// Files are named relative to the script's folder, where
// RenderPlotScript() runs gnuplot, so the folder can move.
template <typename Series>
void WriteAnglePanels(const multibody::SerialChain& chain, const std::string& title,
                      const std::string& script, const std::string& png, Series&& series) {
  std::ofstream gp = Open(script);
  const int n = chain.size();
  const int rows = (n + 1) / 2;
  gp << "set terminal pngcairo size 1400," << 360 * rows << " font ',10'\n"
     << "set output '" << std::filesystem::path(png).filename().string() << "'\n"
     << "set datafile separator ','\n"
     << "set multiplot layout " << rows << ",2 title '" << title << "'\n"
     << "set xlabel 't (s)'\nset grid\nset key bottom right font ',8'\n";
  for (int i = 0; i < n; ++i) {
    gp << "set ylabel 'q" << i + 1 << " (rad)'\n"
       << "plot " << chain.limits[i].position_upper << " w l lw 2 lc rgb 'red' notitle, "
       << chain.limits[i].position_lower << " w l lw 2 lc rgb 'red' notitle";
    series(i, gp);
    gp << "\n";
  }
  gp << "unset multiplot\n";
}

}  // namespace

std::string PlotChainAngles(const multibody::SerialChain& chain,
                            const ChainSimulationResult& guarded,
                            const ChainSimulationResult* unguarded, const std::string& prefix) {
  const int n = chain.size();
  const std::string script = prefix + "_angles.gp";
  std::string png = prefix + "_angles.png";
  const std::string data_path = prefix + "_angles.csv";
  const std::string csv = std::filesystem::path(data_path).filename().string();
  {
    // Columns: t, then per joint reference, plan, arm (guarded), arm (unguarded).
    std::ofstream data = Open(data_path);
    data.precision(9);
    for (size_t k = 0; k < guarded.time.size(); ++k) {
      data << guarded.time[k];
      for (int i = 0; i < n; ++i) {
        data << ',' << guarded.reference[k][i] << ',' << guarded.plan[k][i] << ','
             << guarded.q[k][i] << ','
             << (unguarded != nullptr && k < unguarded->q.size() ? unguarded->q[k][i] : NAN);
      }
      data << '\n';
    }
  }
  WriteAnglePanels(
      chain, chain.name + ": joint angles, reference leaving the limits (red: limits)", script, png,
      [&](int i, std::ofstream& gp) {
        const int base = 2 + 4 * i;
        gp << ", '" << csv << "' u 1:" << base << " w l lc rgb 'gray' dt 2 t 'reference', "
           << "'" << csv << "' u 1:" << base + 1 << " w l lc rgb 'blue' t 'guard plan', "
           << "'" << csv << "' u 1:" << base + 2 << " w l lw 2 lc rgb 'black' t 'arm, guarded'";
        if (unguarded != nullptr) {
          gp << ", '" << csv << "' u 1:" << base + 3 << " w l lc rgb 'orange' t 'arm, no guard'";
        }
      });
  RenderPlotScript(script);
  return png;
}

std::string PlotChainLog(const multibody::SerialChain& chain, const std::string& log_csv,
                         const std::string& prefix, const std::string& title) {
  const int n = chain.size();
  const std::string script = prefix + "_angles.gp";
  std::string png = prefix + "_angles.png";
  // The log's columns (ChainLogHeader): t, q, v, qd, qr, ... per joint.
  WriteAnglePanels(chain, chain.name + ": " + title, script, png, [&](int i, std::ofstream& gp) {
    const int q = 2 + i, qd = 2 + 2 * n + i, qr = 2 + 3 * n + i;
    const std::string file =
        "'" + std::filesystem::path(log_csv).filename().string() + "' every ::1 u 1:";
    gp << ", " << file << qd << " w l lc rgb 'gray' dt 2 t 'reference', " << file << qr
       << " w l lc rgb 'blue' t 'guard plan', " << file << q << " w l lw 2 lc rgb 'black' t 'arm'";
  });
  RenderPlotScript(script);
  return png;
}

}  // namespace armguard::diagrams
