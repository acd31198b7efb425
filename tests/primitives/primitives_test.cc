// The small blocks, each against its definition.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>

#include <gtest/gtest.h>

#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/diagram_builder.h"
#include "armguard/systems/primitives/adder.h"
#include "armguard/systems/primitives/constant_source.h"
#include "armguard/systems/primitives/demultiplexer.h"
#include "armguard/systems/primitives/gain.h"
#include "armguard/systems/primitives/recorder.h"
#include "armguard/systems/primitives/saturation.h"
#include "armguard/systems/primitives/trajectory_source.h"
#include "armguard/systems/primitives/zero_order_hold.h"

namespace armguard::systems {
namespace {

TEST(PiecewisePolynomialTest, FirstOrderHoldInterpolatesAndDifferentiates) {
  Eigen::MatrixXd values(2, 3);
  values << 0.0, 1.0, 3.0,  //
      5.0, 5.0, 4.0;
  const auto trajectory = PiecewisePolynomial::FirstOrderHold({0.0, 1.0, 2.0}, values);
  Eigen::VectorXd out(2);
  trajectory.Eval(0.5, 0, out);
  EXPECT_DOUBLE_EQ(out[0], 0.5);
  EXPECT_DOUBLE_EQ(out[1], 5.0);
  trajectory.Eval(1.5, 1, out);
  EXPECT_DOUBLE_EQ(out[0], 2.0);
  EXPECT_DOUBLE_EQ(out[1], -1.0);
  trajectory.Eval(1.5, 2, out);
  EXPECT_EQ(out[0], 0.0);
  trajectory.Eval(3.0, 0, out);  // extended by the last segment
  EXPECT_DOUBLE_EQ(out[0], 5.0);
}

TEST(PiecewisePolynomialTest, CubicHermiteMatchesValuesAndSlopesAndFiniteDifferences) {
  Eigen::MatrixXd values(1, 3), slopes(1, 3);
  values << 0.0, 1.0, -1.0;
  slopes << 2.0, 0.0, 1.0;
  const auto cubic = PiecewisePolynomial::CubicHermite({0.0, 0.5, 1.5}, values, slopes);
  Eigen::VectorXd v(1), d(1), dd(1), plus(1), minus(1);
  for (double t : {0.0, 0.5}) {
    cubic.Eval(t, 0, v);
    cubic.Eval(t, 1, d);
    EXPECT_NEAR(v[0], t == 0.0 ? 0.0 : 1.0, 1e-14);
    EXPECT_NEAR(d[0], t == 0.0 ? 2.0 : 0.0, 1e-13);
  }
  cubic.Eval(1.5 - 1e-12, 0, v);
  EXPECT_NEAR(v[0], -1.0, 1e-10);
  const double h = 1e-5;
  for (double t : {0.1, 0.3, 0.9, 1.2}) {
    cubic.Eval(t, 1, d);
    cubic.Eval(t, 2, dd);
    cubic.Eval(t + h, 0, plus);
    cubic.Eval(t - h, 0, minus);
    EXPECT_NEAR(d[0], (plus[0] - minus[0]) / (2 * h), 1e-8);
    cubic.Eval(t + h, 1, plus);
    cubic.Eval(t - h, 1, minus);
    EXPECT_NEAR(dd[0], (plus[0] - minus[0]) / (2 * h), 1e-6);
  }
}

TEST(PiecewisePolynomialTest, BadBreaksAreNamed) {
  Eigen::MatrixXd values(1, 2);
  values << 0.0, 1.0;
  try {
    PiecewisePolynomial::FirstOrderHold({1.0, 1.0}, values);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("break 1 = 1"), std::string::npos) << error.what();
  }
}

TEST(TrajectorySourceTest, PreviewIsOnePeriodAhead) {
  Eigen::MatrixXd values(1, 2);
  values << 0.0, 2.0;
  auto trajectory = std::make_shared<PiecewisePolynomial>(
      PiecewisePolynomial::FirstOrderHold({0.0, 1.0}, values));
  TrajectorySource source(trajectory, 0.25);
  auto context = source.CreateDefaultContext();
  context->SetTime(0.5);
  const Eigen::VectorXd stacked = source.EvalOutput(*context, source.get_stacked_output());
  const Eigen::VectorXd preview = source.EvalOutput(*context, source.get_preview_output());
  EXPECT_DOUBLE_EQ(stacked[0], 1.0);
  EXPECT_DOUBLE_EQ(stacked[1], 2.0);
  EXPECT_DOUBLE_EQ(preview[0], 1.5);
  EXPECT_DOUBLE_EQ(preview[1], 2.0);
}

TEST(BlocksTest, SaturationGainAdderMuxDemux) {
  DiagramBuilder builder;
  auto* source = builder.AddNamedSystem<ConstantSource>("source", Eigen::Vector3d(-5.0, 0.5, 5.0));
  auto* saturation = builder.AddNamedSystem<Saturation>(
      "saturation", Eigen::Vector3d::Constant(-1.0), Eigen::Vector3d::Constant(1.0));
  auto* gain = builder.AddNamedSystem<Gain>("gain", Eigen::Vector3d(1.0, 2.0, 3.0));
  auto* adder = builder.AddNamedSystem<Adder>("adder", 2, 3);
  auto* demux = builder.AddNamedSystem<Demultiplexer>("demux", std::vector<int>{1, 2});
  auto* mux = builder.AddNamedSystem<Multiplexer>("mux", std::vector<int>{2, 1});
  builder.Connect(source->get_output_port(0), saturation->get_input_port(0));
  builder.Connect(saturation->get_output_port(0), gain->get_input_port(0));
  builder.Connect(gain->get_output_port(0), adder->get_input_port(0));
  builder.Connect(source->get_output_port(0), adder->get_input_port(1));
  builder.Connect(adder->get_output_port(0), demux->get_input_port(0));
  builder.Connect(demux->get_output_port(1), mux->get_input_port(0));
  builder.Connect(demux->get_output_port(0), mux->get_input_port(1));
  builder.ExportOutput(mux->get_output_port(0), "y");
  auto diagram = builder.Build();
  auto context = diagram->CreateDefaultContext();
  // saturated (-1, 0.5, 1), gained (-1, 1, 3), plus source (-6, 1.5, 8),
  // split (-6 | 1.5, 8), stacked back as (1.5, 8, -6).
  EXPECT_EQ(diagram->EvalOutput(*context, 0), Eigen::Vector3d(1.5, 8.0, -6.0));
}

TEST(BlocksTest, ZeroOrderHoldSamplesAtItsPeriod) {
  Eigen::MatrixXd values(1, 2);
  values << 0.0, 1.0;
  DiagramBuilder builder;
  auto* ramp = builder.AddNamedSystem<TrajectorySource>(
      "ramp", std::make_shared<PiecewisePolynomial>(
                  PiecewisePolynomial::FirstOrderHold({0.0, 1.0}, values)));
  auto* hold = builder.AddNamedSystem<ZeroOrderHold>("hold", 0.25, 1);
  builder.Connect(ramp->get_value_output(), hold->get_input_port(0));
  builder.ExportOutput(hold->get_output_port(0), "held");
  auto diagram = builder.Build();
  Simulator simulator(*diagram);
  simulator.AdvanceTo(0.6);  // samples at 0, 0.25, 0.5
  EXPECT_DOUBLE_EQ(diagram->EvalOutput(simulator.get_context(), 0)[0], 0.5);
}

TEST(RecorderTest, StreamsCsvWithHeaderAsItGoes) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "armguard_recorder_test.csv";
  Eigen::MatrixXd values(2, 2);
  values << 0.0, 1.0, 0.0, -1.0;
  DiagramBuilder builder;
  auto* ramp = builder.AddNamedSystem<TrajectorySource>(
      "ramp", std::make_shared<PiecewisePolynomial>(
                  PiecewisePolynomial::FirstOrderHold({0.0, 1.0}, values)));
  RecorderSettings settings;
  settings.period = 0.5;
  settings.column_names = {"a", "b"};
  settings.csv_path = path.string();
  settings.flush_interval = 0.0;  // row by row
  auto* recorder = builder.AddNamedSystem<Recorder>("recorder", 2, settings);
  builder.Connect(ramp->get_value_output(), recorder->get_input_port(0));
  auto diagram = builder.Build();
  Simulator simulator(*diagram);
  simulator.AdvanceTo(0.5);
  // Read while the simulation is still alive: rows are already on disk.
  std::ifstream in(path);
  std::string header, row0, row1;
  std::getline(in, header);
  std::getline(in, row0);
  std::getline(in, row1);
  EXPECT_EQ(header, "t,a,b");
  EXPECT_EQ(row0, "0,0,0");
  EXPECT_EQ(row1, "0.5,0.5,-0.5");
  const VectorLog& log =
      recorder->GetLog(diagram->GetSubsystemContext(*recorder, simulator.get_context()));
  EXPECT_EQ(log.num_samples(), 2);
  std::filesystem::remove(path);
}

