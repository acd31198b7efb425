#include "armguard/drivers/galil/chain_brake_program.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "armguard/drivers/galil/dmc_program.h"
#include "armguard/drivers/galil/dmc_trace.h"
#include "armguard/drivers/galil/galil_brake_program.h"
#include "armguard/multibody/chain_dynamics.h"
#include "armguard/multibody/chain_model.h"
#include "armguard/systems/framework/configuration_error.h"

namespace armguard::drivers {
namespace {

[[noreturn]] void Reject(const std::string& field, double value, const char* accepted) {
  systems::RejectValue("ChainBrakeConstants", field, value, accepted);
}

// The program's units: kg, cm, s; torque in 1e-4 N m.
constexpr double kCentimetresPerMetre = 100.0;
constexpr double kProgramTorquePerNewtonMetre = 1e4;

// The least decelerations: sampled postures, and what is kept of their least.
constexpr int kPostureSamples = 20000;
constexpr double kPostureSampleFactor = 0.8;

// The chain's model in the program's units (lengths x 100): the torques it
// gives are in 1e-4 N m.
multibody::ChainModel<double> InProgramUnits(multibody::ChainModel<double> model) {
  const double l = kCentimetresPerMetre, l2 = l * l;
  for (int i = 0; i < model.joints; ++i) {
    for (double& x : model.frames[i].origin) x *= l;
    multibody::ChainInertia<double>& link = model.links[i];
    for (double& h : link.first_moment) h *= l;
    multibody::Sym3<double>& j = link.rotational;
    j = {j.xx * l2, j.yy * l2, j.zz * l2, j.xy * l2, j.yz * l2, j.xz * l2};
    model.armature[i] *= l2;
  }
  for (double& g : model.gravity) g *= l;
  for (double& t : model.tool) t *= l;
  return model;
}

// The largest k such that |M(q) a| <= half of what holding the arm against
// gravity leaves of each axis's torque, (T - |G(q)|) / 2, for every
// |a_j| <= k, at posture q.
double LeastDecelerationAt(const multibody::ChainModel<double>& model,
                           const multibody::JointVector<double>& q,
                           std::span<const double> axis_torque) {
  const int n = model.joints;
  const auto g = multibody::Gravity(model, q);
  const auto m = multibody::MassMatrix(model, q);
  double k = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    double row = 0.0;
    for (int j = 0; j < n; ++j) row += std::abs(m[i][j]);
    k = std::min(k, 0.5 * (axis_torque[i] - std::abs(g[i])) / row);
  }
  return k;
}

// The same over the postures within the chain's limits: the least over
// kPostureSamples postures (a fixed seed, so the program is reproducible),
// times kPostureSampleFactor for the postures between them. A sampled
// value, not a bound: interval enclosures over a six-joint posture box are
// too wide to certify it within a budget (the PUMA 560 with a 1 kg payload:
// -17 rad/s^2 after 20000 enclosures against 10.6 at a point). The
// brake's law does not rely on it: a torque beyond an axis is clamped and
// the next loop asks again.
double LeastDecelerationScale(const multibody::SerialChain& chain,
                              std::span<const double> axis_torque) {
  const int n = chain.size();
  const auto model =
      multibody::MakeChainModel<double>(multibody::MakeCanonicalChain(chain), chain.payload);
  std::mt19937_64 random(20261224);
  double k = std::numeric_limits<double>::infinity();
  for (int sample = 0; sample < kPostureSamples; ++sample) {
    multibody::JointVector<double> q{};
    for (int j = 0; j < n; ++j) {
      q[j] = std::uniform_real_distribution<double>(chain.limits[j].position_lower,
                                                    chain.limits[j].position_upper)(random);
    }
    k = std::min(k, LeastDecelerationAt(model, q, axis_torque));
  }
  return kPostureSampleFactor * k;
}

std::string Joint(const char* name, int j) { return name + std::to_string(j + 1); }

// Where the program's identity goes, once the rest is written.
constexpr const char* kIdPlaceholder = "BRKID=?";

// The program's identity: FNV-1a over its downloaded lines but the
// heartbeat timeouts (a deployment may set its own) and the identity's own,
// reduced to 6 decimal digits (an exact Galil integer).
long ProgramId(const std::string& text) {
  std::uint32_t hash = 2166136261u;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string_view line(text.data() + start, end - start);
    start = end + 1;
    if (line.substr(0, 4) == "REM " || line.substr(0, 4) == "WDT=" ||
        line.substr(0, 5) == "WDTS=" || line.substr(0, 6) == "BRKID=") {
      continue;
    }
    for (const char c : line) {
      hash ^= static_cast<unsigned char>(c);
      hash *= 16777619u;
    }
    hash ^= '\n';
    hash *= 16777619u;
  }
  return static_cast<long>(hash % 1000000u);
}

