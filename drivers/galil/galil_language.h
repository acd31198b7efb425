#pragma once
/// @file
/// Lexical rules of the Galil DMC command language that both sides of the
/// link check: the host before it names a variable in a command, the
/// emulated controller when it parses one.

#include <algorithm>
#include <cmath>
#include <string_view>

namespace armguard::drivers {

/// An upper-case ASCII letter, as Galil command and variable names use.
constexpr bool IsGalilUpper(char c) { return c >= 'A' && c <= 'Z'; }

/// An ASCII decimal digit.
constexpr bool IsGalilDigit(char c) { return c >= '0' && c <= '9'; }

/// A name the controller accepts for a user variable: 1 to 8 characters,
/// an upper-case letter first, then upper-case letters or digits.
constexpr bool IsGalilVariableName(std::string_view name) {
  if (name.empty() || name.size() > 8 || !IsGalilUpper(name[0])) return false;
  return std::all_of(name.begin(), name.end(),
                     [](char c) { return IsGalilUpper(c) || IsGalilDigit(c); });
}

/// `value` rounded to a Galil number's fraction, 1/65536 (its 16 bits of
/// fraction; the range, 32 bits of integer, is the caller's to check).
inline double RoundToGalilFraction(double value) { return std::round(value * 65536.0) / 65536.0; }

}  // namespace armguard::drivers
