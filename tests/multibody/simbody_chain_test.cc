// SimbodyChain, built in Simbody from a SerialChain's description, against
// the canonical model's dynamics (chain_dynamics.h) on the presets and on
// random chains; and against SimbodyArm for the paper's arm.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "armguard/multibody/chain_dynamics.h"
#include "armguard/multibody/chain_presets.h"
#include "armguard/multibody/simbody_arm.h"
#include "armguard/multibody/simbody_chain.h"
#include "armguard/systems/framework/configuration_error.h"
#include "armguard/testing/chain_vectors.h"
#include "armguard/testing/random_chain.h"

namespace armguard::multibody {
namespace {

using testing::ToEigen;
using testing::ToJoint;

constexpr double kTolerance = 1e-12;
constexpr double kPi = 3.14159265358979323846;

double MaxNorm(const Eigen::MatrixXd& x) { return x.cwiseAbs().maxCoeff(); }

// The scales a chain's quantities are measured against. The reach L bounds
// every point's distance from the base origin; the inertia scale bounds
// every entry of M (each body's inertia about any joint axis is at most its
// central inertia's largest moment plus m L^2).
struct ChainScale {
  double reach = 0;    // m
  double mass = 0;     // kg, payload included
  double inertia = 0;  // kg m^2
};
ChainScale ScaleOf(const SerialChain& chain) {
  ChainScale scale;
  double largest_com = 0;
  for (int i = 0; i < chain.size(); ++i) {
    scale.reach += chain.joints[i].origin.norm();
    largest_com = std::max(largest_com, chain.links[i].com.norm());
  }
  scale.reach += std::max(largest_com, chain.tool.norm());
  double central = 0;
  for (const ChainLink& link : chain.links) {
    scale.mass += link.mass;
    central += link.inertia.trace() / 2;  // at least the largest principal moment
  }
  scale.mass += chain.payload;
  scale.inertia = central + scale.mass * scale.reach * scale.reach;
  return scale;
}

// Relative differences, and how they are measured. Each is the max-norm of
// the difference over the max-norm of the reference, with an absolute floor
// of kFloor times the problem's own scale for that quantity, so that a
// vector that happens to nearly cancel (gravity torques of an arm hanging
// straight) is judged against the round-off its terms carry:
//   M: the inertia scale; torques: the inertia scale times (|a| + |v|^2)
//   plus mass x reach x |g|; the tool: the reach.
// The entries of M are also checked one by one against sqrt(M_ii M_jj)
// (>= |M_ij| for a positive definite M), which sees the wrist's small
// entries that the matrix norm does not. Accelerations are judged as any
// backward-stable solve is: |a_sim - a_ref| <= tol ||M^-1|| (|tau| + |bias|).
constexpr double kFloor = 1e-3;

struct Worst {
  double mass = 0, mass_entries = 0, inverse = 0, gravity = 0, bias = 0, coriolis = 0;
  double tool = 0, forward = 0, kinetic = 0;
  long states = 0;
  void Merge(const Worst& other) {
    mass = std::max(mass, other.mass);
    mass_entries = std::max(mass_entries, other.mass_entries);
    inverse = std::max(inverse, other.inverse);
    gravity = std::max(gravity, other.gravity);
    bias = std::max(bias, other.bias);
    coriolis = std::max(coriolis, other.coriolis);
    tool = std::max(tool, other.tool);
    forward = std::max(forward, other.forward);
    kinetic = std::max(kinetic, other.kinetic);
    states += other.states;
  }
  double Largest() const {
    return std::max({mass, mass_entries, inverse, gravity, bias, coriolis, tool, forward, kinetic});
  }
  void Print(const char* what) const {
    std::printf(
        "%-28s %6ld states, worst relative: M %.1e  M_ij %.1e  ID %.1e  G %.1e  bias %.1e  "
        "Cv %.1e  tool %.1e  q'' %.1e  T %.1e\n",
        what, states, mass, mass_entries, inverse, gravity, bias, coriolis, tool, forward, kinetic);
  }
};

double Relative(const Eigen::MatrixXd& sim, const Eigen::MatrixXd& ref, double scale) {
  return MaxNorm(sim - ref) / std::max(MaxNorm(ref), kFloor * scale);
}

// `reference` through chain_dynamics.h against `simbody` (built from the
// same chain, or from a perturbed one) at `states` random states.
Worst Compare(const SerialChain& reference, const SimbodyChain& simbody, int states,
              std::mt19937_64& rng) {
  const int n = reference.size();
  const ChainModel<double> model = MakeChainModel<double>(reference, reference.payload);
  const ChainScale scale = ScaleOf(reference);
  const double g = reference.gravity.norm();
  SerialChain no_gravity = simbody.chain();
  no_gravity.gravity.setZero();
  const SimbodyChain weightless(no_gravity);
  std::uniform_real_distribution<double> angle(-kPi, kPi), speed(-3.0, 3.0), accel(-10.0, 10.0),
      torque(-20.0, 20.0);
  Worst worst;
  for (int s = 0; s < states; ++s, ++worst.states) {
    JointVector<double> q{}, v{}, a{}, tau{};
    for (int i = 0; i < n; ++i) {
      q[i] = angle(rng);
      v[i] = speed(rng);
      a[i] = accel(rng);
      tau[i] = torque(rng);
    }
    const Eigen::VectorXd qe = ToEigen(q, n), ve = ToEigen(v, n), ae = ToEigen(a, n);
    const double v_max = MaxNorm(ve), a_max = MaxNorm(ae);
    const double torque_scale =
        scale.inertia * (a_max + v_max * v_max) + scale.mass * scale.reach * g;

    const Eigen::MatrixXd m_ref = ToEigen(MassMatrix(model, q), n);
    const Eigen::MatrixXd m_sim = simbody.CalcMassMatrix(qe);
    worst.mass = std::max(worst.mass, Relative(m_sim, m_ref, scale.inertia));
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        worst.mass_entries = std::max(worst.mass_entries, std::abs(m_sim(i, j) - m_ref(i, j)) /
                                                              std::sqrt(m_ref(i, i) * m_ref(j, j)));
      }
    }

