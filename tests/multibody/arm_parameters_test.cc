// Validation of arm parameters and limits (every message names the field,
// the value and what is accepted), slender-rod defaults, and the presets.
#include "armguard/multibody/arm_parameters.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "armguard/multibody/arm_model.h"
#include "armguard/multibody/arm_presets.h"

namespace armguard::multibody {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The message Validate throws for `parameters` (fails the test if none).
template <typename Parameters>
std::string ValidationMessage(const Parameters& parameters) {
  try {
    Validate(parameters);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  ADD_FAILURE() << "Validate accepted invalid parameters";
  return "";
}

// Expects every fragment in the message.
void ExpectMentions(const std::string& message, std::initializer_list<std::string> fragments) {
  for (const std::string& fragment : fragments) {
    EXPECT_NE(message.find(fragment), std::string::npos)
        << "'" << fragment << "' missing from: " << message;
  }
}

ArmParameters Valid() { return PaperArmParameters(); }

TEST(ArmParametersValidate, AcceptsPresetsAndSentinels) {
  EXPECT_NO_THROW(Validate(PaperArmParameters()));
  EXPECT_NO_THROW(Validate(VerticalArmParameters()));
  EXPECT_NO_THROW(Validate(ArmParameters{}));  // com / inertia sentinels
  ArmParameters p = Valid();
  p.links[1].com = p.links[1].length;  // at the tip: on the link
  p.links[0].com = 0.0;                // at the joint, with inertia > 0
  EXPECT_NO_THROW(Validate(p));
  p.links[0].inertia = 0.0;  // point mass away from the joint
  p.links[0].com = 0.1;
  EXPECT_NO_THROW(Validate(p));
}

TEST(ArmParametersValidate, NamesTheFieldValueAndRange) {
  struct Case {
    std::function<void(ArmParameters&)> corrupt;
    std::initializer_list<std::string> fragments;
  };
  const Case cases[] = {
      {[](ArmParameters& p) { p.links[0].mass = 0.0; },
       {"ArmParameters", "links[0].mass = 0", "> 0"}},
      {[](ArmParameters& p) { p.links[1].mass = -2.5; }, {"links[1].mass = -2.5", "> 0"}},
      {[](ArmParameters& p) { p.links[1].length = 0.0; }, {"links[1].length = 0", "> 0"}},
      {[](ArmParameters& p) { p.links[0].length = -1.0; }, {"links[0].length = -1", "> 0"}},
      {[](ArmParameters& p) { p.links[1].com = 0.2; },
       {"links[1].com = 0.2", "[0, links[1].length = 0.175]", "< 0 for the default"}},
      {[](ArmParameters& p) {
         p.links[0].com = 0.0;
         p.links[0].inertia = 0.0;
       },
       {"links[0].inertia = 0", "rotational inertia about its joint", "> 0"}},
      {[](ArmParameters& p) { p.gravity = -9.81; }, {"gravity = -9.81", ">= 0"}},
      {[](ArmParameters& p) { p.payload = -0.1; }, {"payload = -0.1", ">= 0"}},
  };
  for (const Case& c : cases) {
    ArmParameters p = Valid();
    c.corrupt(p);
    ExpectMentions(ValidationMessage(p), c.fragments);
  }
}

TEST(ArmParametersValidate, RejectsEveryNonFiniteField) {
  for (double bad : {kNaN, kInf, -kInf}) {
    for (int i = 0; i < 2; ++i) {
      const std::string link = "links[" + std::to_string(i) + "].";
      for (const char* field : {"mass", "length", "com", "inertia"}) {
        ArmParameters p = Valid();
        LinkParameters& l = p.links[i];
        double* target = std::string(field) == "mass"     ? &l.mass
                         : std::string(field) == "length" ? &l.length
                         : std::string(field) == "com"    ? &l.com
                                                          : &l.inertia;
        *target = bad;
        ExpectMentions(ValidationMessage(p), {link + field, "finite"});
      }
    }
    ArmParameters p = Valid();
    p.gravity = bad;
    ExpectMentions(ValidationMessage(p), {"gravity", "finite"});
    p = Valid();
    p.payload = bad;
    ExpectMentions(ValidationMessage(p), {"payload", "finite"});
  }
}

TEST(ArmLimitsValidate, NamesTheFieldValueAndRange) {
  EXPECT_NO_THROW(Validate(PaperArmLimits(Capacity::kHigh)));
  EXPECT_NO_THROW(Validate(PaperArmLimits(Capacity::kLow)));
  EXPECT_NO_THROW(Validate(VerticalArmLimits()));
  ArmLimits l = PaperArmLimits(Capacity::kHigh);
  l.position_lower[1] = 3.0;
  ExpectMentions(ValidationMessage(l),
                 {"ArmLimits", "position_lower[1] = 3", "< position_upper[1] = 2.09"});
  l = PaperArmLimits(Capacity::kHigh);
  l.position_upper[0] = l.position_lower[0];
  ExpectMentions(ValidationMessage(l), {"position_lower[0]", "< position_upper[0]"});
  l = PaperArmLimits(Capacity::kHigh);
  l.velocity[0] = 0.0;
  ExpectMentions(ValidationMessage(l), {"velocity[0] = 0", "> 0"});
  l = PaperArmLimits(Capacity::kHigh);
  l.torque[1] = -1.0;
  ExpectMentions(ValidationMessage(l), {"torque[1] = -1", "> 0"});
  for (double bad : {kNaN, kInf}) {
    l = PaperArmLimits(Capacity::kHigh);
    l.position_upper[1] = bad;
    ExpectMentions(ValidationMessage(l), {"position_upper[1]", "finite"});
    l = PaperArmLimits(Capacity::kHigh);
    l.torque[0] = bad;
    ExpectMentions(ValidationMessage(l), {"torque[0]", "finite"});
  }
}

TEST(ArmParameters, SlenderRodDefaults) {
  ArmParameters p;
  p.links[0] = {2.0, 0.6, -1.0, -1.0};
  p.links[1] = {3.0, 0.4, 0.1, 0.05};
  const ArmParameters resolved = WithSlenderRodDefaults(p);
  EXPECT_DOUBLE_EQ(resolved.links[0].com, 0.3);
  EXPECT_DOUBLE_EQ(resolved.links[0].inertia, 2.0 * 0.36 / 12.0);
  EXPECT_EQ(resolved.links[1].com, 0.1);  // explicit values kept
  EXPECT_EQ(resolved.links[1].inertia, 0.05);
}

TEST(ArmPresets, PaperValues) {
  const ArmParameters p = PaperArmParameters();
  EXPECT_EQ(p.links[0].mass, 4.185);
  EXPECT_EQ(p.links[1].mass, 2.854);
  EXPECT_EQ(p.links[0].length, 0.1605);
  EXPECT_EQ(p.links[1].length, 0.175);
  EXPECT_EQ(p.gravity, 0.0);
  const ArmLimits high = PaperArmLimits(Capacity::kHigh);
  const ArmLimits low = PaperArmLimits(Capacity::kLow);
  EXPECT_NEAR(high.position_upper[0], 2.0943951023931953, 1e-15);
  EXPECT_NEAR(high.position_lower[1], -2.0943951023931953, 1e-15);
  EXPECT_EQ(high.velocity[1], 3.0);
  EXPECT_EQ(high.torque[0], 2.5);
  EXPECT_EQ(high.torque[1], 1.0);
  EXPECT_EQ(low.torque[0], 1.0);
  EXPECT_EQ(low.torque[1], 0.3);
}

// The vertical arm must be able to hold itself (and a 3 kg payload) at rest
// anywhere in its range with the documented margins: the worst gravity
// torque over a fine grid of the range stays below the limit.
TEST(ArmPresets, VerticalArmHoldsItselfAgainstGravity) {
  const ArmParameters p = VerticalArmParameters();
  const ArmLimits limits = VerticalArmLimits();
  EXPECT_EQ(p.gravity, 9.81);
  EXPECT_NEAR(limits.position_lower[0], -std::numbers::pi / 2, 1e-15);
  EXPECT_NEAR(limits.position_upper[1], std::numbers::pi / 2, 1e-15);
  EXPECT_EQ(limits.velocity[0], 2.6);
  EXPECT_EQ(limits.velocity[1], 2.97);
  for (double payload : {0.0, 3.0}) {
    const ArmModel<double> model = MakeArmModel<double>(p, payload);
    double worst[2] = {0.0, 0.0};
    constexpr int kSteps = 400;
    for (int i = 0; i <= kSteps; ++i) {
      for (int j = 0; j <= kSteps; ++j) {
        const Vec2<double> q = {
            limits.position_lower[0] +
                (limits.position_upper[0] - limits.position_lower[0]) * i / kSteps,
            limits.position_lower[1] +
                (limits.position_upper[1] - limits.position_lower[1]) * j / kSteps};
        const Vec2<double> g = Gravity(model, q);
        for (int k = 0; k < 2; ++k) worst[k] = std::max(worst[k], std::abs(g[k]));
      }
    }
    const double margin = payload == 0.0 ? 2.0 : 1.2;
    for (int k = 0; k < 2; ++k) {
      EXPECT_LT(worst[k] * margin, limits.torque[k])
          << "joint " << k << " payload " << payload << " worst " << worst[k];
    }
  }
}

}  // namespace
}  // namespace armguard::multibody