// Downloaded lines from the line `first` to the next line `last`, both
// included (0 when either is missing).
int DownloadedLinesBetween(const std::string& text, std::string_view first, std::string_view last) {
  int count = 0;
  bool inside = false;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string_view line(text.data() + start, end - start);
    start = end + 1;
    if (line.substr(0, 4) == "REM ") continue;
    if (!inside && line == first) inside = true;
    if (!inside) continue;
    ++count;
    if (line == last && count > 1) return count;
  }
  return 0;
}

// Builds the program's lines; counts them and checks each against the
// controller's 80 characters.
class ProgramText {
 public:
  void Remark(const std::string& text) { text_ += "REM " + text + "\n"; }
  void Line(const std::string& line) {
    if (line.size() > 80) {
      throw std::invalid_argument("MakeChainBrakeProgram: line longer than 80 characters: " + line);
    }
    text_ += line + "\n";
    ++lines_;
  }
  void Constant(const std::string& name, double value) {
    char text[64];
    std::snprintf(text, sizeof(text), "%s=%.4f", name.c_str(), value);
    Line(text);
  }
  const std::string& text() const { return text_; }
  int lines() const { return lines_; }

 private:
  std::string text_;
  int lines_ = 0;
};

}  // namespace

void Validate(const ChainBrakeConstants& c) {
  if (c.joints < 1 || c.joints > 8) Reject("joints", c.joints, "1 to 8");
  std::set<char> used;
  double least = std::numeric_limits<double>::infinity();
  for (int j = 0; j < c.joints; ++j) {
    // The program's torques (1e-4 N m) must stay within Galil's numbers:
    // 1e4 rad/s^2 on the PUMA's largest inertia is 5e8 of them.
    ValidateBrakeJoint(
        "ChainBrakeConstants", j,
        {c.axes[j], c.counts_per_radian[j], c.angle_at_zero[j], c.torque_per_volt[j],
         c.target_lower[j], c.target_upper[j], c.min_deceleration[j], c.max_deceleration[j]},
        1e4);
    if (!used.insert(c.axes[j]).second) {
      Reject("axes[" + std::to_string(j) + "]", c.axes[j], "an axis no other joint uses");
    }
    least = std::min(least, c.min_deceleration[j]);
  }
  ValidateBrakeTiming("ChainBrakeConstants", c.rest_speed, c.damping, least, c.loop_wait_ms,
                      c.timeout_ms, c.hold_ms);
  if (!(c.watchdog_ms > 0.0 && c.watchdog_ms <= 60000.0)) {
    Reject("watchdog_ms", c.watchdog_ms, "in (0, 60000] ms");
  }
  if (!(c.near_limit_watchdog_ms > 0.0 && c.near_limit_watchdog_ms <= c.watchdog_ms)) {
    Reject("near_limit_watchdog_ms", c.near_limit_watchdog_ms, "in (0, watchdog_ms]");
  }
}