    const Eigen::VectorXd id_ref = ToEigen(InverseDynamics(model, q, v, a), n);
    worst.inverse = std::max(
        worst.inverse, Relative(simbody.CalcInverseDynamics(qe, ve, ae), id_ref, torque_scale));

    const Eigen::VectorXd g_ref = ToEigen(Gravity(model, q), n);
    const Eigen::VectorXd g_sim = simbody.CalcGravityTorque(qe);
    const double gravity_scale = std::max(scale.mass * scale.reach * g, 1e-300);
    worst.gravity = std::max(worst.gravity, Relative(g_sim, g_ref, gravity_scale));

    const Eigen::VectorXd bias_ref = ToEigen(BiasTorque(model, q, v), n);
    const Eigen::VectorXd bias_sim = simbody.CalcBiasTorque(qe, ve);
    const double bias_scale = scale.inertia * v_max * v_max + scale.mass * scale.reach * g;
    worst.bias = std::max(worst.bias, Relative(bias_sim, bias_ref, bias_scale));
    // C v on its own from a Simbody chain without gravity: bias - G would
    // carry gravity's round-off into a possibly much smaller C v.
    worst.coriolis =
        std::max(worst.coriolis, Relative(weightless.CalcBiasTorque(qe, ve),
                                          ToEigen(CoriolisTimesVelocity(model, q, v), n),
                                          scale.inertia * v_max * v_max));

    const Vec3<double> tool = ToolPosition(model, q);
    const Eigen::Vector3d tool_ref(tool[0], tool[1], tool[2]);
    worst.tool =
        std::max(worst.tool, Relative(simbody.CalcToolPosition(qe), tool_ref, scale.reach));

    const Eigen::VectorXd tau_e = ToEigen(tau, n);
    const Eigen::VectorXd a_ref = ToEigen(ForwardDynamics(model, q, v, tau), n);
    const Eigen::VectorXd a_sim = simbody.CalcForwardDynamics(qe, ve, tau_e);
    const double solve_scale = m_ref.inverse().cwiseAbs().rowwise().sum().maxCoeff() *
                               (MaxNorm(tau_e) + MaxNorm(bias_ref));
    worst.forward = std::max(worst.forward, MaxNorm(a_sim - a_ref) / solve_scale);