// Not kept in memory: the same rows on disk, none in the Context, so that
// a run's memory does not grow with its length.
// Lines of `path` now.
int LinesOf(const std::filesystem::path& path) {
  std::ifstream in(path);
  int lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  return lines;
}

// A ramp over 1 s (u0 from 1 to 0, u1 from 0 to 1) into a Recorder
// logging every 0.01 s to `path` with `settings`; sets *recorder.
std::unique_ptr<Diagram> RampIntoRecorder(const std::filesystem::path& path,
                                          RecorderSettings settings, const Recorder** recorder) {
  DiagramBuilder builder;
  auto* ramp = builder.AddNamedSystem<TrajectorySource>(
      "ramp", std::make_shared<PiecewisePolynomial>(PiecewisePolynomial::FirstOrderHold(
                  {0.0, 1.0}, Eigen::MatrixXd::Identity(2, 2))));
  settings.period = 0.01;
  settings.csv_path = path.string();
  auto* sink = builder.AddNamedSystem<Recorder>("recorder", 2, settings);
  builder.Connect(ramp->get_value_output(), sink->get_input_port(0));
  *recorder = sink;
  return builder.Build();
}

TEST(RecorderTest, StreamedOnlyKeepsNothingInMemory) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "armguard_recorder_streamed_only_test.csv";
  RecorderSettings settings;
  settings.reserve = 0;
  settings.keep_in_memory = false;
  const Recorder* recorder = nullptr;
  const auto diagram = RampIntoRecorder(path, settings, &recorder);
  {
    Simulator simulator(*diagram);
    simulator.AdvanceTo(1.0);
    const VectorLog& log =
        recorder->GetLog(diagram->GetSubsystemContext(*recorder, simulator.get_context()));
    EXPECT_EQ(log.num_samples(), 0);
    EXPECT_EQ(log.data.capacity(), 0u);
  }  // the log closes with the simulator's context: every row is on disk
  EXPECT_EQ(LinesOf(path), 102);  // the header and t = 0, 0.01, ..., 1
  std::filesystem::remove(path);
}

