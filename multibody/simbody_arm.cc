// The only translation unit that includes Simbody; compiled with -UNDEBUG
// (docs/platform.md item 1, see multibody/CMakeLists.txt).
#include "armguard/multibody/simbody_arm.h"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Simbody.h>

#include "armguard/systems/framework/configuration_error.h"

namespace armguard::multibody {

struct SimbodyArm::Impl {
  Impl(const ArmParameters& raw, const ArmLimits* limits, const HardStopSettings* stops);

  // Puts (q, v) into the state (v = 0 when not given).
  void SetQ(const Vec2<double>& q) {
    link1.setOneQ(state, 0, q[0]);
    link2.setOneQ(state, 0, q[1]);
  }
  void SetU(const Vec2<double>& v) {
    link1.setOneU(state, 0, v[0]);
    link2.setOneU(state, 0, v[1]);
  }
  void SetTau(const Vec2<double>& tau) {
    // Discrete variables: setting them invalidates Stage::Dynamics, so no
    // stale acceleration can survive a torque change (docs/platform.md item 7).
    torque1.setMobilityForce(state, tau[0]);
    torque2.setMobilityForce(state, tau[1]);
  }
  // Entry of a mobility-indexed Vector for joint i.
  int U(int joint) const {
    return joint == 0 ? static_cast<int>(link1.getFirstUIndex(state))
                      : static_cast<int>(link2.getFirstUIndex(state));
  }

  ArmParameters parameters;
  bool has_stops = false;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::Force::Gravity gravity;
  SimTK::MobilizedBody::Pin link1;
  SimTK::MobilizedBody::Pin link2;
  SimTK::MobilizedBody::Weld payload;  // empty handle without a payload
  SimTK::Force::MobilityDiscreteForce torque1;
  SimTK::Force::MobilityDiscreteForce torque2;
  SimTK::Force::MobilityLinearStop stop1;
  SimTK::Force::MobilityLinearStop stop2;
  SimTK::State state;
  // Scratch, sized once.
  SimTK::Vector mobility;
  SimTK::Matrix mass;
};

namespace {

// Rigid link i: frame at its joint, x along the link. Simbody wants the
// inertia about the body origin (the joint): shift the central inertia.
SimTK::Body::Rigid MakeLinkBody(const LinkParameters& link) {
  // Central inertia: I about z (in-plane rotation) and about y; nothing about
  // the link's own axis (a thin link). Only Izz matters for planar motion;
  // (0, I, I) satisfies the triangle inequality Simbody checks.
  const SimTK::Inertia central(SimTK::Vec3(0.0, link.inertia, link.inertia));
  const SimTK::Vec3 com(link.com, 0.0, 0.0);
  const SimTK::Inertia about_joint = central.shiftFromMassCenter(-com, link.mass);
  return SimTK::Body::Rigid(SimTK::MassProperties(link.mass, com, about_joint));
}

}  // namespace

SimbodyArm::Impl::Impl(const ArmParameters& raw, const ArmLimits* limits,
                       const HardStopSettings* stops) {
  Validate(raw);
  parameters = WithSlenderRodDefaults(raw);
  const LinkParameters& l1 = parameters.links[0];
  const LinkParameters& l2 = parameters.links[1];

  gravity = SimTK::Force::Gravity(forces, matter, -SimTK::YAxis, parameters.gravity);
  link1 = SimTK::MobilizedBody::Pin(matter.updGround(), SimTK::Transform(), MakeLinkBody(l1),
                                    SimTK::Transform());
  link2 = SimTK::MobilizedBody::Pin(link1, SimTK::Transform(SimTK::Vec3(l1.length, 0, 0)),
                                    MakeLinkBody(l2), SimTK::Transform());
  if (parameters.payload > 0.0) {
    const SimTK::Body::Rigid point(
        SimTK::MassProperties(parameters.payload, SimTK::Vec3(0), SimTK::Inertia(0)));
    payload = SimTK::MobilizedBody::Weld(link2, SimTK::Transform(SimTK::Vec3(l2.length, 0, 0)),
                                         point, SimTK::Transform());
  }
  torque1 = SimTK::Force::MobilityDiscreteForce(forces, link1, SimTK::MobilizerUIndex(0), 0.0);
  torque2 = SimTK::Force::MobilityDiscreteForce(forces, link2, SimTK::MobilizerUIndex(0), 0.0);
  if (limits != nullptr) {
    Validate(*limits);
    Validate(*stops);
    has_stops = true;
    stop1 = SimTK::Force::MobilityLinearStop(forces, link1, SimTK::MobilizerQIndex(0),
                                             stops->stiffness, stops->dissipation,
                                             limits->position_lower[0], limits->position_upper[0]);
    stop2 = SimTK::Force::MobilityLinearStop(forces, link2, SimTK::MobilizerQIndex(0),
                                             stops->stiffness, stops->dissipation,
                                             limits->position_lower[1], limits->position_upper[1]);
  }
  state = system.realizeTopology();
  system.realizeModel(state);
  mobility.resize(matter.getNumMobilities());
  mass.resize(matter.getNumMobilities(), matter.getNumMobilities());
}

SimbodyArm::SimbodyArm(const ArmParameters& parameters)
    : impl_(std::make_unique<Impl>(parameters, nullptr, nullptr)) {}

SimbodyArm::SimbodyArm(const ArmParameters& parameters, const ArmLimits& limits,
                       const HardStopSettings& stops)
    : impl_(std::make_unique<Impl>(parameters, &limits, &stops)) {}

SimbodyArm::~SimbodyArm() = default;
SimbodyArm::SimbodyArm(SimbodyArm&&) noexcept = default;
SimbodyArm& SimbodyArm::operator=(SimbodyArm&&) noexcept = default;

const ArmParameters& SimbodyArm::parameters() const { return impl_->parameters; }
bool SimbodyArm::has_hard_stops() const { return impl_->has_stops; }

Mat2<double> SimbodyArm::CalcMassMatrix(const Vec2<double>& q) const {
  Impl& s = *impl_;
  s.SetQ(q);
  s.system.realize(s.state, SimTK::Stage::Position);
  s.matter.calcM(s.state, s.mass);
  Mat2<double> m{};
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) m(i, j) = s.mass(s.U(i), s.U(j));
  }
  return m;
}