    const double kinetic_ref = 0.5 * ve.dot(m_ref * ve);
    const double kinetic_scale = 0.5 * scale.inertia * v_max * v_max * n * n;
    worst.kinetic =
        std::max(worst.kinetic, std::abs(simbody.CalcKineticEnergy(qe, ve) - kinetic_ref) /
                                    std::max(kinetic_ref, kFloor * kinetic_scale));
  }
  return worst;
}

void ExpectWithinTolerance(const Worst& worst) {
  EXPECT_LE(worst.mass, kTolerance);
  EXPECT_LE(worst.mass_entries, kTolerance);
  EXPECT_LE(worst.inverse, kTolerance);
  EXPECT_LE(worst.gravity, kTolerance);
  EXPECT_LE(worst.bias, kTolerance);
  EXPECT_LE(worst.coriolis, kTolerance);
  EXPECT_LE(worst.tool, kTolerance);
  EXPECT_LE(worst.forward, kTolerance);
  EXPECT_LE(worst.kinetic, kTolerance);
}

// ---- random chains ------------------------------------------------------------

// The shared random arms (testing/random_chain.h): joints placed anywhere
// with random orientations and axes, or DH tables (half the twists
// multiples of pi/2, which the builders snap to exact permutations) whose
// z axes are then turned: a quarter stay z, a quarter become other signed
// coordinate axes, half random ones.
enum class ChainKind { kPlaced, kStandardDh, kModifiedDh };

SerialChain RandomChainOf(ChainKind kind, std::mt19937_64& rng) {
  std::uniform_int_distribution<int> joints(1, kMaxChainJoints), axis_kind(0, 3), coordinate(0, 2);
  std::uniform_real_distribution<double> unit(0.0, 1.0), centred(-1.0, 1.0);
  const int n = joints(rng);
  if (kind == ChainKind::kPlaced) {
    SerialChain chain = testing::RandomChain(rng, n);
    chain.name = "random placed";
    return chain;
  }
  const bool modified = kind == ChainKind::kModifiedDh;
  const std::vector<DhRow> rows = testing::RandomDhTable(rng, n);
  const std::vector<ChainLink> links = testing::RandomLinks(rng, n);
  SerialChain chain = modified ? FromModifiedDh(rows, links) : FromStandardDh(rows, links);
  chain.name = modified ? "random modified DH" : "random standard DH";
  for (ChainJoint& joint : chain.joints) {
    switch (axis_kind(rng)) {
      case 0:
        break;
      case 1:
        joint.axis = Eigen::Vector3d::Zero();
        joint.axis[coordinate(rng)] = unit(rng) < 0.5 ? -1.0 : 1.0;
        break;
      default:
        joint.axis = testing::RandomUnitVector(rng);
    }
  }
  if (modified) chain.tool = 0.2 * Eigen::Vector3d(centred(rng), centred(rng), centred(rng));
  chain.gravity = 9.81 * unit(rng) * testing::RandomUnitVector(rng);
  chain.payload = 3.0 * unit(rng);
  chain.limits.assign(n, ChainJointLimits{-kPi, kPi, 3.0, 50.0});
  testing::AddRandomArmature(rng, &chain);
  return chain;
}

Worst CompareRandomChains(ChainKind kind, int chains, int states_per_chain, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Worst worst;
  for (int c = 0; c < chains; ++c) {
    const SerialChain chain = RandomChainOf(kind, rng);
    SCOPED_TRACE(chain.name + " #" + std::to_string(c) + ", " + std::to_string(chain.size()) +
                 " joints");
    worst.Merge(Compare(chain, SimbodyChain(chain), states_per_chain, rng));
  }
  return worst;
}

TEST(SimbodyChain, RandomPlacedChainsMatchTheCanonicalModel) {
  const Worst worst = CompareRandomChains(ChainKind::kPlaced, 500, 20, 1300);
  worst.Print("random placed joints");
  ExpectWithinTolerance(worst);
}

TEST(SimbodyChain, RandomStandardDhChainsMatchTheCanonicalModel) {
  const Worst worst = CompareRandomChains(ChainKind::kStandardDh, 500, 20, 1301);
  worst.Print("random standard DH");
  ExpectWithinTolerance(worst);
}

