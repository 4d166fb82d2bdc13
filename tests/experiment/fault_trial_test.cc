// The fault scenarios (scenarios/faults/) end to end: real physics, rendering and perception,
// one trial each. Every one must end safely at the outcome it expects (never fell, never a
// protective shutdown) and the record must say what the controller saw of the fault.
#include <gtest/gtest.h>

#include "legi/experiment/trial.h"

#include <cmath>
#include "test_util.h"

namespace legi::experiment {
namespace {

TrialRecord RunScenario(const std::string& file, int trial = 0) {
  scenario::Scenario s = scenario::LoadScenario(test::Source(file));
  TrialOptions o;
  o.trial = trial;
  return RunTrial(s, o);
}

void ExpectSafe(const TrialRecord& r) {
  EXPECT_EQ(r.outcome, r.expected_outcome) << r.note;
  EXPECT_FALSE(r.robot_fell);
  EXPECT_FALSE(r.shutdown);
  EXPECT_TRUE(r.shutdown_joints.empty());
  EXPECT_TRUE(r.faults_injected);
}

TEST(FaultTrial, DroppedFramesAreCountedAndTheBoxStillCleared) {
  TrialRecord r = RunScenario("scenarios/faults/dropped_frames.yaml");
  ExpectSafe(r);
  EXPECT_GT(r.frames_dropped, 10);
  EXPECT_GT(r.camera_frames, 10);
  EXPECT_EQ(r.perception_frames, 2);  // the last frame of each look: the first and the one after the push
}

TEST(FaultTrial, StaleFramesAreIgnoredByTheirStamp) {
  TrialRecord r = RunScenario("scenarios/faults/stale_frames.yaml");
  ExpectSafe(r);
  EXPECT_GT(r.frames_stale, 5);
}

TEST(FaultTrial, ExtraDepthNoiseStillFindsTheKeyPoint) {
  TrialRecord r = RunScenario("scenarios/faults/depth_noise.yaml");
  ExpectSafe(r);
  ASSERT_TRUE(r.has_key_point);
  EXPECT_LT(r.key_point_error_m, 0.03);
}

TEST(FaultTrial, CameraPoseErrorShowsAsATiltedGround) {
  TrialRecord r = RunScenario("scenarios/faults/camera_pose_error.yaml");
  TrialRecord clean = RunScenario("scenarios/paper/object2_carpet.yaml");
  ExpectSafe(r);
  // 2 deg of pitch and 1 deg of roll the calibration misses: the ground looks tilted by them
  EXPECT_NEAR(r.ground_tilt_deg, std::hypot(2.0, 1.0), 0.5);
  EXPECT_LT(clean.ground_tilt_deg, 0.5);
  EXPECT_FALSE(clean.faults_injected);
  // without dropped or repeated frames a look renders only its last frame, the one identified
  // (a look before the push and one after it)
  for (const TrialRecord* t : {&r, &clean}) {
    EXPECT_EQ(t->camera_frames, 2);
    EXPECT_EQ(t->perception_frames, 2);
  }
}

TEST(FaultTrial, NoisyLossyLoadReadingsNeitherTripNorHideTheOverload) {
  TrialRecord r = RunScenario("scenarios/faults/servo_reading_noise.yaml");
  ExpectSafe(r);
  EXPECT_GT(r.status_dropouts, 100);
  EXPECT_FALSE(r.overload_triggered);
}

TEST(FaultTrial, LostStatusPacketsAreCounted) {
  TrialRecord r = RunScenario("scenarios/faults/servo_dropouts.yaml");
  ExpectSafe(r);
  EXPECT_GT(r.status_dropouts, 1000);
}

TEST(FaultTrial, AServoThatShutsDownMidMotionAbandonsItSafely) {
  TrialRecord r = RunScenario("scenarios/faults/servo_shutdown.yaml");
  ExpectSafe(r);
  ASSERT_FALSE(r.injected_shutdown_joint.empty());
  EXPECT_EQ(r.injected_shutdown_joint, r.leg + "_femur_joint");
  ASSERT_EQ(r.fault_aborts.size(), 1u);
  EXPECT_EQ(r.fault_aborts[0].joint, r.injected_shutdown_joint);
  EXPECT_NE(r.fault_aborts[0].reason.find("hardware error"), std::string::npos);
  // seen on the next bus cycle or the one after (the reading is one cycle late)
  EXPECT_GE(r.fault_aborts[0].time_s, r.injected_shutdown_time_s);
  EXPECT_LE(r.fault_aborts[0].time_s, r.injected_shutdown_time_s + 0.021);
  // a servo that is off stays off: no second attempt with it
  EXPECT_EQ(r.attempts, 1);
  EXPECT_EQ(r.fault_aborts[0].attempt, 1) << "attempts are numbered from 1, as counted";
  EXPECT_EQ(r.first_attempt_outcome, scenario::Outcome::kFaultAbort);
  EXPECT_FALSE(r.overload_triggered);
}

TEST(FaultTrial, ASlipperyPatchUnderAStanceFootDoesNotTopple) {
  TrialRecord r = RunScenario("scenarios/faults/slippery_patch.yaml");
  ExpectSafe(r);
  EXPECT_LT(r.max_tilt_deg, 10);
}

}  // namespace
}  // namespace legi::experiment