Vec2<double> SimbodyArm::CalcBiasTorque(const Vec2<double>& q, const Vec2<double>& v) const {
  Impl& s = *impl_;
  s.SetQ(q);
  s.SetU(v);
  s.system.realize(s.state, SimTK::Stage::Velocity);
  // Zero-length vectors mean "all zero": no applied force, zero udot, so the
  // residual M udot + C q' - f_applied is C q'.
  s.matter.calcResidualForceIgnoringConstraints(
      s.state, SimTK::Vector(), SimTK::Vector_<SimTK::SpatialVec>(), SimTK::Vector(), s.mobility);
  return {s.mobility[s.U(0)], s.mobility[s.U(1)]};
}

Vec2<double> SimbodyArm::CalcGravityTorque(const Vec2<double>& q) const {
  Impl& s = *impl_;
  s.SetQ(q);
  s.system.realize(s.state, SimTK::Stage::Position);
  s.matter.multiplyBySystemJacobianTranspose(s.state, s.gravity.getBodyForces(s.state), s.mobility);
  // J^T F_g is the generalized force gravity applies; G(q) of (1) is its
  // negative (it sits on the left-hand side).
  return {-s.mobility[s.U(0)], -s.mobility[s.U(1)]};
}

Vec2<double> SimbodyArm::CalcStopTorque(const Vec2<double>& q, const Vec2<double>& v) const {
  Impl& s = *impl_;
  if (!s.has_stops) return {0.0, 0.0};
  s.SetQ(q);
  s.SetU(v);
  s.system.realize(s.state, SimTK::Stage::Velocity);
  // calcForceContribution zeroes its outputs: one call per stop, then add.
  SimTK::Vector_<SimTK::SpatialVec> body;
  SimTK::Vector_<SimTK::Vec3> particle;
  SimTK::Vector other;
  s.stop1.calcForceContribution(s.state, body, particle, s.mobility);
  s.stop2.calcForceContribution(s.state, body, particle, other);
  return {s.mobility[s.U(0)] + other[s.U(0)], s.mobility[s.U(1)] + other[s.U(1)]};
}

Vec2<double> SimbodyArm::CalcForwardDynamics(const Vec2<double>& q, const Vec2<double>& v,
                                             const Vec2<double>& tau) const {
  Impl& s = *impl_;
  s.SetQ(q);
  s.SetU(v);
  s.SetTau(tau);
  s.system.realize(s.state, SimTK::Stage::Acceleration);
  return {s.link1.getOneUDot(s.state, 0), s.link2.getOneUDot(s.state, 0)};
}

