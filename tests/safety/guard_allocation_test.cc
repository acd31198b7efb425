// The guard's per-sample path allocates nothing after construction: every
// operator new in this executable is counted while a sample runs.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "armguard/diagrams/galil_brake_condition.h"
#include "armguard/multibody/arm_presets.h"
#include "armguard/systems/safety/guard_step.h"
#include "armguard/testing/paper_arm.h"

#include "armguard/tests/common/allocation_counter.h"

namespace armguard::safety {
namespace {

using test::PaperReference;

TEST(GuardAllocation, TheCounterWorks) {
  g_allocations = 0;
  g_counting = true;
  int* p = new int(3);
  g_counting = false;
  delete p;
  EXPECT_EQ(g_allocations.load(), 1);
}

// The controller-brake condition of the hardware scenarios
// (docs/method.md section 7), for the paper's arm on
// cli/scenarios/paper_hardware.yaml's axes.
ControllerBrakeCondition PaperHardwareBrake() {
  std::array<drivers::GalilAxisScaling, 2> axes;
  axes[0] = {'A', 260760.5855, 0.6, 0.5, 1, 0.0, 0.0, 9.998};
  axes[1] = {'B', 260760.5855, 0.6, 0.2, -1, 0.0, 0.0, 9.998};
  const double limit = 2.0 * M_PI / 3.0;
  return diagrams::MakeGalilBrakeCondition(multibody::PaperArmParameters(), axes, {-limit, -limit},
                                           {limit, limit}, 0.02, 30.0, 4.0, 0.001, 0.02)
      .condition;
}

TEST(GuardAllocation, NoSampleAllocates) {
  for (double period : {0.01, 0.2}) {
    for (CheckMethod method : {CheckMethod::kPath, CheckMethod::kPaperBox}) {
      for (test::Capacity capacity : {test::kHighCapacity, test::kLowCapacity}) {
        GuardSettings settings = test::PaperSettings(capacity, period);
        settings.check_method = method;
        // The hardware path's condition on half the cases (its margin with it).
        if (method == CheckMethod::kPath) {
          settings.margin = 0.05;
          settings.controller_brake = PaperHardwareBrake();
        }
        const GuardModel model = MakeGuardModel(test::PaperArm(), settings);
        VelocitySearch search(model);  // the workspace, sized here
        GuardState state =
            MakeInitialGuardState(model, PaperReference(0.0).q, PaperReference(0.0).v, 0.0);
        int modes[3] = {0, 0, 0};
        const int count = static_cast<int>(std::lround(4.0 / period));
        for (int k = 0; k < count; ++k) {
          const double t = k * period;
          ReferenceSample next = PaperReference(t + period);
          if (k % 37 == 5) next.q[0] = NAN;  // a fault now and then: BRAKE
          GuardStatistics statistics;
          g_allocations = 0;
          g_counting = true;
          GuardStep(model, &search, t, PaperReference(t), next, &state, &statistics);
          g_counting = false;
          ASSERT_EQ(g_allocations.load(), 0)
              << "T " << period << " method " << ToString(method) << " sample " << k << " ("
              << ToString(statistics.mode) << ")";
          ++modes[static_cast<int>(statistics.mode)];
        }
        EXPECT_GT(modes[0], 0);
        EXPECT_GT(modes[1], 0);
        EXPECT_GT(modes[2], 0);
      }
    }
  }
}

}  // namespace
}  // namespace armguard::safety
