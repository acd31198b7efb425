#include "armguard/systems/analysis/integrator.h"

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "armguard/systems/analysis/arkode_integrator.h"
#include "armguard/systems/analysis/cvode_integrator.h"

namespace armguard::systems {
namespace {

std::string FormatDouble(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", value);
  return buffer;
}

void RequireTolerance(const std::string& setting, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument("IntegratorSettings." + setting + " = " + FormatDouble(value) +
                                " is invalid: accepted is a finite value > 0");
  }
}

}  // namespace

void ValidateIntegratorSettings(const IntegratorSettings& settings) {
  RequireTolerance("rtol", settings.rtol);
  RequireTolerance("atol", settings.atol);
  for (std::size_t i = 0; i < settings.atol_per_state.size(); ++i) {
    RequireTolerance("atol_per_state[" + std::to_string(i) + "]", settings.atol_per_state[i]);
  }
  // NaN fails the comparison; +inf is accepted and means "no limit".
  if (!(settings.max_step >= 0.0)) {
    throw std::invalid_argument("IntegratorSettings.max_step = " + FormatDouble(settings.max_step) +
                                " is invalid: accepted is a value >= 0 (0 means unlimited)");
  }
  if (settings.max_steps_per_call <= 0) {
    throw std::invalid_argument(
        "IntegratorSettings.max_steps_per_call = " + std::to_string(settings.max_steps_per_call) +
        " is invalid: accepted is an integer > 0");
  }
}

void ValidateIntegratorSettings(const IntegratorSettings& settings, int state_size) {
  ValidateIntegratorSettings(settings);
  const std::size_t given = settings.atol_per_state.size();
  if (given != 0 && given != static_cast<std::size_t>(state_size)) {
    throw std::invalid_argument(
        "IntegratorSettings.atol_per_state has " + std::to_string(given) +
        " entries for a system of " + std::to_string(state_size) +
        " continuous states: accepted is one entry per state, or none (atol for every state)");
  }
}

std::unique_ptr<Integrator> MakeIntegrator(IntegratorKind kind,
                                           const IntegratorSettings& settings) {
  ValidateIntegratorSettings(settings);
  switch (kind) {
    case IntegratorKind::kCvodeBdf:
      return std::make_unique<CvodeIntegrator>(CvodeIntegrator::Method::kBdf, settings);
    case IntegratorKind::kCvodeAdams:
      return std::make_unique<CvodeIntegrator>(CvodeIntegrator::Method::kAdams, settings);
    case IntegratorKind::kArkodeDormandPrince:
      return std::make_unique<ArkodeIntegrator>(settings);
  }
  throw std::invalid_argument("MakeIntegrator: unknown IntegratorKind " +
                              std::to_string(static_cast<int>(kind)));
}

std::string ToString(IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::kCvodeBdf:
      return "cvode_bdf";
    case IntegratorKind::kCvodeAdams:
      return "cvode_adams";
    case IntegratorKind::kArkodeDormandPrince:
      return "arkode_dp5";
  }
  throw std::invalid_argument("ToString: unknown IntegratorKind " +
                              std::to_string(static_cast<int>(kind)));
}

IntegratorKind IntegratorKindFromString(const std::string& name) {
  for (IntegratorKind kind : kIntegratorKinds) {
    if (name == ToString(kind)) return kind;
  }
  throw std::invalid_argument("unknown integrator \"" + name +
                              "\": accepted names are cvode_bdf, cvode_adams, "
                              "arkode_dp5");
}

}  // namespace armguard::systems
