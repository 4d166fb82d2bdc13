// The robot's layout: indices, names and their inverses agree.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "legi/common/robot_layout.h"

namespace legi {
namespace {

TEST(RobotLayout, JointIndicesNamesAndLegsAgree) {
  EXPECT_EQ(kJoints, 30);
  std::set<std::string> names;
  for (int k = 0; k < kJoints; ++k) {
    EXPECT_EQ(JointIndex(LegOf(k), JointType(k)), k);
    names.insert(JointName(k));
  }
  EXPECT_EQ(names.size(), static_cast<size_t>(kJoints));
  EXPECT_EQ(JointName(0), "AR_coxa_joint");
  EXPECT_EQ(JointName(JointIndex(kLegAL, 4)), "AL_tarsus_joint");
  for (int l = 0; l < kLegs; ++l) EXPECT_EQ(LegIndex(kLegNames[l]), l);
  for (int j = 0; j < kJointsPerLeg; ++j) EXPECT_EQ(JointTypeIndex(kJointTypeNames[j]), j);
  EXPECT_EQ(LegIndex("manipulating"), -1);
  EXPECT_EQ(JointTypeIndex(""), -1);
  EXPECT_STREQ(kLegNames[kLegAR], "AR");
  EXPECT_STREQ(kLegNames[kLegAL], "AL");
}

}  // namespace
}  // namespace legi
