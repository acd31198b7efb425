// Simbody (the independent truth model) against the closed form of
// docs/method.md section 1: M, C q', G, forward dynamics, the hard-stop law,
// the end effector and the energy / momentum the plant tests rely on.
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/hard_stop.h"
#include "armguard/multibody/simbody_arm.h"

namespace armguard::multibody {
namespace {

constexpr double kTolerance = 1e-12;
constexpr double kPi = 3.14159265358979323846;

// Random arm: masses 0.2-5 kg, lengths 0.1-1.5 m, centre of mass anywhere on
// the link (ends included), inertia 0 to m l^2 / 3 (a thin link's central
// inertia lies between a point mass and a rod's 1/12; wider covers more).
ArmParameters RandomArm(std::mt19937_64& rng, bool payload, bool gravity) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ArmParameters p;
  for (LinkParameters& link : p.links) {
    link.mass = 0.2 + 4.8 * unit(rng);
    link.length = 0.1 + 1.4 * unit(rng);
    link.com = link.length * unit(rng);
    link.inertia = link.mass * link.length * link.length / 3.0 * unit(rng);
  }
  p.payload = payload ? 3.0 * unit(rng) : 0.0;
  p.gravity = gravity ? 9.81 : 0.0;
  return p;
}

double MaxAbs(const Vec2<double>& a) { return std::max(std::abs(a[0]), std::abs(a[1])); }
double MaxDiff(const Vec2<double>& a, const Vec2<double>& b) {
  return std::max(std::abs(a[0] - b[0]), std::abs(a[1] - b[1]));
}

struct Worst {
  double mass = 0, bias = 0, gravity = 0, acceleration = 0, end_effector = 0;
  double kinetic = 0, potential = 0, momentum = 0;
};

// Relative errors are taken against the size of the terms that make up each
// quantity (the sum of their magnitudes), so that a value that happens to
// cancel to near 0 (C q' at q2 ~ 0, G near the horizontal) is judged against
// the round-off its terms carry rather than against itself:
//   M: max |M_ij|;  C q': beta (v1^2 + 2|v1 v2| + v2^2);  G: |g1| + |g2|;
//   q'': ||M^-1||_max (|tau| + |C q'| + |G|)_max (the accuracy any backward
//   stable solve has);  end effector: l1 + l2;  energies: their terms.
void CompareOneConfiguration(bool payload, bool gravity, int arms, int states_per_arm,
                             std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-kPi, kPi), speed(-5.0, 5.0), torque(-10.0, 10.0);
  Worst worst;
  int evaluated = 0;
  for (int a = 0; a < arms; ++a) {
    const ArmParameters p = RandomArm(rng, payload, gravity);
    const SimbodyArm simbody(p);
    const ArmModel<double> model = MakeArmModel<double>(p, p.payload);
    const ArmParameters r = WithSlenderRodDefaults(p);
    for (int s = 0; s < states_per_arm; ++s, ++evaluated) {
      const Vec2<double> q{angle(rng), angle(rng)}, v{speed(rng), speed(rng)},
          tau{torque(rng), torque(rng)};

      const Mat2<double> m_ref = MassMatrix(model, q);
      const Mat2<double> m_sim = simbody.CalcMassMatrix(q);
      double m_scale = 0, m_err = 0;
      for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 2; ++j) {
          m_scale = std::max(m_scale, std::abs(m_ref(i, j)));
          m_err = std::max(m_err, std::abs(m_ref(i, j) - m_sim(i, j)));
        }
      }
      worst.mass = std::max(worst.mass, m_err / m_scale);

      const Vec2<double> c_ref = CoriolisTimesVelocity(model, q, v);
      const Vec2<double> c_sim = simbody.CalcBiasTorque(q, v);
      const double c_scale =
          std::abs(model.beta) * (v[0] * v[0] + 2 * std::abs(v[0] * v[1]) + v[1] * v[1]);
      if (c_scale > 0) worst.bias = std::max(worst.bias, MaxDiff(c_ref, c_sim) / c_scale);

      const Vec2<double> g_ref = Gravity(model, q);
      const Vec2<double> g_sim = simbody.CalcGravityTorque(q);
      if (gravity) {
        const double g_scale = std::abs(model.gravity1) + std::abs(model.gravity2);
        worst.gravity = std::max(worst.gravity, MaxDiff(g_ref, g_sim) / g_scale);
      } else {
        EXPECT_EQ(MaxAbs(g_sim), 0.0);
      }

