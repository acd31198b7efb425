#pragma once
/// @file
/// The ScenarioError a scenario text raises, for the parser's tests.
#include <gtest/gtest.h>

#include <string>

#include "armguard/cli/scenario_parser.h"

namespace armguard::cli::testing {

/// The error `text` raises when read as `file`; a failure (and an empty
/// error) when it raises none.
inline ScenarioError ErrorOf(const std::string& text, const std::string& file) {
  try {
    ParseScenarioText(text, file);
  } catch (const ScenarioError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return ScenarioError("", 0, 0, "", "", "", "");
}

}  // namespace armguard::cli::testing