TEST(SimbodyChain, RandomModifiedDhChainsMatchTheCanonicalModel) {
  const Worst worst = CompareRandomChains(ChainKind::kModifiedDh, 500, 20, 1302);
  worst.Print("random modified DH");
  ExpectWithinTolerance(worst);
}

// ---- the DH tables' own transforms --------------------------------------------------

// The chains above are built by FromStandardDh / FromModifiedDh, which
// SimbodyChain and the canonical model share. This oracle starts from the
// tables themselves: the DH frames by their textbook products (standard:
// T_i = T_{i-1} Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), joint i about z of
// frame i - 1; modified: T_i = T_{i-1} Rx(alpha_i) Tx(a_i) Rz(theta_i)
// Tz(d_i), joint i about z of frame i; theta_i = q_i + offset_i, link i in
// frame i), then M = sum_i m_i Jv_i^T Jv_i + Jw_i^T I_i Jw_i from the
// geometric Jacobians, the potential energy -sum_i m_i g . c_i and the tool
// (the last frame's origin).
Eigen::Matrix4d DhTransform(const DhRow& row, double q, bool modified) {
  const Eigen::Affine3d rz(Eigen::AngleAxisd(q + row.offset, Eigen::Vector3d::UnitZ()));
  const Eigen::Affine3d rx(Eigen::AngleAxisd(row.alpha, Eigen::Vector3d::UnitX()));
  const Eigen::Affine3d tz(Eigen::Translation3d(0.0, 0.0, row.d));
  const Eigen::Affine3d tx(Eigen::Translation3d(row.a, 0.0, 0.0));
  return (modified ? rx * tx * rz * tz : rz * tz * tx * rx).matrix();
}

struct DhOracle {
  Eigen::MatrixXd mass;
  double potential = 0;
  Eigen::Vector3d tool;
};

DhOracle EvaluateDh(const std::vector<DhRow>& rows, const std::vector<ChainLink>& links,
                    const Eigen::Vector3d& gravity, const Eigen::VectorXd& q, bool modified) {
  const int n = static_cast<int>(rows.size());
  std::vector<Eigen::Matrix4d> frames(n);  // frame i in the base
  std::vector<Eigen::Vector3d> axes(n), origins(n);
  Eigen::Matrix4d previous = Eigen::Matrix4d::Identity();
  for (int i = 0; i < n; ++i) {
    frames[i] = previous * DhTransform(rows[i], q[i], modified);
    const Eigen::Matrix4d& joint_frame = modified ? frames[i] : previous;
    axes[i] = joint_frame.block<3, 1>(0, 2);
    origins[i] = joint_frame.block<3, 1>(0, 3);
    previous = frames[i];
  }
  DhOracle oracle;
  oracle.mass = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix3d r = frames[i].block<3, 3>(0, 0);
    const Eigen::Vector3d com = r * links[i].com + frames[i].block<3, 1>(0, 3);
    Eigen::MatrixXd jv = Eigen::MatrixXd::Zero(3, n), jw = Eigen::MatrixXd::Zero(3, n);
    for (int j = 0; j <= i; ++j) {
      jv.col(j) = axes[j].cross(com - origins[j]);
      jw.col(j) = axes[j];
    }
    oracle.mass += links[i].mass * jv.transpose() * jv +
                   jw.transpose() * (r * links[i].inertia * r.transpose()) * jw;
    oracle.potential -= links[i].mass * gravity.dot(com);
  }
  oracle.tool = frames[n - 1].block<3, 1>(0, 3);
  return oracle;
}