      const Vec2<double> a_ref = ForwardDynamics(model, q, v, tau);
      const Vec2<double> a_sim = simbody.CalcForwardDynamics(q, v, tau);
      const Mat2<double> inv = InverseMassMatrix(model, q);
      const double inv_norm =
          std::max({std::abs(inv(0, 0)), std::abs(inv(0, 1)), std::abs(inv(1, 1))});
      const double a_scale = inv_norm * (MaxAbs(tau) + MaxAbs(c_ref) + MaxAbs(g_ref));
      worst.acceleration = std::max(worst.acceleration, MaxDiff(a_ref, a_sim) / a_scale);

      const Vec2<double> e_ref = EndEffectorPosition(model, q);
      const Vec2<double> e_sim = simbody.CalcEndEffectorPosition(q);
      worst.end_effector =
          std::max(worst.end_effector, MaxDiff(e_ref, e_sim) / (model.length1 + model.length2));

      // T = v^T M v / 2; the momentum conjugate to q1, (M v)_1, is the arm's
      // angular momentum about the base axis (q1 rotates the whole arm).
      const double kinetic_ref = 0.5 * (m_ref(0, 0) * v[0] * v[0] + 2 * m_ref(0, 1) * v[0] * v[1] +
                                        m_ref(1, 1) * v[1] * v[1]);
      const double kinetic_scale =
          0.5 * (m_scale * (v[0] * v[0] + 2 * std::abs(v[0] * v[1]) + v[1] * v[1]));
      worst.kinetic = std::max(
          worst.kinetic, std::abs(simbody.CalcKineticEnergy(q, v) - kinetic_ref) / kinetic_scale);
      const double momentum_ref = m_ref(0, 0) * v[0] + m_ref(0, 1) * v[1];
      worst.momentum =
          std::max(worst.momentum, std::abs(simbody.CalcAngularMomentum(q, v) - momentum_ref) /
                                       (m_scale * (std::abs(v[0]) + std::abs(v[1]))));
      if (gravity) {
        // V = g (m1 c1 y-part + m2 (l1 sin q1 + c2 sin q12) + m_p y_tip).
        const double m1 = r.links[0].mass, c1 = r.links[0].com, l1 = r.links[0].length;
        const double m2 = r.links[1].mass, c2 = r.links[1].com, l2 = r.links[1].length;
        const double s1 = std::sin(q[0]), s12 = std::sin(q[0] + q[1]);
        const double potential_ref = r.gravity * (m1 * c1 * s1 + m2 * (l1 * s1 + c2 * s12) +
                                                  r.payload * (l1 * s1 + l2 * s12));
        const double potential_scale =
            r.gravity * (m1 * c1 + m2 * (l1 + c2) + r.payload * (l1 + l2));
        worst.potential =
            std::max(worst.potential,
                     std::abs(simbody.CalcPotentialEnergy(q, v) - potential_ref) / potential_scale);
      }
    }
  }
  EXPECT_EQ(evaluated, arms * states_per_arm);
  std::printf(
      "payload %d gravity %d, %d states: worst relative M %.2e  Cq' %.2e  G %.2e  "
      "q'' %.2e  p_E %.2e  T %.2e  V %.2e  H %.2e\n",
      payload, gravity, evaluated, worst.mass, worst.bias, worst.gravity, worst.acceleration,
      worst.end_effector, worst.kinetic, worst.potential, worst.momentum);
  EXPECT_LE(worst.mass, kTolerance);
  EXPECT_LE(worst.bias, kTolerance);
  EXPECT_LE(worst.gravity, kTolerance);
  EXPECT_LE(worst.acceleration, kTolerance);
  EXPECT_LE(worst.end_effector, kTolerance);
  EXPECT_LE(worst.kinetic, kTolerance);
  EXPECT_LE(worst.potential, kTolerance);
  EXPECT_LE(worst.momentum, kTolerance);
}

// 10^4 random states (100 random arms x 100 states) per configuration.
TEST(SimbodyVsClosedForm, NoPayloadNoGravity) {
  CompareOneConfiguration(false, false, 100, 100, 1);
}
TEST(SimbodyVsClosedForm, PayloadNoGravity) { CompareOneConfiguration(true, false, 100, 100, 2); }
TEST(SimbodyVsClosedForm, NoPayloadGravity) { CompareOneConfiguration(false, true, 100, 100, 3); }
TEST(SimbodyVsClosedForm, PayloadGravity) { CompareOneConfiguration(true, true, 100, 100, 4); }