ChainBrakeConstants MakeChainBrakeConstants(const multibody::SerialChain& chain,
                                            std::span<const GalilAxisScaling> axes, double margin) {
  multibody::Validate(chain);
  const int n = chain.size();
  if (static_cast<int>(axes.size()) != n) {
    Reject("axes", static_cast<double>(axes.size()), "one axis per joint of the chain");
  }
  if (!(margin >= 0.0 && std::isfinite(margin))) Reject("margin", margin, ">= 0 rad");
  ChainBrakeConstants c;
  c.joints = n;
  std::vector<double> torque(n);
  double counts = std::numeric_limits<double>::infinity();
  for (int j = 0; j < n; ++j) {
    Validate(axes[j], ("axes[" + std::to_string(j) + "]").c_str());
    c.axes[j] = axes[j].axis;
    c.counts_per_radian[j] = axes[j].direction * axes[j].counts_per_radian;
    c.angle_at_zero[j] = axes[j].position_offset;
    c.torque_per_volt[j] = axes[j].direction * axes[j].torque_per_volt();
    c.target_lower[j] = chain.limits[j].position_lower + margin;
    c.target_upper[j] = chain.limits[j].position_upper - margin;
    torque[j] = kGalilMaxVolts * axes[j].torque_per_volt();
    counts = std::min(counts, axes[j].counts_per_radian);
  }
  const double k = LeastDecelerationScale(chain, torque);
  if (!(k > 0.0)) {
    throw std::invalid_argument(
        "MakeChainBrakeConstants: the axes cannot hold the arm against gravity over its joint "
        "limits (need k > 0, got " +
        std::to_string(k) + " rad/s^2)");
  }
  for (int j = 0; j < n; ++j) {
    c.min_deceleration[j] = k;
    c.max_deceleration[j] = std::max(100.0, 2.0 * k);
  }
  // At rest below 0.01 rad/s, or 2.5 counts per 4 ms on coarse encoders (as
  // the two-link brake): a count per loop must not read as moving.
  c.rest_speed = std::max(0.01, 2.5 / (counts * 0.004));
  c.damping = std::min(20.0, k / c.rest_speed);
  Validate(c);
  return c;
}

std::vector<std::string> ChainTorqueLines(const multibody::SerialChain& chain) {
  const int n = chain.size();
  DmcTrace trace;
  multibody::JointVector<DmcTraceValue> q{}, v{}, a{};
  for (int j = 0; j < n; ++j) {
    q[j] = trace.Input(Joint("QP", j));
    v[j] = trace.Input(Joint("VL", j));
    a[j] = trace.Input(Joint("AC", j));
  }
  const auto model = InProgramUnits(
      multibody::MakeChainModel<double>(multibody::MakeCanonicalChain(chain), chain.payload));
  const multibody::JointVector<DmcTraceValue> tau = multibody::InverseDynamics(model, q, v, a);
  std::vector<std::string> names(n);
  for (int j = 0; j < n; ++j) names[j] = Joint("TQ", j);
  return trace.Emit(std::span<const DmcTraceValue>(tau.data(), n), names, "T");
}