TEST(SimbodyChain, DhChainsMatchTheTablesOwnTransforms) {
  std::mt19937_64 rng(1307);
  std::uniform_int_distribution<int> joints(1, kMaxChainJoints);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  double worst_mass = 0, worst_potential = 0, worst_tool = 0;
  long states = 0;
  for (int c = 0; c < 400; ++c) {
    const bool modified = c % 2 == 1;
    const int n = joints(rng);
    const std::vector<DhRow> rows = testing::RandomDhTable(rng, n);
    const std::vector<ChainLink> links = testing::RandomLinks(rng, n);
    SerialChain chain = modified ? FromModifiedDh(rows, links) : FromStandardDh(rows, links);
    chain.gravity = 9.81 * testing::RandomUnitVector(rng);
    chain.limits.assign(n, ChainJointLimits{-kPi, kPi, 3.0, 50.0});
    SCOPED_TRACE(std::string(modified ? "modified" : "standard") + " DH #" + std::to_string(c));
    const SimbodyChain simbody(chain);
    const ChainScale scale = ScaleOf(chain);
    for (int s = 0; s < 10; ++s, ++states) {
      Eigen::VectorXd q(n);
      for (int i = 0; i < n; ++i) q[i] = angle(rng);
      const DhOracle oracle = EvaluateDh(rows, links, chain.gravity, q, modified);
      worst_mass =
          std::max(worst_mass, Relative(simbody.CalcMassMatrix(q), oracle.mass, scale.inertia));
      const double potential_scale = scale.mass * scale.reach * 9.81;
      worst_potential = std::max(
          worst_potential,
          std::abs(simbody.CalcPotentialEnergy(q, Eigen::VectorXd::Zero(n)) - oracle.potential) /
              std::max(std::abs(oracle.potential), kFloor * potential_scale));
      worst_tool =
          std::max(worst_tool, Relative(simbody.CalcToolPosition(q), oracle.tool, scale.reach));
    }
  }
  std::printf("DH tables' transforms, %ld states: worst relative M %.1e  V %.1e  tool %.1e\n",
              states, worst_mass, worst_potential, worst_tool);
  EXPECT_LE(worst_mass, kTolerance);
  EXPECT_LE(worst_potential, kTolerance);
  EXPECT_LE(worst_tool, kTolerance);
}

// ---- presets ----------------------------------------------------------------------

TEST(SimbodyChain, PresetsMatchTheCanonicalModel) {
  std::mt19937_64 rng(1303);
  for (const std::string& name : ChainPresetNames()) {
    SCOPED_TRACE(name);
    SerialChain chain = ChainPreset(name);
    for (double payload : {0.0, 2.0}) {
      chain.payload = payload;
      const Worst worst = Compare(chain, SimbodyChain(chain), 5000, rng);
      worst.Print((name + (payload > 0 ? " + 2 kg" : "")).c_str());
      ExpectWithinTolerance(worst);
    }
  }
}

// The comparison can fail: one link 1e-9 heavier in Simbody than in the
// reference is seen (the heaviest link, so that the change in the torques,
// about 1e-9 of that link's share, stands above round-off). Measured: M
// then differs by 3e-10 to 6e-10 relative and the inverse dynamics by 9e-10
// to 3e-9, against at most 1e-13 for the unperturbed chains.
TEST(SimbodyChain, ComparisonSeesALinkMassChangedByOnePartInABillion) {
  std::mt19937_64 rng(1304);
  std::vector<SerialChain> chains = {Puma560Chain(), Planar3Chain()};
  for (ChainKind kind : {ChainKind::kPlaced, ChainKind::kStandardDh, ChainKind::kModifiedDh}) {
    chains.push_back(RandomChainOf(kind, rng));
  }
  for (const SerialChain& chain : chains) {
    SCOPED_TRACE(chain.name);
    SerialChain perturbed = chain;
    auto heaviest =
        std::max_element(perturbed.links.begin(), perturbed.links.end(),
                         [](const ChainLink& a, const ChainLink& b) { return a.mass < b.mass; });
    heaviest->mass *= 1.0 + 1e-9;
    const Worst worst = Compare(chain, SimbodyChain(perturbed), 200, rng);
    worst.Print(("perturbed " + chain.name).c_str());
    EXPECT_GT(worst.inverse, 10 * kTolerance);
    EXPECT_GT(worst.mass, 10 * kTolerance);
  }
}

// ---- against SimbodyArm -------------------------------------------------------------

