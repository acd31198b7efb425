#pragma once
/// @file
/// PerJoint(): a two-link arm's fixed-size joint values (std::array) as the
/// per-joint vectors of the Galil driver's and emulator's options, which
/// hold one entry per joint for arms of 1 to 8 joints.

#include <array>
#include <cstddef>
#include <vector>

namespace armguard::drivers {

/// `values` as a vector, joint by joint.
template <class T, std::size_t N>
std::vector<T> PerJoint(const std::array<T, N>& values) {
  return std::vector<T>(values.begin(), values.end());
}

}  // namespace armguard::drivers
