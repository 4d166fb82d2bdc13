// A trial with a video: the frames at 30 fps of simulation time, the file written, and the record
// saying what the video cost. A short trial with nothing in front (no manipulation) keeps it
// quick: about 2 s of simulation, 60 frames.
#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

#include "legi/experiment/trial.h"
#include "test_util.h"

namespace legi::experiment {
namespace {

TEST(VideoTrial, TheRecordSaysWhatTheVideoCost) {
  scenario::Scenario s = scenario::LoadScenario(test::Source("scenarios/extra/nothing.yaml"));
  TrialOptions o;
  o.settle_s = 0.5;
  o.perceive_s = 0.5;
  o.observe_s = 1.0;
  const std::string dir =
      ::testing::TempDir() + "/legi_video_trial_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  o.video = dir + "/trial.mp4";
  const TrialRecord r = RunTrial(s, o);
  ASSERT_FALSE(r.video.is_null());
  EXPECT_TRUE(std::filesystem::exists(o.video));
  EXPECT_GT(std::filesystem::file_size(o.video), 1000u);
  // 30 fps of simulation time, the first frame at the start
  const double frames = r.video["frames"].get<double>();
  EXPECT_NEAR(frames, 30.0 * r.sim_time_s, 2.0) << r.sim_time_s << " s";
  EXPECT_GE(r.video["renders"].get<double>(), 1.0);
  EXPECT_LE(r.video["renders"].get<double>(), frames);
  EXPECT_GT(r.video["render_wall_ms"].get<double>(), 0.0);
  EXPECT_GE(r.video["waiting_for_encoder_ms"].get<double>(), 0.0);
  EXPECT_GT(r.video["encoder_cpu_s"].get<double>(), 0.0);
  EXPECT_GT(r.cpu_ms.at("recording"), 0.0);
  EXPECT_TRUE(r.ToJson().contains("video"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace legi::experiment