// The paper's arm as a chain and as SimbodyArm, both with the default hard
// stops, at states reaching 0.2 rad beyond the limits (so the stops act).
// The two Simbody systems are built alike, and agree bit for bit
// (measured); the test holds them to the same 1e-12 as the rest.
TEST(SimbodyChain, PaperChainMatchesSimbodyArm) {
  const SerialChain chain = PaperChain(Capacity::kHigh);
  const ArmParameters parameters = PaperArmParameters();
  const ArmLimits limits = PaperArmLimits(Capacity::kHigh);
  const HardStopSettings stops;
  const SimbodyChain simbody_chain(chain, stops);
  const SimbodyArm simbody_arm(parameters, limits, stops);
  const ChainScale scale = ScaleOf(chain);
  std::mt19937_64 rng(1305);
  std::uniform_real_distribution<double> speed(-3.0, 3.0), torque(-50.0, 50.0);
  double worst_mass = 0, worst_torque = 0, worst_forward = 0, worst_position = 0, worst_energy = 0;
  const int states = 10000;
  for (int s = 0; s < states; ++s) {
    Eigen::Vector2d q, v, tau;
    for (int i = 0; i < 2; ++i) {
      std::uniform_real_distribution<double> angle(limits.position_lower[i] - 0.2,
                                                   limits.position_upper[i] + 0.2);
      q[i] = angle(rng);
      v[i] = speed(rng);
      tau[i] = torque(rng);
    }
    const Vec2<double> q2{q[0], q[1]}, v2{v[0], v[1]}, tau2{tau[0], tau[1]};
    const double torque_scale = scale.inertia * 9.0 + scale.mass * scale.reach * parameters.gravity;

    const Mat2<double> m_arm = simbody_arm.CalcMassMatrix(q2);
    const Eigen::MatrixXd m_chain = simbody_chain.CalcMassMatrix(q);
    const Eigen::Matrix2d m_ref{{m_arm(0, 0), m_arm(0, 1)}, {m_arm(1, 0), m_arm(1, 1)}};
    worst_mass = std::max(worst_mass, Relative(m_chain, m_ref, scale.inertia));

    // SimbodyArm's bias is C v alone; the chain's includes G.
    const Vec2<double> c_arm = simbody_arm.CalcBiasTorque(q2, v2);
    const Vec2<double> g_arm = simbody_arm.CalcGravityTorque(q2);
    const Vec2<double> stop_arm = simbody_arm.CalcStopTorque(q2, v2);
    const std::pair<Eigen::VectorXd, Eigen::Vector2d> torques[] = {
        {simbody_chain.CalcGravityTorque(q), {g_arm[0], g_arm[1]}},
        {simbody_chain.CalcBiasTorque(q, v), {c_arm[0] + g_arm[0], c_arm[1] + g_arm[1]}},
        {simbody_chain.CalcStopTorque(q, v), {stop_arm[0], stop_arm[1]}},
    };
    for (const auto& [chain_value, arm_value] : torques) {
      worst_torque = std::max(worst_torque, Relative(chain_value, arm_value, torque_scale));
    }

    const Vec2<double> a_arm = simbody_arm.CalcForwardDynamics(q2, v2, tau2);
    const Eigen::Vector2d a_ref(a_arm[0], a_arm[1]);
    const double solve_scale =
        m_ref.inverse().cwiseAbs().rowwise().sum().maxCoeff() *
        (MaxNorm(tau) + MaxNorm(torques[1].second) + MaxNorm(torques[2].second));
    worst_forward = std::max(
        worst_forward, MaxNorm(simbody_chain.CalcForwardDynamics(q, v, tau) - a_ref) / solve_scale);

    const Vec2<double> tip = simbody_arm.CalcEndEffectorPosition(q2);
    worst_position =
        std::max(worst_position, Relative(simbody_chain.CalcToolPosition(q),
                                          Eigen::Vector3d(tip[0], tip[1], 0.0), scale.reach));

    const double energy_scale = scale.inertia * 9.0 +
                                scale.mass * scale.reach * parameters.gravity +
                                stops.stiffness * 0.04;
    const std::pair<double, double> energies[] = {
        {simbody_chain.CalcKineticEnergy(q, v), simbody_arm.CalcKineticEnergy(q2, v2)},
        {simbody_chain.CalcPotentialEnergy(q, v), simbody_arm.CalcPotentialEnergy(q2, v2)},
    };
    for (const auto& [chain_value, arm_value] : energies) {
      worst_energy =
          std::max(worst_energy, std::abs(chain_value - arm_value) /
                                     std::max(std::abs(arm_value), kFloor * energy_scale));
    }
  }
  std::printf(
      "paper chain vs SimbodyArm, %d states: worst relative M %.1e  G, bias, stop %.1e  q'' %.1e  "
      "tool %.1e  energies %.1e\n",
      states, worst_mass, worst_torque, worst_forward, worst_position, worst_energy);
  EXPECT_LE(worst_mass, kTolerance);
  EXPECT_LE(worst_torque, kTolerance);
  EXPECT_LE(worst_forward, kTolerance);
  EXPECT_LE(worst_position, kTolerance);
  EXPECT_LE(worst_energy, kTolerance);
}