// Buffered: the first row is flushed at once, later ones once
// flush_interval of wall time has passed (the delay injected by sleeping
// between two stretches of the run), and every row when the log closes.
TEST(RecorderTest, FlushesAtLeastEveryFlushIntervalAndWhenTheLogCloses) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "armguard_recorder_flush_test.csv";
  RecorderSettings settings;
  settings.flush_interval = 1.0;
  const Recorder* recorder = nullptr;
  const auto diagram = RampIntoRecorder(path, settings, &recorder);
  {
    Simulator simulator(*diagram);
    simulator.AdvanceTo(0.5);  // 51 rows, in far less than 1 s of wall time
    const int early = LinesOf(path);
    EXPECT_GE(early, 2);   // the header and the first row, at once
    EXPECT_LT(early, 52);  // not every row: buffered
    std::this_thread::sleep_for(std::chrono::milliseconds(1050));
    simulator.AdvanceTo(0.51);  // the first row after the interval flushes all
    EXPECT_EQ(LinesOf(path), 53);
    simulator.AdvanceTo(1.0);
  }
  EXPECT_EQ(LinesOf(path), 102);
  std::filesystem::remove(path);
  RecorderSettings bad;
  bad.flush_interval = -1.0;
  EXPECT_THROW(Recorder(2, bad), std::invalid_argument);
}

}  // namespace
}  // namespace armguard::systems