Vec2<double> SimbodyArm::CalcEndEffectorPosition(const Vec2<double>& q) const {
  Impl& s = *impl_;
  s.SetQ(q);
  s.system.realize(s.state, SimTK::Stage::Position);
  const SimTK::Vec3 tip =
      s.link2.findStationLocationInGround(s.state, SimTK::Vec3(s.parameters.links[1].length, 0, 0));
  return {tip[0], tip[1]};
}

double SimbodyArm::CalcKineticEnergy(const Vec2<double>& q, const Vec2<double>& v) const {
  Impl& s = *impl_;
  s.SetQ(q);
  s.SetU(v);
  s.system.realize(s.state, SimTK::Stage::Velocity);
  return s.system.calcKineticEnergy(s.state);
}

double SimbodyArm::CalcPotentialEnergy(const Vec2<double>& q, const Vec2<double>& v) const {
  Impl& s = *impl_;
  s.SetQ(q);
  s.SetU(v);
  s.SetTau({0.0, 0.0});  // the torque elements have no potential energy anyway
  s.system.realize(s.state, SimTK::Stage::Dynamics);
  return s.system.calcPotentialEnergy(s.state);
}

double SimbodyArm::CalcAngularMomentum(const Vec2<double>& q, const Vec2<double>& v) const {
  Impl& s = *impl_;
  s.SetQ(q);
  s.SetU(v);
  s.system.realize(s.state, SimTK::Stage::Velocity);
  return s.matter.calcSystemMomentumAboutGroundOrigin(s.state)[0][2];
}

SimbodyRunResult SimbodyArm::SimulateWithSimbodyIntegrator(const Vec2<double>& q0,
                                                           const Vec2<double>& v0,
                                                           const Vec2<double>& tau, double duration,
                                                           double accuracy,
                                                           SimbodyIntegratorKind kind) const {
  if (!(duration >= 0.0) || !std::isfinite(duration)) {
    systems::RejectValue("SimulateWithSimbodyIntegrator", "duration", duration, "finite and >= 0");
  }
  if (!(accuracy > 0.0 && accuracy < 1.0)) {
    systems::RejectValue("SimulateWithSimbodyIntegrator", "accuracy", accuracy, "in (0, 1)");
  }
  Impl& s = *impl_;
  SimTK::State start = s.state;
  start.setTime(0.0);
  s.link1.setOneQ(start, 0, q0[0]);
  s.link2.setOneQ(start, 0, q0[1]);
  s.link1.setOneU(start, 0, v0[0]);
  s.link2.setOneU(start, 0, v0[1]);
  s.torque1.setMobilityForce(start, tau[0]);
  s.torque2.setMobilityForce(start, tau[1]);

  std::unique_ptr<SimTK::Integrator> integrator;
  if (kind == SimbodyIntegratorKind::kCPodes) {
    integrator = std::make_unique<SimTK::CPodesIntegrator>(s.system, SimTK::CPodes::BDF,
                                                           SimTK::CPodes::Newton);
  } else {
    integrator = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(s.system);
  }
  integrator->setAccuracy(accuracy);
  // No constraints, so the constraint tolerance is irrelevant; no step limit.
  integrator->setReturnEveryInternalStep(false);
  // Otherwise CPodes stops (and complains) after its default 500 steps per
  // call (the same limit as docs/platform.md item 5).
  integrator->setInternalStepLimit(100000000);
  const auto wall_start = std::chrono::steady_clock::now();
  SimTK::TimeStepper stepper(s.system, *integrator);
  stepper.initialize(start);
  stepper.stepTo(duration);
  const auto wall_end = std::chrono::steady_clock::now();

  const SimTK::State& end = integrator->getState();
  SimbodyRunResult result;
  result.q = {s.link1.getOneQ(end, 0), s.link2.getOneQ(end, 0)};
  result.v = {s.link1.getOneU(end, 0), s.link2.getOneU(end, 0)};
  result.time = end.getTime();
  result.steps_taken = integrator->getNumStepsTaken();
  result.steps_attempted = integrator->getNumStepsAttempted();
  result.realizations = integrator->getNumRealizations();
  result.wall_seconds = std::chrono::duration<double>(wall_end - wall_start).count();
  return result;
}

}  // namespace armguard::multibody
