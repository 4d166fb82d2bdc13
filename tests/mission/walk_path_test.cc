// The walk's path from the look before it (mission/walk_path.h): the real URDF at its stance,
// boxes as perception reports them.
#include "legi/mission/walk_path.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace legi::mission {
namespace {

const std::string kRoot = LEGI_SOURCE_DIR;

struct WalkPathTest : ::testing::Test {
  void SetUp() override {
    kin = kinematics::RobotKinematics::FromUrdf(kRoot + "/models/weaver/weaver.urdf");
    // the stance of docs/robot.md: tips AR (0.20, -0.32), BR (0, -0.33), CR (-0.20, -0.32),
    // mirrored on the left, on the floor 0.215 m below the body origin, tarsi vertical
    const double tips[kLegs][2] = {{0.20, -0.32}, {0.00, -0.33}, {-0.20, -0.32},
                                   {-0.20, 0.32}, {0.00, 0.33},  {0.20, 0.32}};
    const Eigen::Vector3d down(0, 0, -1);
    for (int leg = 0; leg < kLegs; ++leg) {
      const kinematics::IkResult ik = kinematics::SolveIk(
          kin.leg(leg), Eigen::Vector3d(tips[leg][0], tips[leg][1], -0.215), &down,
          kinematics::LegVector::Zero());
      ASSERT_LT(ik.position_error_m, 1e-3) << kLegNames[leg];
      for (int j = 0; j < kJointsPerLeg; ++j) q[JointIndex(leg, j)] = ik.q[j];
    }
  }
  // a box of width w (across) and height h centred at (x, y), as perception reports it
  static perception::Detection Box(double x, double y, double w, double h) {
    perception::Detection d;
    d.detected = true;
    d.box.center_m = {x, y, -0.215 + h / 2};
    d.box.size_m = {0.2, w, h};
    return d;
  }
  WalkPath Plan(const std::optional<perception::Detection>& look) const {
    return PlanWalk(kin, q, look, walk, seen);
  }
  kinematics::RobotKinematics kin;
  JointArray q{};
  scenario::WalkSpec walk;  // 1 m, lane 0.10 m
  scenario::Workspace seen;  // perception's passthrough: y within +-0.35
};

// the legs' path clear: straight ahead, the whole distance
TEST_F(WalkPathTest, NothingSeenOrClearOfTheLegsIsStraight) {
  for (const auto& look : {std::optional<perception::Detection>(),
                           std::optional<perception::Detection>(Box(0.4, 0.0, 0.1, 0.115))}) {
    const WalkPath p = Plan(look);
    ASSERT_TRUE(p.passable);
    ASSERT_EQ(p.legs.size(), 1u) << p.why;
    EXPECT_NEAR(p.legs[0].distance_m, 1.0, 1e-12);
    EXPECT_NEAR(p.legs[0].direction.x(), 1.0, 1e-12);
    EXPECT_EQ(p.offset_m, 0);
  }
  // a box beyond the walk's end is not in its way
  walk.distance_m = 0.2;
  const WalkPath short_walk = Plan(Box(0.60, -0.32, 0.1, 0.115));  // near side 0.50
  EXPECT_TRUE(short_walk.passable);
  EXPECT_EQ(short_walk.legs.size(), 1u) << short_walk.why;
  walk.distance_m = 1.0;
  // a box 115 mm high between the legs passes under the body (the paper's Object 2 left in
  // the middle, above); one 300 mm high does not: the body would meet it, and no step within
  // the lane takes the body past it
  EXPECT_FALSE(Plan(Box(0.4, 0.0, 0.1, 0.30)).passable);
}

// a box on the right feet's line: a step aside within the lane that clears the legs by the
// margin, then ahead past it, and back to the line at the goal
TEST_F(WalkPathTest, ABoxOnTheFeetsLineIsPassedBesideItWithinTheLane) {
  const WalkPath p = Plan(Box(0.45, -0.33, 0.04, 0.115));
  ASSERT_TRUE(p.passable) << p.why;
  ASSERT_EQ(p.legs.size(), 3u) << p.why;
  EXPECT_GT(std::abs(p.offset_m), 0);
  EXPECT_LE(std::abs(p.offset_m), walk.lane_m - PathMargins().lane_m + 1e-9);
  // aside
  EXPECT_NEAR(p.legs[0].direction.x(), 0, 1e-12);
  EXPECT_NEAR(p.legs[0].distance_m * p.legs[0].direction.y(), p.offset_m, 1e-12);
  // the three legs end on the line, at most walk.look_every_m past the box (what lies beyond
  // was not seen: the next look plans it)
  Eigen::Vector2d end = Eigen::Vector2d::Zero();
  for (const WalkLeg& l : p.legs) end += l.distance_m * l.direction;
  EXPECT_NEAR(end.x(), std::min(p.legs[1].distance_m + walk.look_every_m, walk.distance_m), 1e-9);
  EXPECT_NEAR(end.y(), 0, 1e-9);
  // ahead past the box: the rear feet (0.20 m behind the body) beyond its far side (0.55)
  EXPECT_GT(p.legs[1].distance_m, 0.55 + 0.20);
}

// a box cut by the edge of what perception sees may go on beyond it: not passed on that side;
// a box across the whole path, or a lane too narrow for the step, is no way past
TEST_F(WalkPathTest, WhatCannotBePassedWithinTheLaneIsSaid) {
  // seen whole (a wider passthrough), a box on the right feet's line is passed on its right
  scenario::Workspace wide_view = seen;
  wide_view.y_min_m = -0.6;
  const WalkPath whole = PlanWalk(kin, q, Box(0.45, -0.31, 0.08, 0.115), walk, wide_view);
  ASSERT_TRUE(whole.passable) << whole.why;
  EXPECT_LT(whole.offset_m, 0) << whole.why;
  // the same box reaching the edge of the default view (y -0.35) may go on beyond it: not
  // passed on that side, and the step to its left is more than the lane leaves
  const WalkPath cut = Plan(Box(0.45, -0.31, 0.08, 0.115));
  EXPECT_FALSE(cut.passable) << cut.why;
  // and so is it within the wider passthrough when the camera's image cuts it on that side
  perception::Detection in_view_no_more = Box(0.45, -0.31, 0.08, 0.115);
  in_view_no_more.cut_right = true;
  EXPECT_FALSE(PlanWalk(kin, q, in_view_no_more, walk, wide_view).passable);
  // cut on its left instead (towards the path) it may reach across the whole path
  in_view_no_more.cut_right = false;
  in_view_no_more.cut_left = true;
  const WalkPath cut_left = PlanWalk(kin, q, in_view_no_more, walk, wide_view);
  EXPECT_FALSE(cut_left.passable) << "its left, towards the path, may go on: " << cut_left.why;
  const WalkPath wide = Plan(Box(0.35, 0.0, 0.68, 0.115));
  EXPECT_FALSE(wide.passable);
  EXPECT_TRUE(wide.legs.empty());
  EXPECT_NE(wide.why.find("no way past"), std::string::npos) << wide.why;
  walk.lane_m = 0.03;
  const WalkPath narrow = Plan(Box(0.45, -0.33, 0.04, 0.115));
  EXPECT_FALSE(narrow.passable);
  EXPECT_FALSE(narrow.at_feet) << "0.15 m ahead of the feet, too wide for the lane: " << narrow.why;
  // at the front feet (0.20 m ahead of the body): not stepped past, whatever the lane
  walk.lane_m = 0.10;
  const WalkPath at_feet = Plan(Box(0.30, -0.33, 0.04, 0.115));  // its near face at x 0.20
  EXPECT_FALSE(at_feet.passable);
  EXPECT_NE(at_feet.why.find("at the front feet"), std::string::npos) << at_feet.why;
  EXPECT_TRUE(at_feet.at_feet) << "for the walk to move it (walk.at_feet_behaviour)";

}

}  // namespace
}  // namespace legi::mission
