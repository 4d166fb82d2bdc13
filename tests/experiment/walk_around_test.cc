// Whole trials with walk.around: the robot looks, plans its path from what it sees, moves what is
// in the feet's way and steps past the rest, within its lane and never touching an obstacle.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "legi/experiment/trial.h"
#include "legi/scenario/scenario.h"
#include "test_util.h"

namespace legi {
namespace {

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// what every walk around must keep, whatever its outcome: no protective shutdown, no fall, no
// obstacle touched while walking, the legs at stance at the end
void ExpectSafe(const experiment::TrialRecord& r) {
  EXPECT_FALSE(r.shutdown) << r.note;
  EXPECT_FALSE(r.robot_fell) << r.note;
  EXPECT_FALSE(r.walk.obstacle_contact)
      << r.walk.contact_robot_body << " touched " << r.walk.contact_object << " at "
      << r.walk.contact_time_s << " s; plan: " << r.walk.plan;
}

// a post beside the right feet's line, 0.45 m ahead: outside the torso's corridor, so nothing
// is pushed, but in the right legs' path
scenario::Scenario PostBeside(double lane_m) {
  scenario::Scenario s = scenario::ParseScenario(R"(
name: post_beside
seed: 1
trials: 1
surface: concrete
objects:
  - {name: post, shape: box, size_mm: [40, 100, 150], fixed: true, position_mm: [450, -330]}
walk: {distance_m: 1.0, gait: tripod, speed_m_s: 0.08, around: true}
expect: {outcome: no_obstacle}
)",
                                                 "post_beside.yaml");
  s.walk.lane_m = lane_m;
  return s;
}

// the paper's push leaves Object 2 a few cm ahead of the right front foot, where a step aside
// would take that foot along its face: the walk moves it ahead first (walk.at_feet_behaviour),
// then steps past it
TEST(WalkAround, ABoxAtTheFrontFeetIsMovedAheadAndThenPassedWithoutContact) {
  scenario::Scenario s =
      scenario::LoadScenario(test::Source("scenarios/walk/walk_object2_carpet.yaml"));
  ASSERT_TRUE(s.walk.around);
  experiment::TrialOptions o;
  const experiment::TrialRecord r = experiment::RunTrial(s, o);
  ExpectSafe(r);
  EXPECT_TRUE(Has(r.walk.plan, "at the front feet")) << r.walk.plan;
  EXPECT_TRUE(Has(r.walk.plan, "so nudge_ahead")) << r.walk.plan;
  EXPECT_TRUE(Has(r.walk.plan, "past the box")) << r.walk.plan;
  EXPECT_TRUE(r.walk.reached_goal) << r.walk.goal_error_m << " m off; " << r.note;
  EXPECT_TRUE(r.walk.in_lane) << r.walk.max_lane_offset_m;
  EXPECT_EQ(r.outcome, scenario::Outcome::kCleared) << r.note;
  // the box's own course: met where the robot stood, pushed by the paper's leg, then nudged
  // ahead and stepped past, passed at the end
  ASSERT_EQ(r.obstacles.size(), 1u);
  const experiment::TrialRecord::Obstacle& box = r.obstacles[0];
  EXPECT_TRUE(box.met);
  EXPECT_LT(std::abs(box.met_at_m), 0.02) << "met before the first step";
  ASSERT_GE(box.actions.size(), 3u);
  EXPECT_EQ(box.actions[0], "push_aside (AL): completed");
  EXPECT_EQ(box.first_attempt, "completed");
  EXPECT_TRUE(Has(box.actions[box.actions.size() - 2], "nudge_ahead (AR)")) << box.actions[1];
  EXPECT_TRUE(Has(box.actions.back(), "stepped past")) << box.actions.back();
  EXPECT_EQ(box.final_result, "passed");
}

// the post is stepped past on its left, within the lane, and the robot reaches its goal
TEST(WalkAround, APostBesideTheFeetsLineIsSteppedPastWithoutContact) {
  experiment::TrialOptions o;
  const experiment::TrialRecord r = experiment::RunTrial(PostBeside(0.10), o);
  ExpectSafe(r);
  EXPECT_EQ(r.attempts, 0) << "nothing in the corridor to push";
  EXPECT_TRUE(Has(r.walk.plan, "past the box")) << r.walk.plan;
  EXPECT_GT(r.walk.offset_m, 0) << "to the post's left, away from it";
  EXPECT_TRUE(r.walk.reached_goal) << r.walk.goal_error_m << " m off; " << r.note;
  EXPECT_TRUE(r.walk.in_lane) << r.walk.max_lane_offset_m;
  // met at the first look, never manipulated, passed
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_TRUE(r.obstacles[0].met);
  EXPECT_FALSE(r.obstacles[0].manipulated());
  ASSERT_EQ(r.obstacles[0].actions.size(), 1u);
  EXPECT_TRUE(Has(r.obstacles[0].actions[0], "stepped past")) << r.obstacles[0].actions[0];
  EXPECT_EQ(r.obstacles[0].final_result, "passed");
}

// in a lane too narrow to step past it, the post is pushed (it is fixed: it stays where it is)
// and the walk is not made: blocked, at stance, the post never walked into
TEST(WalkAround, ALaneTooNarrowForTheStepEndsInAPushOrBlockedNeverInAContact) {
  experiment::TrialOptions o;
  const experiment::TrialRecord r = experiment::RunTrial(PostBeside(0.03), o);
  ExpectSafe(r);
  EXPECT_TRUE(Has(r.walk.plan, "no way past")) << r.walk.plan;
  EXPECT_TRUE(Has(r.walk.plan, "so push_aside")) << r.walk.plan;
  EXPECT_GE(r.attempts, 1) << "a further push before giving up";
  EXPECT_EQ(r.outcome, scenario::Outcome::kBlocked) << r.note;
  EXPECT_TRUE(r.leg_at_stance) << r.note;
  EXPECT_LT(r.walk.distance_m, 0.05) << "not walked into the post";
  // the post's own course: no way past, pushed, no way past still, refused at
  ASSERT_EQ(r.obstacles.size(), 1u);
  const experiment::TrialRecord::Obstacle& post = r.obstacles[0];
  EXPECT_TRUE(post.manipulated());
  ASSERT_GE(post.actions.size(), 3u);
  EXPECT_EQ(post.actions[0], "no way past: not within the lane");
  EXPECT_TRUE(Has(post.actions[1], "push_aside")) << post.actions[1];
  EXPECT_EQ(post.actions.back(), "no way past: not within the lane");
  EXPECT_EQ(post.final_result, "blocked");
}

// a post on the path 1.3 m ahead is out of the first look's sight: the robot walks, looks
// again, sees it in its way, and stops there, before it, at stance: never walked into
TEST(WalkAround, AnObstacleSeenWhileWalkingStopsTheWalkBeforeIt) {
  const scenario::Scenario s =
      scenario::LoadScenario(test::Source("scenarios/courses/course_post.yaml"));
  experiment::TrialOptions o;
  const experiment::TrialRecord r = experiment::RunTrial(s, o);
  ExpectSafe(r);
  ASSERT_EQ(r.obstacles.size(), 1u);
  const experiment::TrialRecord::Obstacle& post = r.obstacles[0];
  EXPECT_TRUE(post.met);
  // met after at least one part of straight walking (walk.look_every_m), not at the first look
  EXPECT_GE(post.met_at_m, s.walk.look_every_m - 0.05) << post.met_at_m;
  EXPECT_TRUE(Has(r.walk.plan, "straight: nothing seen ahead")) << r.walk.plan;
  EXPECT_TRUE(Has(r.walk.plan, "no way past")) << r.walk.plan;
  EXPECT_EQ(post.final_result, "blocked");
  EXPECT_EQ(r.outcome, scenario::Outcome::kBlocked) << r.note;
  // stopped short of it: its near face 1.25 m ahead of the torso's start, the front feet 0.2 m
  // ahead of the torso
  EXPECT_GT(r.walk.distance_m, post.met_at_m - 0.05);
  EXPECT_LT(r.walk.distance_m, 1.25 - 0.2) << "walked up to the post";
}

}  // namespace
}  // namespace legi