// ---- the model's own contract ----------------------------------------------------------

// The stops follow hard_stop.h's law joint by joint, and only with stops.
TEST(SimbodyChain, StopTorquesFollowTheHardStopLaw) {
  const SerialChain chain = Puma560Chain();
  const HardStopSettings stops{2e3, 0.5};
  const SimbodyChain with_stops(chain, stops);
  const SimbodyChain without(chain);
  EXPECT_TRUE(with_stops.has_hard_stops());
  EXPECT_FALSE(without.has_hard_stops());
  std::mt19937_64 rng(1306);
  std::uniform_real_distribution<double> beyond(-0.1, 0.1), speed(-3.0, 3.0);
  const ChainModel<double> model = MakeChainModel<double>(chain, chain.payload);
  double worst_forward = 0;
  for (int s = 0; s < 200; ++s) {
    Eigen::VectorXd q(6), v(6), expected(6);
    for (int i = 0; i < 6; ++i) {
      const ChainJointLimits& l = chain.limits[i];
      q[i] = (s + i) % 3 == 0 ? l.position_lower + beyond(rng)
                              : ((s + i) % 3 == 1 ? l.position_upper + beyond(rng) : 0.0);
      v[i] = speed(rng);
      expected[i] = StopTorque(q[i], v[i], l.position_lower, l.position_upper, stops);
    }
    const Eigen::VectorXd tau = with_stops.CalcStopTorque(q, v);
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(tau[i], expected[i], 1e-12 * (1.0 + std::abs(expected[i])));
    }
    EXPECT_EQ(without.CalcStopTorque(q, v), Eigen::VectorXd::Zero(6));
    // Simbody's forward dynamics with its stops is the canonical model's
    // under tau + tau_stop (what AnalyticChainPlant integrates).
    const Eigen::VectorXd applied = Eigen::VectorXd::Constant(6, 5.0);
    const Eigen::VectorXd a_ref =
        ToEigen(ForwardDynamics(model, ToJoint(q), ToJoint(v), ToJoint(applied + expected)), 6);
    const double solve_scale =
        ToEigen(MassMatrix(model, ToJoint(q)), 6).inverse().cwiseAbs().rowwise().sum().maxCoeff() *
        (MaxNorm(applied + expected) +
         MaxNorm(ToEigen(BiasTorque(model, ToJoint(q), ToJoint(v)), 6)));
    worst_forward =
        std::max(worst_forward,
                 MaxNorm(with_stops.CalcForwardDynamics(q, v, applied) - a_ref) / solve_scale);
  }
  std::printf("puma560 with stops, 200 states: worst relative q'' %.1e\n", worst_forward);
  EXPECT_LE(worst_forward, kTolerance);
}

TEST(SimbodyChain, RejectsBadInput) {
  SerialChain chain = Planar3Chain();
  const SimbodyChain simbody(chain);
  EXPECT_EQ(simbody.size(), 3);
  EXPECT_EQ(simbody.chain().name, "planar3");
  EXPECT_THROW(simbody.CalcMassMatrix(Eigen::VectorXd::Zero(2)), std::invalid_argument);
  EXPECT_THROW(simbody.CalcInverseDynamics(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3),
                                           Eigen::VectorXd::Zero(4)),
               std::invalid_argument);
  chain.links[1].mass = -1.0;
  EXPECT_THROW(SimbodyChain{chain}, systems::ConfigurationError);
  // A massless link with inertia is no rigid body Simbody can hold, except
  // the first (a stand-in mass at its fixed origin changes nothing).
  chain = Planar3Chain();
  chain.links[1].mass = 0.0;
  EXPECT_THROW(SimbodyChain{chain}, systems::ConfigurationError);
}

}  // namespace
}  // namespace armguard::multibody