ChainBrakeProgram MakeChainBrakeProgram(const multibody::SerialChain& chain,
                                        const ChainBrakeConstants& c) {
  Validate(c);
  multibody::Validate(chain);
  const int n = chain.size();
  if (n != c.joints) Reject("joints", c.joints, "the chain's joint count");
  ProgramText p;
  auto for_joints = [n](const auto& body) {
    for (int j = 0; j < n; ++j) body(j);
  };
  auto axis = [&c](int j) { return std::string(1, c.axes[j]); };
  // Sum of an operand over the joints, left to right (no parentheses needed).
  auto joint_sum = [&](const std::string& prefix, bool operand) {
    std::string sum;
    for_joints([&](int j) {
      sum += (j == 0 ? "" : "+") + (operand ? prefix + axis(j) : Joint(prefix.c_str(), j));
    });
    return sum;
  };
  std::string of_fields, zero_fields;
  const int last_axis = *std::max_element(c.axes.begin(), c.axes.begin() + n) - 'A';
  for (int a = 0; a <= last_axis; ++a) {
    std::string field;
    for_joints([&](int j) {
      if (c.axes[j] - 'A' == a) field = Joint("OV", j);
    });
    of_fields += (a == 0 ? "" : ",") + field;
    zero_fields += (a == 0 ? "" : ",") + std::string(field.empty() ? "" : "0");
  }
  std::string axes_letters;
  for_joints([&](int j) { axes_letters += axis(j); });

  p.Remark("armguard heartbeat watchdog and brake for a Galil controller driving the");
  p.Remark("serial chain '" + chain.name + "' (" + std::to_string(n) + " joints, axes " +
           axes_letters + "), run from #AUTO at power-up.");
  p.Remark("Generated by drivers::MakeChainBrakeProgram (drivers/galil/chain_brake_program.h);");
  p.Remark("the law and its limits: docs/method.md, \"The controller's brake for a chain\".");
  p.Remark("With a motor on, when HB has not changed for WDT ms (WDTS near a limit), or");
  p.Remark("when the host sets BRK=1, it brakes each joint to rest before its target");
  p.Remark("QLO..QHI with the computed torque of the chain's model, then MO.");
  p.Remark("Units: kg, cm, s; torques in 1e-4 N m; angles in rad (@SIN, @COS: degrees).");
  p.Line("#AUTO");
  p.Constant("WDT", c.watchdog_ms);
  p.Constant("WDTS", c.near_limit_watchdog_ms);
  for_joints([&](int j) {
    p.Constant(Joint("CPR", j), c.counts_per_radian[j]);
    p.Constant(Joint("QZ", j), c.angle_at_zero[j]);
    p.Constant(Joint("NMV", j), kProgramTorquePerNewtonMetre * c.torque_per_volt[j]);
    p.Constant(Joint("QLO", j), c.target_lower[j]);
    p.Constant(Joint("QHI", j), c.target_upper[j]);
    p.Constant(Joint("BMN", j), c.min_deceleration[j]);
    p.Constant(Joint("AMX", j), c.max_deceleration[j]);
  });
  p.Constant("VRS", c.rest_speed);
  p.Constant("KRS", c.damping);
  p.Constant("BLW", c.loop_wait_ms);
  p.Constant("BTMX", c.timeout_ms);
  p.Constant("BHLD", c.hold_ms);
  p.Constant("NJ", n);
  p.Line(kIdPlaceholder);
  for (const char* zero : {"BRK", "HB", "WDTRIP", "BRKON", "BRKN", "BRKT", "RH"}) {
    p.Line(std::string(zero) + "=0");
  }
  p.Line("HBL=HB");
  p.Line("T0=TIME");
  p.Line("TLS=TIME");
  for_joints([&](int j) {
    p.Line(Joint("PL", j) + "=_TP" + axis(j));
    p.Line(Joint("VL", j) + "=0");
  });
  p.Remark("The loop: speeds from _TP over TIME (_TV is a 0.25 s average and lags).");
  p.Line("#WDOG");
  p.Line("TNW=TIME");
  for_joints([&](int j) { p.Line(Joint("PA", j) + "=_TP" + axis(j)); });
  p.Line("DTM=((TNW-TLS)*_TM)*0.0009765625");
  p.Line("IF (DTM>0)");
  for_joints([&](int j) {
    p.Line(Joint("VL", j) + "=((" + Joint("PA", j) + "-" + Joint("PL", j) + ")*1000)/(DTM*" +
           Joint("CPR", j) + ")");
  });
  p.Line("ENDIF");
  for_joints([&](int j) { p.Line(Joint("PL", j) + "=" + Joint("PA", j)); });
  p.Line("TLS=TNW");
  p.Line("IF (HB<>HBL)");
  p.Line("HBL=HB");
  p.Line("T0=TNW");
  p.Line("ENDIF");
  p.Remark("Time only counts while a motor is on (_MOx is 1 for a motor off).");
  p.Line("MOF=" + joint_sum("_MO", true));
  p.Line("IF (MOF=NJ)");
  p.Line("T0=TNW");
  p.Line("BRKON=0");
  p.Line("ENDIF");
  p.Remark("Near a limit (a joint needing more than BMN to stop before its target) the");
  p.Remark("heartbeat may be silent only WDTS ms.");
  p.Line("ZN=0");
  for_joints([&](int j) {
    const std::string qp = Joint("QP", j), ez = Joint("EZ", j), vl = Joint("VL", j);
    p.Line(qp + "=" + Joint("QZ", j) + "+(" + Joint("PA", j) + "/" + Joint("CPR", j) + ")");
    p.Line(ez + "=" + qp + "-" + Joint("QLO", j));
    p.Line("IF (" + vl + ">0)");
    p.Line(ez + "=" + Joint("QHI", j) + "-" + qp);
    p.Line("ENDIF");
    p.Line("IF (" + ez + ">0.001)");
    p.Line("IF (((" + vl + "*" + vl + ")/(2*" + ez + "))>" + Joint("BMN", j) + ")");
    p.Line("ZN=1");
    p.Line("ENDIF");
    p.Line("ELSE");
    p.Line("ZN=1");
    p.Line("ENDIF");
  });
  p.Line("WDL=WDT");
  p.Line("IF ((ZN=1)&(WDTS<WDT))");
  p.Line("WDL=WDTS");
  p.Line("ENDIF");
  p.Line("IF ((BRKON=0)&(MOF<NJ))");
  p.Line("SIL=((TNW-T0)*_TM)*0.0009765625");
  p.Line("BGO=0");
  p.Line("IF (BRK=1)");
  p.Line("BGO=1");
  p.Line("ELSE");
  p.Line("IF (SIL>WDL)");
  p.Line("WDTRIP=WDTRIP+1");
  p.Line("BGO=1");
  p.Line("ENDIF");
  p.Line("ENDIF");
  p.Line("IF (BGO=1)");
  p.Line("BRKON=1");
  p.Line("BRKN=BRKN+1");
  p.Line("BRT0=TNW");
  p.Line("RH=0");
  for_joints([&](int j) { p.Line(Joint("RS", j) + "=0"); });
  p.Line("ENDIF");
  p.Line("ENDIF");
  p.Line("IF (BRKON=1)");
  p.Line("JS #BRAKE");
  p.Line("ENDIF");
  p.Line("WT BLW");
  p.Line("JP #WDOG");
  p.Line("EN");

  p.Remark("The brake: each joint's deceleration, then the computed torque.");
  p.Line("#BRAKE");
  for_joints([&](int j) {
    const std::string vl = Joint("VL", j), rs = Joint("RS", j), ac = Joint("AC", j),
                      ea = Joint("EA", j), da = Joint("DA", j), qp = Joint("QP", j);
    p.Line("IF (" + rs + "=0)");
    p.Line("IF (@ABS[" + vl + "]<VRS)");
    p.Line(rs + "=1");
    p.Line("ENDIF");
    p.Line("ENDIF");
    p.Line("IF (" + rs + "=1)");
    p.Line(ac + "=0-(KRS*" + vl + ")");
    p.Line("ELSE");
    p.Line(ea + "=" + qp + "-" + Joint("QLO", j));
    p.Line("IF (" + vl + ">0)");
    p.Line(ea + "=" + Joint("QHI", j) + "-" + qp);
    p.Line("ENDIF");
    p.Line(da + "=" + Joint("AMX", j));
    p.Line("IF (" + ea + ">0.001)");
    p.Line(da + "=(" + vl + "*" + vl + ")/(2*" + ea + ")");
    p.Line("ENDIF");
    p.Line("IF (" + da + "<" + Joint("BMN", j) + ")");
    p.Line(da + "=" + Joint("BMN", j));
    p.Line("ENDIF");
    p.Line("IF (" + da + ">" + Joint("AMX", j) + ")");
    p.Line(da + "=" + Joint("AMX", j));
    p.Line("ENDIF");
    p.Remark("No more than stops the joint within this loop (not through zero).");
    p.Line("IF (DTM>0)");
    p.Line("DCP=(@ABS[" + vl + "]*1000)/DTM");
    p.Line("IF (" + da + ">DCP)");
    p.Line(da + "=DCP");
    p.Line("ENDIF");
    p.Line("ENDIF");
    p.Line(ac + "=" + da);
    p.Line("IF (" + vl + ">0)");
    p.Line(ac + "=0-" + da);
    p.Line("ENDIF");
    p.Line("ENDIF");
  });
  p.Remark("tau = M(q) a + C(q, v) v + G(q): recursive Newton-Euler, traced from");
  p.Remark("multibody/chain_dynamics.h (drivers/galil/dmc_trace.h).");
  const std::vector<std::string> torque = ChainTorqueLines(chain);
  for (const std::string& line : torque) p.Line(line);
  p.Remark("OF outside +-9.998 V would be an error that stops the program: clamp.");
  for_joints([&](int j) {
    const std::string ov = Joint("OV", j);
    p.Line(ov + "=" + Joint("TQ", j) + "/" + Joint("NMV", j));
    p.Line("IF (" + ov + ">9.998)");
    p.Line(ov + "=9.998");
    p.Line("ENDIF");
    p.Line("IF (" + ov + "<-9.998)");
    p.Line(ov + "=-9.998");
    p.Line("ENDIF");
  });
  p.Line("OF " + of_fields);
  p.Line("BEL=((TNW-BRT0)*_TM)*0.0009765625");
  p.Remark("Every joint at rest: held (damped) until no encoder moved by more than a");
  p.Remark("count over BHLD ms, then MO.");
  p.Line("BST=0");
  p.Line("RSN=" + joint_sum("RS", false));
  p.Line("VSN=0");
  for_joints([&](int j) {
    p.Line("IF (@ABS[" + Joint("VL", j) + "]<VRS)");
    p.Line("VSN=VSN+1");
    p.Line("ENDIF");
  });
  p.Line("IF (RSN=NJ)");
  p.Line("IF (VSN=NJ)");
  p.Line("IF (RH=0)");
  p.Line("RH=1");
  for_joints([&](int j) { p.Line(Joint("PH", j) + "=" + Joint("PA", j)); });
  p.Line("BHT0=TNW");
  p.Line("ELSE");
  p.Line("BHE=((TNW-BHT0)*_TM)*0.0009765625");
  p.Line("IF (BHE>=BHLD)");
  p.Line("PMV=0");
  for_joints([&](int j) {
    p.Line("IF (@ABS[" + Joint("PA", j) + "-" + Joint("PH", j) + "]>1)");
    p.Line("PMV=1");
    p.Line("ENDIF");
  });
  p.Line("IF (PMV=0)");
  p.Line("BST=1");
  p.Line("ELSE");
  for_joints([&](int j) { p.Line(Joint("PH", j) + "=" + Joint("PA", j)); });
  p.Line("BHT0=TNW");
  p.Line("ENDIF");
  p.Line("ENDIF");
  p.Line("ENDIF");
  p.Line("ELSE");
  p.Line("RH=0");
  p.Line("ENDIF");
  p.Line("ENDIF");
  p.Line("IF (BST=0)");
  p.Line("IF (BEL>BTMX)");
  p.Line("BST=2");
  p.Line("ENDIF");
  p.Line("ENDIF");
  p.Line("IF (BST>0)");
  p.Line("OF " + zero_fields);
  p.Line("MO " + axes_letters);
  p.Line("BRKON=0");
  p.Line("BRK=0");
  p.Line("BRKT=BEL");
  p.Line("ENDIF");
  p.Line("EN");

  ChainBrakeProgram program;
  program.text = p.text();
  program.id = ProgramId(program.text);
  program.text.replace(program.text.find(kIdPlaceholder), std::string_view(kIdPlaceholder).size(),
                       "BRKID=" + std::to_string(program.id));
  program.lines = p.lines();
  program.torque_lines = static_cast<int>(torque.size());
  program.loop_lines = DownloadedLinesBetween(program.text, "#WDOG", "JP #WDOG");
  program.brake_lines = DownloadedLinesBetween(program.text, "#BRAKE", "EN");
  const DmcProgram parsed(program.text);  // every line in the subset the emulator runs
  program.variables = parsed.variables();
  return program;
}

}  // namespace armguard::drivers
