#pragma once
/// @file
/// The version of armguard this program was built from (CMake's project
/// version): what `armguard --version` prints and campaign.json records, so
/// that a merge refuses shards run by different versions.

namespace armguard::cli {

/// "0.1.0".
const char* ArmguardVersion();

}  // namespace armguard::cli
