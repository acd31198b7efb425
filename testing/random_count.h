#pragma once
/// @file
/// How many random cases a randomized test runs, one rule for every suite:
/// ARMGUARD_RANDOM_COUNT if set (a longer or shorter campaign), else the
/// suite's own count, and at most ARMGUARD_RANDOM_COUNT_MAX if that is set
/// (scripts/sanitize caps the largest suites with it).

#include <cstdlib>

namespace armguard::test {

inline long RandomCount(long fallback) {
  const auto read = [](const char* name) {
    const char* text = std::getenv(name);
    if (text == nullptr || *text == '\0') return 0L;
    const long value = std::strtol(text, nullptr, 10);
    return value > 0 ? value : 0L;
  };
  const long requested = read("ARMGUARD_RANDOM_COUNT");
  const long count = requested > 0 ? requested : fallback;
  const long cap = read("ARMGUARD_RANDOM_COUNT_MAX");
  return cap > 0 && count > cap ? cap : count;
}

}  // namespace armguard::test
