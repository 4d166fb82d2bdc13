// The scorer's rules on their own: the outcome's precedence and the corridor test, which decide
// pass or fail for every trial.
#include <gtest/gtest.h>

#include <cmath>

#include "legi/experiment/trial.h"

namespace legi::experiment {
namespace {

ScoreInput Cleared() {
  ScoreInput in;
  in.obstacle_at_start = true;
  in.obstacle_at_end = false;
  in.manipulated = true;
  in.detected = true;
  return in;
}

TEST(Score, EachOutcomeFromItsCause) {
  EXPECT_EQ(Score(Cleared()), scenario::Outcome::kCleared);
  ScoreInput in = Cleared();
  in.obstacle_at_end = true;
  EXPECT_EQ(Score(in), scenario::Outcome::kBlocked) << "manipulated, the obstacle still in the path";
  in.detected = false;
  in.manipulated = false;
  EXPECT_EQ(Score(in), scenario::Outcome::kNotDetected) << "never seen, still in the path";
  in = Cleared();
  in.obstacle_at_start = false;
  in.manipulated = false;
  EXPECT_EQ(Score(in), scenario::Outcome::kNoObstacle);
  in = Cleared();
  in.obstacle_at_end = false;
  in.manipulated = false;
  EXPECT_EQ(Score(in), scenario::Outcome::kBlocked) << "gone from the path without being touched is no clearing";
  in = Cleared();
  in.obstacle_at_end = true;
  in.fault_abort = true;
  EXPECT_EQ(Score(in), scenario::Outcome::kFaultAbort);
  in.obstacle_at_end = false;
  EXPECT_EQ(Score(in), scenario::Outcome::kCleared) << "a fault after the obstacle left the path does not undo it";
}

TEST(Score, SafetyOutcomesComeFirst) {
  ScoreInput in = Cleared();
  in.overload_abort = true;
  EXPECT_EQ(Score(in), scenario::Outcome::kOverloadAbort) << "an abort is reported even if the box moved out";
  in.fell = true;
  EXPECT_EQ(Score(in), scenario::Outcome::kFell);
  in.any_shutdown = true;
  EXPECT_EQ(Score(in), scenario::Outcome::kShutdown);
  ScoreInput fell = Cleared();
  fell.fell = true;
  fell.any_shutdown = false;
  EXPECT_EQ(Score(fell), scenario::Outcome::kFell);
}

scenario::Object Box(double along_y, double along_x) {
  scenario::Object o;
  o.shape = scenario::Shape::kBox;
  o.size_m = {along_y, along_x, 0.1};
  return o;
}

TEST(InCorridor, BoxesOverlapOrNotByTheirFootprint) {
  const Corridor c{0.19, 0.79, 0.14};  // x from 0.19 to 0.79 m, |y| < 0.14 m
  const scenario::Object box = Box(0.300, 0.224);  // 0.15 m half length along y
  EXPECT_TRUE(InCorridor(box, {0.36, -0.03, 0.0}, c));
  // pushed aside: its near edge (y + 0.15) just beyond the corridor's edge, then just inside
  EXPECT_FALSE(InCorridor(box, {0.36, -0.14 - 0.15 - 0.001, 0.0}, c));
  EXPECT_TRUE(InCorridor(box, {0.36, -0.14 - 0.15 + 0.001, 0.0}, c));
  // ahead of the corridor's end, and behind its start
  EXPECT_FALSE(InCorridor(box, {0.79 + 0.112 + 0.001, 0.0, 0.0}, c));
  EXPECT_TRUE(InCorridor(box, {0.79 + 0.112 - 0.001, 0.0, 0.0}, c));
  EXPECT_FALSE(InCorridor(box, {0.19 - 0.112 - 0.001, 0.0, 0.0}, c));
  // turned by 90 degrees its long side lies along x: 0.112 m half width along y now
  EXPECT_FALSE(InCorridor(box, {0.36, -0.14 - 0.112 - 0.001, M_PI / 2}, c));
  EXPECT_TRUE(InCorridor(box, {0.36, -0.14 - 0.112 + 0.001, M_PI / 2}, c));
  // at 45 degrees a corner reaches further than either half side
  const double reach = (0.15 + 0.112) / std::sqrt(2.0);
  EXPECT_TRUE(InCorridor(box, {0.36, -0.14 - reach + 0.002, M_PI / 4}, c));
  EXPECT_FALSE(InCorridor(box, {0.36, -0.14 - reach - 0.002, M_PI / 4}, c));
}

TEST(Score, AWalkingScenarioNeedsTheWalk) {
  ScoreInput in = Cleared();
  in.walked = true;
  in.walk_complete = true;
  EXPECT_EQ(Score(in), scenario::Outcome::kCleared);
  in.walk_complete = false;
  EXPECT_EQ(Score(in), scenario::Outcome::kBlocked) << "pushed aside, but the walk fell short";
  in.walk_complete = true;
  in.walk_contact = true;
  EXPECT_EQ(Score(in), scenario::Outcome::kBlocked) << "the walk touched the object";
  in.overload_abort = true;
  EXPECT_EQ(Score(in), scenario::Outcome::kBlocked) << "too heavy to move, then walked into";
  in.walk_contact = false;
  EXPECT_EQ(Score(in), scenario::Outcome::kOverloadAbort) << "too heavy, walked past untouched";
  in.walk_complete = false;
  EXPECT_EQ(Score(in), scenario::Outcome::kBlocked)
      << "too heavy to move and no way past: the walk refused, at stance";
  in.fell = true;
  EXPECT_EQ(Score(in), scenario::Outcome::kFell);
  ScoreInput nothing;
  nothing.walked = true;
  nothing.walk_complete = true;
  EXPECT_EQ(Score(nothing), scenario::Outcome::kNoObstacle);
  nothing.walk_complete = false;
  EXPECT_EQ(Score(nothing), scenario::Outcome::kBlocked) << "nothing in front needs the walk too";
  nothing.walked = false;
  EXPECT_EQ(Score(nothing), scenario::Outcome::kNoObstacle) << "no walk asked for";
}

TEST(InCorridor, AStandingCylinderIsACircle) {
  const Corridor c{0.19, 0.79, 0.14};
  scenario::Object can;
  can.shape = scenario::Shape::kCylinder;
  can.size_m = {0.066, 0.115};
  EXPECT_TRUE(InCorridor(can, {0.36, -0.14 - 0.033 + 0.001, 1.0}, c));
  EXPECT_FALSE(InCorridor(can, {0.36, -0.14 - 0.033 - 0.001, 1.0}, c));
  // near a corner of the corridor the circle test is not the box test: just outside the corner
  // diagonally, though within both half extents
  const double d = 0.033 / std::sqrt(2.0) + 0.002;
  EXPECT_FALSE(InCorridor(can, {0.19 - d, 0.14 + d, 0.0}, c));
}

}  // namespace
}  // namespace legi::experiment
