// GuardSettings validation: every bad field is named in the message.

#include "armguard/systems/safety/guard_settings.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "armguard/systems/safety/guard_model.h"
#include "armguard/testing/paper_arm.h"

namespace armguard::safety {
namespace {

void ExpectRejected(const std::function<void(GuardSettings&)>& change, const std::string& field) {
  GuardSettings s = test::PaperSettings(test::kHighCapacity);
  change(s);
  try {
    Validate(s);
    ADD_FAILURE() << "accepted a bad " << field;
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find(field), std::string::npos) << error.what();
  }
}

TEST(GuardSettings, ThePaperSettingsAreValid) {
  EXPECT_NO_THROW(Validate(test::PaperSettings(test::kHighCapacity)));
  EXPECT_NO_THROW(Validate(test::PaperSettings(test::kLowCapacity, 0.2)));
}

TEST(GuardSettings, EachBadFieldIsNamed) {
  ExpectRejected([](GuardSettings& s) { s.period = 0.0; }, "period");
  ExpectRejected([](GuardSettings& s) { s.period = NAN; }, "period");
  ExpectRejected([](GuardSettings& s) { s.margin = -1e-3; }, "margin");
  ExpectRejected([](GuardSettings& s) { s.margin = 3.0; }, "margin");
  ExpectRejected([](GuardSettings& s) { s.position_slack = 1e-3; }, "position_slack");
  ExpectRejected([](GuardSettings& s) { s.lambda = 1.5; }, "lambda");
  ExpectRejected([](GuardSettings& s) { s.epsilon = 0.0; }, "epsilon");
  ExpectRejected([](GuardSettings& s) { s.max_boxes = 0; }, "max_boxes");
  ExpectRejected([](GuardSettings& s) { s.refinement_boxes = s.max_boxes + 1; },
                 "refinement_boxes");
  ExpectRejected([](GuardSettings& s) { s.max_stop_pieces = 0; }, "max_stop_pieces");
  ExpectRejected([](GuardSettings& s) { s.max_step_pieces = 100000; }, "max_step_pieces");
  ExpectRejected([](GuardSettings& s) { s.payload_lower = -0.1; }, "payload_lower");
  ExpectRejected([](GuardSettings& s) { s.payload_upper = INFINITY; }, "payload_upper");
  ExpectRejected(
      [](GuardSettings& s) {
        s.payload_lower = 1.0;
        s.payload_upper = 0.5;
      },
      "payload_upper");
  ExpectRejected([](GuardSettings& s) { s.torque_reserve = 1.0; }, "torque_reserve");
  ExpectRejected([](GuardSettings& s) { s.feedback_reserve = -1e-6; }, "feedback_reserve");
  ExpectRejected([](GuardSettings& s) { s.feedback_reserve = NAN; }, "feedback_reserve");
  ExpectRejected([](GuardSettings& s) { s.max_enclosures = 0; }, "max_enclosures");
  ExpectRejected([](GuardSettings& s) { s.first_candidate_enclosures = 0; },
                 "first_candidate_enclosures");
  ExpectRejected([](GuardSettings& s) { s.bisection_stop_pieces = 0; }, "bisection_stop_pieces");
  ExpectRejected([](GuardSettings& s) { s.objective_tolerance = -1.0; }, "objective_tolerance");
  ExpectRejected([](GuardSettings& s) { s.max_join_periods = 0; }, "max_join_periods");
  ExpectRejected([](GuardSettings& s) { s.limits.torque[1] = 0.0; }, "torque");
}

TEST(GuardModel, LimitsAreDerivedFromTheSettings) {
  GuardSettings s = test::PaperSettings(test::kHighCapacity);
  s.torque_reserve = 0.1;
  const GuardModel model = MakeGuardModel(test::PaperArm(), s);
  EXPECT_NEAR(model.stop_upper[0], 2.0 * M_PI / 3.0 - 1e-3, 1e-15);
  EXPECT_NEAR(model.check_upper[0] - model.stop_upper[0], 1e-9, 1e-15);
  EXPECT_LT(model.torque_limit[0], 2.25);
  EXPECT_NEAR(model.torque_limit[0], 2.25, 1e-15);
  EXPECT_NEAR(model.search_tolerance, 1e-12 * 200.0 * 200.0, 1e-20);
  EXPECT_FALSE(model.has_gravity);
}

TEST(GuardModel, TheFeedbackReserveIsTheLeastReserve) {
  GuardSettings s = test::PaperSettings(test::kHighCapacity);
  s.torque_reserve = 0.0;
  s.feedback_reserve = kDefaultFeedbackReserve;
  const GuardModel floor = MakeGuardModel(test::PaperArm(), s);
  EXPECT_LT(floor.torque_limit[1], 1.0 * (1.0 - kDefaultFeedbackReserve));
  EXPECT_NEAR(floor.torque_limit[1], 1.0 * (1.0 - kDefaultFeedbackReserve), 1e-15);
  s.torque_reserve = 0.1;  // larger: it decides, the floor adds nothing
  const GuardModel user = MakeGuardModel(test::PaperArm(), s);
  EXPECT_NEAR(user.torque_limit[1], 0.9, 1e-15);
  EXPECT_EQ(GuardSettings{}.feedback_reserve, kDefaultFeedbackReserve);
}

}  // namespace
}  // namespace armguard::safety