// The defaults (com, inertia < 0) resolve to slender rods in both models.
TEST(SimbodyVsClosedForm, SlenderRodDefaults) {
  ArmParameters p;
  p.links[0] = {2.0, 0.8, -1.0, -1.0};
  p.links[1] = {1.0, 0.6, -1.0, -1.0};
  p.payload = 0.5;
  p.gravity = 9.81;
  const SimbodyArm simbody(p);
  const ArmModel<double> model = MakeArmModel<double>(p, p.payload);
  const Vec2<double> q{0.3, -1.1}, v{1.5, -2.0}, tau{1.0, -0.5};
  const Vec2<double> a_ref = ForwardDynamics(model, q, v, tau);
  const Vec2<double> a_sim = simbody.CalcForwardDynamics(q, v, tau);
  EXPECT_NEAR(a_sim[0], a_ref[0], kTolerance * MaxAbs(a_ref));
  EXPECT_NEAR(a_sim[1], a_ref[1], kTolerance * MaxAbs(a_ref));
  EXPECT_DOUBLE_EQ(simbody.parameters().links[1].com, 0.3);
}

// Simbody's Force::MobilityLinearStop is the law of hard_stop.h, and the
// stopped forward dynamics are the closed form with StopTorque added to tau.
TEST(SimbodyVsClosedForm, HardStops) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0), speed(-5.0, 5.0), torque(-10.0, 10.0);
  const HardStopSettings stops{2e4, 0.7};
  double worst_stop = 0, worst_acceleration = 0;
  int inside = 0, beyond = 0, pulling_clamped = 0;
  for (int a = 0; a < 20; ++a) {
    const ArmParameters p = RandomArm(rng, a % 2 == 0, a % 4 < 2);
    ArmLimits limits;
    for (int j = 0; j < 2; ++j) {
      limits.position_lower[j] = -2.5 + 2.0 * unit(rng);
      limits.position_upper[j] = limits.position_lower[j] + 0.2 + 2.0 * unit(rng);
      limits.velocity[j] = 5.0;
      limits.torque[j] = 10.0;
    }
    const SimbodyArm simbody(p, limits, stops);
    ASSERT_TRUE(simbody.has_hard_stops());
    const ArmModel<double> model = MakeArmModel<double>(p, p.payload);
    for (int s = 0; s < 250; ++s) {
      Vec2<double> q;
      for (int j = 0; j < 2; ++j) {
        // Half the samples beyond a limit by up to 0.05 rad.
        const double lo = limits.position_lower[j], hi = limits.position_upper[j];
        const double u = unit(rng);
        q[j] = u < 0.25  ? lo - 0.05 * unit(rng)
               : u < 0.5 ? hi + 0.05 * unit(rng)
                         : lo + (hi - lo) * unit(rng);
      }
      const Vec2<double> v{speed(rng), speed(rng)}, tau{torque(rng), torque(rng)};
      Vec2<double> stop_ref;
      double stop_scale = 0;
      for (int j = 0; j < 2; ++j) {
        stop_ref[j] =
            StopTorque(q[j], v[j], limits.position_lower[j], limits.position_upper[j], stops);
        const double x =
            std::max({q[j] - limits.position_upper[j], limits.position_lower[j] - q[j], 0.0});
        stop_scale =
            std::max(stop_scale, stops.stiffness * x * (1 + stops.dissipation * std::abs(v[j])));
        if (x == 0)
          ++inside;
        else if (stop_ref[j] == 0)
          ++pulling_clamped;
        else
          ++beyond;
      }
      const Vec2<double> stop_sim = simbody.CalcStopTorque(q, v);
      if (stop_scale > 0) {
        worst_stop = std::max(worst_stop, MaxDiff(stop_ref, stop_sim) / stop_scale);
      } else {
        EXPECT_EQ(MaxAbs(stop_sim), 0.0);
      }
      const Vec2<double> total{tau[0] + stop_ref[0], tau[1] + stop_ref[1]};
      const Vec2<double> a_ref = ForwardDynamics(model, q, v, total);
      const Vec2<double> a_sim = simbody.CalcForwardDynamics(q, v, tau);
      const Mat2<double> inv = InverseMassMatrix(model, q);
      const double inv_norm =
          std::max({std::abs(inv(0, 0)), std::abs(inv(0, 1)), std::abs(inv(1, 1))});
      const double a_scale =
          inv_norm * (MaxAbs(tau) + stop_scale + MaxAbs(CoriolisTimesVelocity(model, q, v)) +
                      MaxAbs(Gravity(model, q)));
      worst_acceleration = std::max(worst_acceleration, MaxDiff(a_ref, a_sim) / a_scale);
    }
  }
  std::printf(
      "hard stops: %d joint samples inside, %d pushed, %d clamped (no pull); "
      "worst relative stop torque %.2e, q'' %.2e\n",
      inside, beyond, pulling_clamped, worst_stop, worst_acceleration);
  // Every branch of the law was exercised.
  EXPECT_GT(inside, 100);
  EXPECT_GT(beyond, 100);
  EXPECT_GT(pulling_clamped, 10);
  EXPECT_LE(worst_stop, kTolerance);
  EXPECT_LE(worst_acceleration, kTolerance);
}

