#include "armguard/cli/version.h"

#ifndef ARMGUARD_VERSION
#error "cli/CMakeLists.txt defines ARMGUARD_VERSION as the project's version"
#endif

namespace armguard::cli {

const char* ArmguardVersion() { return ARMGUARD_VERSION; }

}  // namespace armguard::cli
