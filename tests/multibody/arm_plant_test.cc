// The two arm plants driven by the framework's Simulator and its three
// SUNDIALS integrators: ports, saturation, conservation in a free swing,
// agreement of the two plants, and collisions with the hard stops at
// analytically known times.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "armguard/multibody/analytic_arm_plant.h"
#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/simbody_arm_plant.h"
#include "armguard/systems/analysis/simulator.h"

namespace armguard::multibody {
namespace {

using systems::IntegratorKind;
using systems::IntegratorSettings;
using systems::Simulator;

const IntegratorKind kIntegrators[] = {IntegratorKind::kCvodeBdf, IntegratorKind::kCvodeAdams,
                                       IntegratorKind::kArkodeDormandPrince};

// A plausible small arm (slender rods, payload at the tip).
ArmParameters TestArm(double gravity) {
  ArmParameters p;
  p.links[0] = {1.2, 0.6, -1.0, -1.0};
  p.links[1] = {0.8, 0.5, -1.0, -1.0};
  p.payload = 0.3;
  p.gravity = gravity;
  return p;
}

ArmLimits Limits(double range, double torque) {
  ArmLimits limits;
  limits.position_lower = {-range, -range};
  limits.position_upper = {range, range};
  limits.velocity = {10.0, 10.0};
  limits.torque = {torque, torque};
  return limits;
}

// Which plant a parameterized test uses.
enum class PlantKind { kAnalytic, kSimbody };
std::string Name(PlantKind kind) { return kind == PlantKind::kAnalytic ? "analytic" : "simbody"; }

std::unique_ptr<ArmPlantBase> MakePlant(PlantKind kind, const ArmParameters& p,
                                        const ArmLimits& limits,
                                        const ArmPlantOptions& options = {}) {
  if (kind == PlantKind::kAnalytic) return std::make_unique<AnalyticArmPlant>(p, limits, options);
  return std::make_unique<SimbodyArmPlant>(p, limits, options);
}

std::unique_ptr<Simulator> MakeSimulator(const ArmPlantBase& plant, IntegratorKind kind,
                                         double rtol, double atol, const Vec2<double>& q0,
                                         const Vec2<double>& v0, const Vec2<double>& tau) {
  auto simulator = std::make_unique<Simulator>(plant);
  IntegratorSettings settings;
  settings.rtol = rtol;
  settings.atol = atol;
  simulator->set_integrator(kind, settings);
  systems::Context& context = simulator->get_mutable_context();
  plant.SetState(&context, q0, v0);
  context.FixInputPort(plant.get_torque_input_port().get_index(), Eigen::Vector2d(tau[0], tau[1]));
  return simulator;
}

struct ArmState {
  Vec2<double> q, v;
};
ArmState GetState(const Simulator& simulator) {
  const auto x = simulator.get_context().get_continuous_state();
  return {{x[0], x[1]}, {x[2], x[3]}};
}

double KineticEnergy(const ArmModel<double>& model, const ArmState& s) {
  const Mat2<double> m = MassMatrix(model, s.q);
  return 0.5 *
         (m(0, 0) * s.v[0] * s.v[0] + 2 * m(0, 1) * s.v[0] * s.v[1] + m(1, 1) * s.v[1] * s.v[1]);
}
// Angular momentum about the base axis: the momentum conjugate to q1, which
// rotates the whole arm (checked against Simbody's system momentum in
// simbody_vs_closed_form_test).
double AngularMomentum(const ArmModel<double>& model, const ArmState& s) {
  const Mat2<double> m = MassMatrix(model, s.q);
  return m(0, 0) * s.v[0] + m(0, 1) * s.v[1];
}

// ---- ports ------------------------------------------------------------------

TEST(ArmPlant, PortsAndOutputs) {
  for (PlantKind kind : {PlantKind::kAnalytic, PlantKind::kSimbody}) {
    SCOPED_TRACE(Name(kind));
    const auto plant = MakePlant(kind, TestArm(9.81), Limits(2.0, 1.5));
    ASSERT_EQ(plant->num_input_ports(), 1);
    ASSERT_EQ(plant->num_output_ports(), 5);
    EXPECT_EQ(plant->num_continuous_states(), 4);
    EXPECT_EQ(plant->GetInputPort("torque").size(), 2);
    const char* names[] = {"state", "position", "velocity", "end_effector", "applied_torque"};
    const int sizes[] = {4, 2, 2, 2, 2};
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(plant->GetOutputPort(names[i]).get_index(), i);
      EXPECT_EQ(plant->GetOutputPort(names[i]).size(), sizes[i]);
      EXPECT_EQ(plant->HasDirectFeedthrough(0, i), i == 4) << names[i];
    }
    auto context = plant->CreateDefaultContext();
    plant->SetState(context.get(), {0.4, -0.7}, {1.1, -2.2});
    context->FixInputPort(0, Eigen::Vector2d(3.0, -1.0));
    const ArmModel<double> model = MakeArmModel<double>(TestArm(9.81), 0.3);
    const Vec2<double> tip = EndEffectorPosition(model, {0.4, -0.7});
    EXPECT_EQ(plant->EvalOutput(*context, 0), Eigen::Vector4d(0.4, -0.7, 1.1, -2.2));
    EXPECT_EQ(plant->EvalOutput(*context, 1), Eigen::Vector2d(0.4, -0.7));
    EXPECT_EQ(plant->EvalOutput(*context, 2), Eigen::Vector2d(1.1, -2.2));
    EXPECT_NEAR(plant->EvalOutput(*context, 3)[0], tip[0], 1e-15);
    EXPECT_NEAR(plant->EvalOutput(*context, 3)[1], tip[1], 1e-15);
    EXPECT_EQ(plant->EvalOutput(*context, 4), Eigen::Vector2d(1.5, -1.0));  // saturated
    // The derivative is [v, q''] under the saturated torque.
    Eigen::VectorXd xdot(4);
    plant->CalcTimeDerivatives(*context, xdot);
    const Vec2<double> a = ForwardDynamics(model, {0.4, -0.7}, {1.1, -2.2}, {1.5, -1.0});
    EXPECT_EQ(xdot[0], 1.1);
    EXPECT_EQ(xdot[1], -2.2);
    EXPECT_NEAR(xdot[2], a[0], 1e-12 * std::abs(a[0]));
    EXPECT_NEAR(xdot[3], a[1], 1e-12 * std::abs(a[1]));
  }
}

TEST(ArmPlant, RejectsBadParameters) {
  ArmParameters bad = TestArm(0.0);
  bad.links[1].length = 0.0;
  EXPECT_THROW(AnalyticArmPlant(bad, Limits(1.0, 1.0)), std::invalid_argument);
  EXPECT_THROW(SimbodyArmPlant(bad, Limits(1.0, 1.0)), std::invalid_argument);
  ArmLimits bad_limits = Limits(1.0, 1.0);
  bad_limits.torque[1] = 0.0;
  EXPECT_THROW(AnalyticArmPlant(TestArm(0.0), bad_limits), std::invalid_argument);
  ArmPlantOptions bad_stop;
  bad_stop.stop.dissipation = -1.0;
  EXPECT_THROW(SimbodyArmPlant(TestArm(0.0), Limits(1.0, 1.0), bad_stop), std::invalid_argument);
}

// ---- saturation -------------------------------------------------------------

TEST(ArmPlant, SaturationClampsAndIsRecorded) {
  const ArmParameters p = TestArm(9.81);
  const ArmLimits limits = Limits(3.0, 2.0);
  const AnalyticArmPlant plant(p, limits);
  // Joint 1 asks for 3x its limit, joint 2 for less than its limit.
  auto over = MakeSimulator(plant, IntegratorKind::kCvodeAdams, 1e-10, 1e-12, {0.1, 0.2}, {0, 0},
                            {-6.0, 1.0});
  // The same run with the torque already at the limit.
  auto at = MakeSimulator(plant, IntegratorKind::kCvodeAdams, 1e-10, 1e-12, {0.1, 0.2}, {0, 0},
                          {-2.0, 1.0});
  over->AdvanceTo(0.5);
  at->AdvanceTo(0.5);
  // The dynamics only see the clamped torque: the two runs are identical.
  EXPECT_EQ(over->get_context().get_continuous_state(), at->get_context().get_continuous_state());
  const SaturationRecord& record = plant.GetSaturation(over->get_context());
  EXPECT_GT(record.checks, 10);
  EXPECT_EQ(record.saturated_checks[0], record.checks);
  EXPECT_EQ(record.saturated_checks[1], 0);
  EXPECT_TRUE(record.was_saturated(0));
  EXPECT_FALSE(record.was_saturated(1));
  EXPECT_EQ(record.first_time[0], 0.0);
  EXPECT_EQ(record.last_time[0], 0.5);
  EXPECT_TRUE(std::isnan(record.first_time[1]));
  EXPECT_EQ(record.peak_request[0], 6.0);
  EXPECT_EQ(record.peak_request[1], 1.0);
  EXPECT_EQ(plant.GetSaturation(at->get_context()).saturated_checks[0], 0);
  EXPECT_EQ(plant.EvalOutput(over->get_context(), 4), Eigen::Vector2d(-2.0, 1.0));
}

// ---- free swing ---------------------------------------------------------------

// How the test bounds integration error. Each step keeps its local error
// within about rtol (relative): a conserved quantity can then drift by at
// most about steps x rtol over a run (errors adding up, no cancellation), and
// two runs of the same system by about the sum of both runs' budgets, for a
// regular (non-chaotic) motion. And the error must be the integrator's: 100x
// tighter tolerances must shrink it at least 10x (the global error of an
// order-p method goes as tol^(p/(p+1)), at least tol^(1/2)).
constexpr double kLooseRtol = 1e-8;
constexpr double kTightRtol = 1e-10;

struct Drift {
  long steps = 0;
  long derivatives = 0;
  double energy = 0;    // worst |E/E0 - 1| over the samples
  double momentum = 0;  // worst |H/H0 - 1|
};

// 10 s of free swing sampled every 0.1 s.
Drift FreeSwing(const ArmPlantBase& plant, IntegratorKind integrator, double rtol) {
  const ArmModel<double> model =
      MakeArmModel<double>(plant.parameters(), plant.parameters().payload);
  const ArmState start{{0.2, 1.0}, {3.0, -4.0}};
  const double energy0 = KineticEnergy(model, start);
  const double momentum0 = AngularMomentum(model, start);
  auto simulator = MakeSimulator(plant, integrator, rtol, rtol / 100, start.q, start.v, {0.0, 0.0});
  Drift drift;
  for (int k = 1; k <= 100; ++k) {
    simulator->AdvanceTo(0.1 * k);
    const ArmState s = GetState(*simulator);
    drift.energy = std::max(drift.energy, std::abs(KineticEnergy(model, s) / energy0 - 1));
    drift.momentum = std::max(drift.momentum, std::abs(AngularMomentum(model, s) / momentum0 - 1));
  }
  EXPECT_TRUE(plant.GetCollisions(simulator->get_context()).empty());
  drift.steps = simulator->get_statistics().steps;
  drift.derivatives = simulator->get_statistics().derivative_evaluations;
  return drift;
}

// No gravity, no torque, no stops: the energy and the angular momentum about
// the base axis are constants of the motion.
TEST(ArmPlant, FreeSwingConservesEnergyAndMomentum) {
  ArmPlantOptions free;
  free.hard_stops = false;
  const ArmLimits limits = Limits(1e3, 5.0);  // never reached
  for (PlantKind kind : {PlantKind::kAnalytic, PlantKind::kSimbody}) {
    const auto plant = MakePlant(kind, TestArm(0.0), limits, free);
    for (IntegratorKind integrator : kIntegrators) {
      SCOPED_TRACE(Name(kind) + " " + systems::ToString(integrator));
      const Drift loose = FreeSwing(*plant, integrator, kLooseRtol);
      const Drift tight = FreeSwing(*plant, integrator, kTightRtol);
      for (const auto& [rtol, d] : {std::pair{kLooseRtol, loose}, std::pair{kTightRtol, tight}}) {
        std::printf(
            "free swing 10 s, %-8s plant, %-11s rtol %.0e: %5ld steps, %6ld "
            "derivatives, relative drift: energy %.2e, momentum %.2e "
            "(budget steps x rtol %.1e)\n",
            Name(kind).c_str(), systems::ToString(integrator).c_str(), rtol, d.steps, d.derivatives,
            d.energy, d.momentum, d.steps * rtol);
        EXPECT_LE(d.energy, d.steps * rtol);
        EXPECT_LE(d.momentum, d.steps * rtol);
      }
      EXPECT_LE(10 * tight.energy, loose.energy);
      EXPECT_LE(10 * tight.momentum, loose.momentum);
    }
  }
}

// ---- the two plants agree -------------------------------------------------------

struct Agreement {
  long steps = 0;    // the larger of the two runs' step counts
  double worst = 0;  // worst max-norm state difference / (1 + |x|)
};

// 3 s under gravity and constant torque (joint 2's beyond its limit, so the
// saturation is part of the run), a regular swing about the equilibrium the
// torques shift; sampled every 0.1 s.
Agreement CompareAnalyticAndSimbody(IntegratorKind integrator, double rtol) {
  const ArmParameters p = TestArm(9.81);
  const ArmLimits limits = Limits(2.5, 0.8);
  const AnalyticArmPlant analytic(p, limits);
  const SimbodyArmPlant simbody(p, limits);
  const Vec2<double> q0{-1.2, 0.5}, v0{0.5, -1.0}, tau{0.5, -1.0};
  auto a = MakeSimulator(analytic, integrator, rtol, rtol / 100, q0, v0, tau);
  auto s = MakeSimulator(simbody, integrator, rtol, rtol / 100, q0, v0, tau);
  Agreement agreement;
  for (int k = 1; k <= 30; ++k) {
    a->AdvanceTo(0.1 * k);
    s->AdvanceTo(0.1 * k);
    const auto xa = a->get_context().get_continuous_state();
    const auto xs = s->get_context().get_continuous_state();
    agreement.worst =
        std::max(agreement.worst, (xa - xs).cwiseAbs().maxCoeff() / (1 + xa.cwiseAbs().maxCoeff()));
  }
  EXPECT_TRUE(simbody.GetSaturation(s->get_context()).was_saturated(1));
  EXPECT_FALSE(simbody.GetSaturation(s->get_context()).was_saturated(0));
  agreement.steps = std::max(a->get_statistics().steps, s->get_statistics().steps);
  return agreement;
}

TEST(ArmPlant, BothPlantsGiveTheSameTrajectory) {
  for (IntegratorKind integrator : kIntegrators) {
    SCOPED_TRACE(systems::ToString(integrator));
    const Agreement loose = CompareAnalyticAndSimbody(integrator, kLooseRtol);
    const Agreement tight = CompareAnalyticAndSimbody(integrator, kTightRtol);
    for (const auto& [rtol, r] : {std::pair{kLooseRtol, loose}, std::pair{kTightRtol, tight}}) {
      std::printf(
          "analytic vs simbody plant, 3 s, %-11s rtol %.0e: %5ld steps, worst state "
          "difference %.2e (budget 2 x steps x rtol %.1e)\n",
          systems::ToString(integrator).c_str(), rtol, r.steps, r.worst, 2 * r.steps * rtol);
      EXPECT_LE(r.worst, 2 * r.steps * rtol);
    }
    EXPECT_LE(10 * tight.worst, loose.worst);
  }
}

// ---- hard stops and collisions ----------------------------------------------------

constexpr double kCrossingTolerance = 1e-9;  // s, the requirement
constexpr double kCollisionRtol = 1e-10;

struct Case {
  PlantKind plant;
  IntegratorKind integrator;
  JointLimitSide side;
};
std::string Describe(const Case& c) {
  return Name(c.plant) + " " + systems::ToString(c.integrator) + " " +
         (c.side == JointLimitSide::kUpper ? "upper" : "lower");
}
std::vector<Case> AllCases() {
  std::vector<Case> cases;
  for (PlantKind plant : {PlantKind::kAnalytic, PlantKind::kSimbody}) {
    for (IntegratorKind integrator : kIntegrators) {
      for (JointLimitSide side : {JointLimitSide::kLower, JointLimitSide::kUpper}) {
        cases.push_back({plant, integrator, side});
      }
    }
  }
  return cases;
}

// Joint 1 into its stop. The arm stretched out (q2 = 0) spinning at w with no
// gravity and no torque turns rigidly: with sin q2 = 0 there are no Coriolis
// torques (h = 0) and C q' = [0, h q1'^2] = 0, so q1 = w t exactly and the
// limit q1 = +-1 is reached at t* = 1 / w. The stop then throws the arm
// back; with no torque and no gravity the energy E = T + k x^2 / 2 can only
// fall (hard_stop.h's law dissipates), so the penetration x never exceeds
// sqrt(2 T0 / k) = w sqrt(M11(q2 = 0) / k).
TEST(ArmPlant, SpinningArmHitsJointOneStopAtTheAnalyticTime) {
  const ArmParameters p = TestArm(0.0);
  ArmLimits limits = Limits(1.0, 5.0);
  limits.position_lower[1] = -2.5;
  limits.position_upper[1] = 2.5;
  const double w = 2.0, crossing = 1.0 / w;
  const ArmModel<double> model = MakeArmModel<double>(p, p.payload);
  const ArmPlantOptions options;  // default stop
  const double max_penetration =
      w * std::sqrt(MassMatrix(model, {0.0, 0.0})(0, 0) / options.stop.stiffness);
  for (const Case& c : AllCases()) {
    SCOPED_TRACE(Describe(c));
    const auto plant = MakePlant(c.plant, p, limits, options);
    const double sign = c.side == JointLimitSide::kUpper ? 1.0 : -1.0;
    const double limit = sign * 1.0;
    auto simulator = MakeSimulator(*plant, c.integrator, kCollisionRtol, kCollisionRtol / 100,
                                   {0.0, 0.0}, {sign * w, 0.0}, {0.0, 0.0});
    simulator->AdvanceTo(crossing - 1e-3);
    EXPECT_TRUE(plant->GetCollisions(simulator->get_context()).empty());
    // Through the impact, sampled finely enough to see the deepest point
    // (the contact lasts about pi sqrt(M11 / k) = 13 ms).
    double deepest = 0;
    for (int k = 1; k <= 400; ++k) {
      simulator->AdvanceTo(crossing - 1e-3 + 1e-4 * k);
      deepest = std::max(deepest, sign * (GetState(*simulator).q[0] - limit));
    }
    const std::vector<CollisionEvent>& collisions = plant->GetCollisions(simulator->get_context());
    ASSERT_EQ(collisions.size(), 1u);
    const CollisionEvent& hit = collisions[0];
    std::printf(
        "joint-1 stop, %-30s crossing time error %.1e s, speed error %.1e, "
        "deepest penetration %.3e rad (bound %.3e)\n",
        Describe(c).c_str(), hit.time - crossing, hit.speed - w, deepest, max_penetration);
    EXPECT_EQ(hit.joint, 0);
    EXPECT_EQ(hit.limit, c.side);
    EXPECT_NEAR(hit.time, crossing, kCrossingTolerance);
    EXPECT_NEAR(hit.speed, w, kCrossingTolerance * w);
    EXPECT_NEAR(hit.position, limit, kCrossingTolerance * w);
    EXPECT_GT(deepest, 0.0);  // the stop is compliant: the joint does go in
    EXPECT_LE(deepest, max_penetration);
    // The stop threw the joint back out: moving away from the limit.
    EXPECT_LT(sign * GetState(*simulator).v[0], 0.0);
    EXPECT_LT(sign * (GetState(*simulator).q[0] - limit), 0.0);
  }
}

// Joint 2 into its stop and held there. With link 2's centre of mass on its
// joint (c2 = 0) and no payload, beta = m2' l1 c2' = 0: M is constant and
// C q' = 0, so with no gravity and constant torques tau = (0, tau2) both
// joints move with constant acceleration, q'' = M^-1 tau:
//   q2(t) = tau2 M11 / det0 * t^2 / 2, reaching the limit +-l at
//   t* = sqrt(2 l det0 / (M11 |tau2|)).
// The torque keeps pressing joint 2 into the stop. Bounds: tau1 = 0 keeps
// p1 = M11 q1' + M12 q2' = 0; the energy E = T + k x^2 / 2 - tau2 (q2 - q2(t*))
// can only fall from T(t*), so the penetration x obeys
// k x^2 / 2 <= T(t*) + |tau2| x, i.e. x <= (|tau2| + sqrt(tau2^2 + 2 k T(t*))) / k.
// At rest the stop carries tau2 alone: x = |tau2| / k.
TEST(ArmPlant, PushedJointTwoHitsItsStopAtTheAnalyticTimeAndIsHeld) {
  ArmParameters p = TestArm(0.0);
  p.links[1].com = 0.0;
  p.links[1].inertia = p.links[1].mass * std::pow(p.links[1].length, 2) / 12;
  p.payload = 0.0;
  ArmLimits limits = Limits(0.5, 5.0);
  limits.position_lower[0] = -3.0;
  limits.position_upper[0] = 3.0;
  const ArmModel<double> model = MakeArmModel<double>(p, 0.0);
  ASSERT_EQ(model.beta, 0.0);
  const double tau2 = 0.5;
  const Mat2<double> m = MassMatrix(model, {0.0, 0.0});
  const double accel2 = tau2 * m(0, 0) / model.det0;
  const double crossing = std::sqrt(2 * 0.5 / accel2);
  // Speeds at t*: q2' = accel2 t*, q1' = -M12 q2' / M11.
  const Vec2<double> v_hit{-m(0, 1) / m(0, 0) * accel2 * crossing, accel2 * crossing};
  const double kinetic_hit = KineticEnergy(model, {{0.0, 0.0}, v_hit});
  const ArmPlantOptions options;
  const double k = options.stop.stiffness;
  const double max_penetration = (tau2 + std::sqrt(tau2 * tau2 + 2 * k * kinetic_hit)) / k;
  const double rest_penetration = tau2 / k;
  for (const Case& c : AllCases()) {
    SCOPED_TRACE(Describe(c));
    const auto plant = MakePlant(c.plant, p, limits, options);
    const double sign = c.side == JointLimitSide::kUpper ? 1.0 : -1.0;
    const double limit = sign * 0.5;
    auto simulator = MakeSimulator(*plant, c.integrator, kCollisionRtol, kCollisionRtol / 100,
                                   {0.0, 0.0}, {0.0, 0.0}, {0.0, sign * tau2});
    simulator->AdvanceTo(crossing - 1e-3);
    EXPECT_TRUE(plant->GetCollisions(simulator->get_context()).empty());
    double deepest = 0;
    for (int i = 1; i <= 200; ++i) {
      simulator->AdvanceTo(crossing - 1e-3 + 1e-4 * i);
      deepest = std::max(deepest, sign * (GetState(*simulator).q[1] - limit));
    }
    const CollisionEvent hit = plant->GetCollisions(simulator->get_context()).at(0);
    // Held for 3 s: never deeper than the bound, and at the end resting on
    // the stop with the static penetration x = |tau2| / k (5e-5 rad) to 2 %
    // (1e-6 rad), at less than 1e-5 rad/s.
    for (int i = 1; i <= 300; ++i) {
      simulator->AdvanceTo(crossing + 0.019 + 0.01 * i);
      deepest = std::max(deepest, sign * (GetState(*simulator).q[1] - limit));
    }
    const ArmState end = GetState(*simulator);
    const long collisions =
        static_cast<long>(plant->GetCollisions(simulator->get_context()).size());
    std::printf(
        "joint-2 stop, %-30s crossing time error %.1e s, speed error %.1e, "
        "deepest %.3e rad (bound %.3e), after 3 s: %.2e rad from the rest "
        "penetration, speed %.1e rad/s, %ld collisions (bounces)\n",
        Describe(c).c_str(), hit.time - crossing, hit.speed - v_hit[1], deepest, max_penetration,
        sign * (end.q[1] - limit) - rest_penetration, std::abs(end.v[1]), collisions);
    EXPECT_EQ(hit.joint, 1);
    EXPECT_EQ(hit.limit, c.side);
    EXPECT_NEAR(hit.time, crossing, kCrossingTolerance);
    EXPECT_NEAR(hit.speed, v_hit[1], kCrossingTolerance * accel2);
    EXPECT_NEAR(hit.position, limit, kCrossingTolerance * v_hit[1]);
    EXPECT_LE(deepest, max_penetration);
    EXPECT_NEAR(sign * (end.q[1] - limit), rest_penetration, 0.02 * rest_penetration);
    EXPECT_LT(std::abs(end.v[1]), 1e-5);
    for (const CollisionEvent& e : plant->GetCollisions(simulator->get_context())) {
      EXPECT_EQ(e.joint, 1);
      EXPECT_EQ(e.limit, c.side);
    }
  }
}

// Without hard stops the witnesses still record the crossing, and the joint
// goes through the limit unopposed.
TEST(ArmPlant, WitnessesWorkWithoutStops) {
  ArmPlantOptions no_stops;
  no_stops.hard_stops = false;
  ArmLimits limits = Limits(1.0, 5.0);
  for (PlantKind kind : {PlantKind::kAnalytic, PlantKind::kSimbody}) {
    SCOPED_TRACE(Name(kind));
    const auto plant = MakePlant(kind, TestArm(0.0), limits, no_stops);
    auto simulator = MakeSimulator(*plant, IntegratorKind::kCvodeAdams, kCollisionRtol,
                                   kCollisionRtol / 100, {0.0, 0.0}, {2.0, 0.0}, {0.0, 0.0});
    simulator->AdvanceTo(1.0);
    const auto& collisions = plant->GetCollisions(simulator->get_context());
    ASSERT_EQ(collisions.size(), 1u);
    EXPECT_NEAR(collisions[0].time, 0.5, kCrossingTolerance);
    EXPECT_NEAR(GetState(*simulator).q[0], 2.0, 1e-8);  // unopposed: q1 = 2 t
  }
}

}  // namespace
}  // namespace armguard::multibody