// A torque change with q and v unchanged must change q'' (the torques live
// in the Simbody State: docs/platform.md item 7).
TEST(SimbodyVsClosedForm, TorqueChangeIsNotStale) {
  ArmParameters p;
  p.links[0] = {1.0, 0.5, 0.25, 0.02};
  p.links[1] = {0.7, 0.4, 0.2, 0.01};
  const SimbodyArm simbody(p);
  const ArmModel<double> model = MakeArmModel<double>(p, 0.0);
  const Vec2<double> q{0.1, 0.2}, v{0.3, 0.4};
  for (const Vec2<double>& tau :
       {Vec2<double>{0, 0}, Vec2<double>{1, 0}, Vec2<double>{1, -2}, Vec2<double>{0, 0}}) {
    const Vec2<double> a_ref = ForwardDynamics(model, q, v, tau);
    const Vec2<double> a_sim = simbody.CalcForwardDynamics(q, v, tau);
    EXPECT_NEAR(a_sim[0], a_ref[0], 1e-12 * (1 + MaxAbs(a_ref)));
    EXPECT_NEAR(a_sim[1], a_ref[1], 1e-12 * (1 + MaxAbs(a_ref)));
  }
}

// Simbody's own integrators (the benchmark's reference) conserve energy and
// the angular momentum about the base axis in a free swing without gravity
// or torque, to about their accuracy setting.
TEST(SimbodyVsClosedForm, OwnIntegratorsConserve) {
  ArmParameters p;
  p.links[0] = {1.2, 0.6, -1.0, -1.0};
  p.links[1] = {0.8, 0.5, -1.0, -1.0};
  p.payload = 0.3;
  const SimbodyArm simbody(p);
  const Vec2<double> q0{0.2, 1.0}, v0{3.0, -4.0};
  const double energy0 = simbody.CalcKineticEnergy(q0, v0);
  const double momentum0 = simbody.CalcAngularMomentum(q0, v0);
  for (const SimbodyIntegratorKind kind :
       {SimbodyIntegratorKind::kRungeKuttaMerson, SimbodyIntegratorKind::kCPodes}) {
    const double accuracy = 1e-9;
    const SimbodyRunResult run =
        simbody.SimulateWithSimbodyIntegrator(q0, v0, {0, 0}, 2.0, accuracy, kind);
    EXPECT_DOUBLE_EQ(run.time, 2.0);
    EXPECT_GT(run.steps_taken, 10);
    EXPECT_GE(run.realizations, run.steps_taken);
    const double energy = simbody.CalcKineticEnergy(run.q, run.v);
    const double momentum = simbody.CalcAngularMomentum(run.q, run.v);
    std::printf(
        "Simbody %s, accuracy %.0e, 2 s: %ld steps, %ld realizations, "
        "relative energy drift %.2e, momentum drift %.2e\n",
        kind == SimbodyIntegratorKind::kCPodes ? "CPodes" : "RK-Merson", accuracy, run.steps_taken,
        run.realizations, std::abs(energy / energy0 - 1), std::abs(momentum / momentum0 - 1));
    // A few hundred steps, each within the accuracy: allow 100 x accuracy.
    EXPECT_LT(std::abs(energy / energy0 - 1), 100 * accuracy);
    EXPECT_LT(std::abs(momentum / momentum0 - 1), 100 * accuracy);
  }
}

TEST(SimbodyVsClosedForm, RejectsBadInput) {
  ArmParameters p;
  p.links[0].mass = -1.0;
  EXPECT_THROW(SimbodyArm{p}, std::invalid_argument);
  ArmParameters good;
  ArmLimits limits;
  limits.position_lower = {-1, -1};
  limits.position_upper = {1, 1};
  limits.velocity = {1, 1};
  limits.torque = {1, 1};
  EXPECT_THROW((SimbodyArm{good, limits, HardStopSettings{-1.0, 1.0}}), std::invalid_argument);
  const SimbodyArm arm(good);
  EXPECT_THROW(arm.SimulateWithSimbodyIntegrator({0, 0}, {0, 0}, {0, 0}, 1.0, 0.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace armguard::multibody
